#include "pitlab/core/colmap_io.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "pitlab/core/error.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab {
namespace fs = std::filesystem;
namespace {

// Data lines of a COLMAP text file with their line numbers ('#' comments and blank lines skipped).
std::vector<std::pair<std::size_t, std::string>> data_lines(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError({path.string()}, "cannot open the file");
  std::vector<std::pair<std::size_t, std::string>> out;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    out.emplace_back(n, line);
  }
  return out;
}

std::vector<double> numbers(const std::string& text, const fs::path& file, std::size_t line) {
  return finite_numbers(text, {file.string(), line});
}

Camera camera_of(const std::string& model, int w, int h, const std::vector<double>& p, const fs::path& file, std::size_t line) {
  Camera c;
  c.model = "COLMAP " + model;
  c.width_px = w, c.height_px = h;
  auto need = [&](std::size_t n) {
    if (p.size() != n) throw InputError({file.string(), line}, fmt::format("camera model {} needs {} parameters, got {}", model, n, p.size()));
  };
  if (model == "SIMPLE_PINHOLE") need(3), c.fx_px = c.fy_px = p[0], c.cx_px = p[1], c.cy_px = p[2];
  else if (model == "PINHOLE") need(4), c.fx_px = p[0], c.fy_px = p[1], c.cx_px = p[2], c.cy_px = p[3];
  else if (model == "SIMPLE_RADIAL") need(4), c.fx_px = c.fy_px = p[0], c.cx_px = p[1], c.cy_px = p[2], c.distortion.k1 = p[3];
  else if (model == "RADIAL") need(5), c.fx_px = c.fy_px = p[0], c.cx_px = p[1], c.cy_px = p[2], c.distortion.k1 = p[3], c.distortion.k2 = p[4];
  else if (model == "OPENCV" || model == "FULL_OPENCV") {
    need(model == "OPENCV" ? 8 : 12);
    c.fx_px = p[0], c.fy_px = p[1], c.cx_px = p[2], c.cy_px = p[3];
    c.distortion = {p[4], p[5], model == "OPENCV" ? 0.0 : p[8], p[6], p[7]};
    if (model == "FULL_OPENCV" && (p[9] != 0 || p[10] != 0 || p[11] != 0))
      throw InputError({file.string(), line}, "FULL_OPENCV with k4-k6 (rational model) is not supported");
  } else {
    throw InputError({file.string(), line}, "unsupported camera model '" + model + "'");
  }
  c.cx_px -= 0.5, c.cy_px -= 0.5;  // COLMAP: top-left pixel centre at (0.5, 0.5)
  return c;
}

// An id read as a number: whole and within int64's range (a double cast to an integer outside it
// is undefined behaviour; a fuzzed 1.1e31 reached it).
long id_of(double v, const fs::path& file, std::size_t line, const char* what) {
  if (!(std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9.0e15))
    throw InputError({file.string(), line}, fmt::format("{} {} is not a whole number of at most 15 digits", what, v));
  return static_cast<long>(v);
}

}  // namespace

ColmapModel read_colmap_text(const fs::path& dir) {
  ColmapModel m;
  const fs::path cams = dir / "cameras.txt", imgs = dir / "images.txt", pts = dir / "points3D.txt";
  for (const auto& [n, text] : data_lines(cams)) {
    std::istringstream s(text);
    int id = 0, w = 0, h = 0;
    std::string model, rest;
    if (!(s >> id >> model >> w >> h)) throw InputError({cams.string(), n}, "expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    if (m.cameras.count(id)) throw InputError({cams.string(), n}, fmt::format("duplicate camera id {}", id));
    if (w <= 0 || h <= 0) throw InputError({cams.string(), n}, fmt::format("image size {} x {} is not positive", w, h));
    std::getline(s, rest);
    m.cameras[id] = camera_of(model, w, h, numbers(rest, cams, n), cams, n);
  }
  const auto lines = data_lines(imgs);
  std::map<int, std::size_t> image_line;       // image id -> its line, for duplicates and tracks
  std::vector<std::size_t> points_line;        // per image, the line of its 2D points (0: none)
  // Two lines per image; the second (2D points) may be empty, which data_lines skips: an image
  // line is recognised by its 10 fields with a name.
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const auto& [n, text] = lines[k];
    std::istringstream s(text);
    ColmapImage im;
    double q[4], t[3];
    if (!(s >> im.id >> q[0] >> q[1] >> q[2] >> q[3] >> t[0] >> t[1] >> t[2] >> im.camera_id >> im.name))
      throw InputError({imgs.string(), n}, "expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    if (!m.cameras.count(im.camera_id)) throw InputError({imgs.string(), n}, fmt::format("camera {} is not in cameras.txt", im.camera_id));
    if (const auto [it, added] = image_line.emplace(im.id, n); !added)
      throw InputError({imgs.string(), n}, fmt::format("duplicate image id {} (first on line {})", im.id, it->second));
    // COLMAP writes unit quaternions to 17 digits; a hand-edited one rounded to 4 decimals is still
    // within 1e-3. Anything further off (an all-zero one, which normalising would turn into noise or
    // the identity) is not a rotation.
    const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::abs(qn - 1.0) <= 1e-3))
      throw InputError({imgs.string(), n}, fmt::format("quaternion ({}, {}, {}, {}) has norm {:.6g}, not 1: not a rotation", q[0],
                                                      q[1], q[2], q[3], qn));
    const Eigen::Matrix3d r = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();  // cam_from_world
    im.pose.world_from_cam = r.transpose();
    im.pose.centre = -r.transpose() * Eigen::Vector3d(t[0], t[1], t[2]);
    // The points line follows unless the next data line is itself an image line.
    points_line.push_back(0);
    if (k + 1 < lines.size()) {
      const std::vector<double> p = [&] {
        try {
          return numbers(lines[k + 1].second, imgs, lines[k + 1].first);
        } catch (const InputError&) {
          return std::vector<double>{};  // a name in it: the next image line
        }
      }();
      if (p.size() % 3 == 0 && !p.empty() && p.size() != 10) {
        im.points2d = static_cast<int>(p.size() / 3);
        for (std::size_t j = 0; j + 2 < p.size(); j += 3) {
          im.xy.emplace_back(p[j] - 0.5, p[j + 1] - 0.5);
          im.point3d_ids.push_back(id_of(p[j + 2], imgs, lines[k + 1].first, "POINT3D_ID"));
          im.triangulated += p[j + 2] >= 0;
        }
        points_line.back() = lines[k + 1].first;
        ++k;
      }
    }
    m.images.push_back(std::move(im));
  }
  if (!fs::exists(pts)) return m;
  std::map<int, const ColmapImage*> image_of;
  for (const auto& im : m.images) image_of[im.id] = &im;
  std::map<long, std::size_t> point_line;
  for (const auto& [n, text] : data_lines(pts)) {
    const std::vector<double> v = numbers(text, pts, n);
    if (v.size() < 8 || (v.size() - 8) % 2 != 0) throw InputError({pts.string(), n}, "expected POINT3D_ID X Y Z R G B ERROR TRACK[]");
    const long id = id_of(v[0], pts, n, "POINT3D_ID");
    if (const auto [it, added] = point_line.emplace(id, n); !added)
      throw InputError({pts.string(), n}, fmt::format("duplicate point id {} (first on line {})", id, it->second));
    for (std::size_t j = 8; j + 1 < v.size(); j += 2) {
      const long image_id = id_of(v[j], pts, n, "track IMAGE_ID");
      const auto im = image_id >= std::numeric_limits<int>::min() && image_id <= std::numeric_limits<int>::max() ? image_of.find(static_cast<int>(image_id))
                                                                                                                 : image_of.end();
      if (im == image_of.end())
        throw InputError({pts.string(), n}, fmt::format("point {}'s track names image {}, which images.txt lacks", id, v[j]));
      if (!(v[j + 1] >= 0 && v[j + 1] < im->second->points2d))
        throw InputError({pts.string(), n}, fmt::format("point {}'s track names 2D point {} of image {}, which has {}", id, v[j + 1],
                                                       v[j], im->second->points2d));
    }
    m.points.push_back({id, {v[1], v[2], v[3]}, v[7], static_cast<int>((v.size() - 8) / 2)});
  }
  // Every 2D point that names a 3D point must name one points3D.txt has.
  for (std::size_t i = 0; i < m.images.size(); ++i)
    for (const long id : m.images[i].point3d_ids)
      if (id >= 0 && !point_line.count(id))
        throw InputError({imgs.string(), points_line[i]},
                         fmt::format("image {}'s 2D points name 3D point {}, which points3D.txt lacks", m.images[i].id, id));
  return m;
}

}  // namespace pitlab

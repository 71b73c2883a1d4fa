#include "pitlab/core/opensfm_io.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab {
namespace fs = std::filesystem;
using json = nlohmann::json;
namespace {

struct Reader {
  fs::path file;
  [[noreturn]] void fail(const std::string& field, const std::string& what) const { throw InputError({file.string(), 0, 0, "field '" + field + "'"}, what); }
  double number(const json& j, const std::string& key, const std::string& where) const {
    const auto it = j.find(key);
    if (it == j.end()) fail(where + "." + key, "missing");
    if (!it->is_number() || !std::isfinite(it->get<double>())) fail(where + "." + key, "not a finite number");
    return it->get<double>();
  }
  double number_or(const json& j, const std::string& key, double fallback, const std::string& where) const {
    return j.contains(key) ? number(j, key, where) : fallback;
  }
  Eigen::Vector3d vector3(const json& j, const std::string& key, const std::string& where) const {
    const auto it = j.find(key);
    if (it == j.end()) fail(where + "." + key, "missing");
    if (!it->is_array() || it->size() != 3) fail(where + "." + key, "not a list of 3 numbers");
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) {
      const json& x = (*it)[static_cast<std::size_t>(k)];
      if (!x.is_number() || !std::isfinite(x.get<double>())) fail(where + "." + key, "not a list of 3 finite numbers");
      v(k) = x.get<double>();
    }
    return v;
  }
  std::string string_or(const json& j, const std::string& key, const std::string& fallback, const std::string& where) const {
    const auto it = j.find(key);
    if (it == j.end()) return fallback;
    if (!it->is_string()) fail(where + "." + key, "not a string");
    return it->get<std::string>();
  }
  const json& object(const json& j, const std::string& key, const std::string& where) const {
    const auto it = j.find(key);
    if (it == j.end()) fail(where + "." + key, "missing");
    if (!it->is_object()) fail(where + "." + key, "not an object");
    return *it;
  }
};

}  // namespace

OpenSfmModel read_opensfm(const fs::path& path, const fs::path& tracks_csv) {
  const Reader r{path};
  const json doc = read_json(path);
  if (!doc.is_array() || doc.empty() || !doc.front().is_object())
    throw InputError({path.string()}, "expected a JSON list of reconstructions (OpenSfM's reconstruction.json)");
  OpenSfmModel m;
  m.reconstructions = doc.size();
  const json& rec = doc.front();
  const std::string at = "[0]";
  for (const auto& [id, c] : r.object(rec, "cameras", at).items()) {
    const std::string where = at + ".cameras." + id;
    if (!c.is_object()) r.fail(where, "not an object");
    OpenSfmCamera cam;
    cam.id = id;
    cam.projection = r.string_or(c, "projection_type", "perspective", where);
    const double w = r.number(c, "width", where), h = r.number(c, "height", where);
    if (!(w >= 1 && h >= 1 && w == std::floor(w) && h == std::floor(h) && w <= 1e6 && h <= 1e6))
      r.fail(where + ".width", fmt::format("image size {} x {} is not two whole positive numbers", w, h));
    cam.width = static_cast<int>(w), cam.height = static_cast<int>(h);
    if (cam.projection == "perspective") {
      cam.focal_x = cam.focal_y = r.number(c, "focal", where);
      cam.k1 = r.number_or(c, "k1", 0.0, where), cam.k2 = r.number_or(c, "k2", 0.0, where);
    } else if (cam.projection == "brown") {
      cam.focal_x = r.number(c, "focal_x", where), cam.focal_y = r.number(c, "focal_y", where);
      cam.c_x = r.number_or(c, "c_x", 0.0, where), cam.c_y = r.number_or(c, "c_y", 0.0, where);
      cam.k1 = r.number_or(c, "k1", 0.0, where), cam.k2 = r.number_or(c, "k2", 0.0, where), cam.k3 = r.number_or(c, "k3", 0.0, where);
      cam.p1 = r.number_or(c, "p1", 0.0, where), cam.p2 = r.number_or(c, "p2", 0.0, where);
    } else {
      r.fail(where + ".projection_type", "'" + cam.projection + "' is not supported (perspective or brown: pitlab's camera is OpenCV's)");
    }
    if (!(cam.focal_x > 0 && cam.focal_y > 0)) r.fail(where, "the focal length is not positive");
    m.cameras.push_back(cam);
  }
  std::set<std::string> cameras;
  for (const auto& c : m.cameras) cameras.insert(c.id);
  for (const auto& [name, s] : r.object(rec, "shots", at).items()) {
    const std::string where = at + ".shots." + name;
    if (!s.is_object()) r.fail(where, "not an object");
    OpenSfmShot shot;
    shot.name = name;
    const auto cam = s.find("camera");
    if (cam == s.end() || !cam->is_string()) r.fail(where + ".camera", "missing (the camera's id)");
    shot.camera = cam->get<std::string>();
    if (!cameras.count(shot.camera)) r.fail(where + ".camera", "'" + shot.camera + "' is not among the cameras");
    shot.rotation = r.vector3(s, "rotation", where);
    shot.translation = r.vector3(s, "translation", where);
    if (!(shot.rotation.norm() < 100)) r.fail(where + ".rotation", "not an axis-angle rotation (|r| >= 100 rad)");
    m.shots.push_back(shot);
  }
  if (rec.contains("points"))
    for (const auto& [id, p] : r.object(rec, "points", at).items()) {
      const std::string where = at + ".points." + id;
      if (!p.is_object()) r.fail(where, "not an object");
      OpenSfmPoint pt;
      pt.id = id;
      pt.position = r.vector3(p, "coordinates", where);
      if (p.contains("color")) {
        const Eigen::Vector3d c = r.vector3(p, "color", where);
        if (!(c.minCoeff() >= 0 && c.maxCoeff() <= 255)) r.fail(where + ".color", "not three numbers in 0-255");
        pt.colour = Rgb8{static_cast<std::uint8_t>(std::lround(c.x())), static_cast<std::uint8_t>(std::lround(c.y())), static_cast<std::uint8_t>(std::lround(c.z()))};
      }
      m.points.push_back(pt);
    }
  if (rec.contains("reference_lla")) {
    const json& g = r.object(rec, "reference_lla", at);
    const Geodetic ref{r.number(g, "latitude", at + ".reference_lla"), r.number(g, "longitude", at + ".reference_lla"),
                       r.number(g, "altitude", at + ".reference_lla")};
    if (!(std::abs(ref.lat_deg) <= 90 && std::abs(ref.lon_deg) <= 180)) r.fail(at + ".reference_lla", "latitude or longitude out of range");
    m.reference = ref;
  }
  if (tracks_csv.empty()) return m;
  std::ifstream in(tracks_csv);
  if (!in) throw InputError({tracks_csv.string()}, "cannot open the file");
  std::set<std::string> shots, points;
  for (const auto& s : m.shots) shots.insert(s.name);
  for (const auto& p : m.points) points.insert(p.id);
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || (n == 1 && line.rfind("OPENSFM_TRACKS_VERSION", 0) == 0)) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, '\t');) f.push_back(x);
    if (f.size() < 5) throw InputError({tracks_csv.string(), n}, "expected tab-separated image, track_id, feature_id, x, y[, ...]");
    double xy[2];
    for (int k = 0; k < 2; ++k) {
      const std::string& tok = f[3 + static_cast<std::size_t>(k)];
      const std::optional<double> v = finite_number(tok);
      if (!v || std::abs(*v) > 10) throw InputError({tracks_csv.string(), n}, fmt::format("'{}' is not a normalised image coordinate", tok));
      xy[k] = *v;
    }
    // Tracks of images or points the reconstruction did not keep are OpenSfM's rejects.
    if (shots.count(f[0]) && points.count(f[1])) m.observations.push_back({f[0], f[1], {xy[0], xy[1]}});
  }
  return m;
}

Pose pose_of(const OpenSfmShot& s) {
  const double angle = s.rotation.norm();
  const Eigen::Matrix3d R = angle > 0 ? Eigen::AngleAxisd(angle, s.rotation / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  Pose p;
  p.world_from_cam = R.transpose();
  p.centre = -R.transpose() * s.translation;
  return p;
}

Camera camera_of(const OpenSfmCamera& c) {
  const double size = std::max(c.width, c.height);
  Camera cam;
  cam.model = "OpenSfM " + c.projection;
  cam.width_px = c.width, cam.height_px = c.height;
  cam.fx_px = c.focal_x * size, cam.fy_px = c.focal_y * size;
  cam.cx_px = c.c_x * size + 0.5 * (c.width - 1), cam.cy_px = c.c_y * size + 0.5 * (c.height - 1);
  cam.distortion = {c.k1, c.k2, c.k3, c.p1, c.p2};
  return cam;
}

Eigen::Vector2d pixel_of(const OpenSfmCamera& c, const Eigen::Vector2d& n) {
  const double size = std::max(c.width, c.height);
  return {n.x() * size + 0.5 * (c.width - 1), n.y() * size + 0.5 * (c.height - 1)};
}

}  // namespace pitlab

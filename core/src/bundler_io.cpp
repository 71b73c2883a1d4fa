#include "pitlab/core/bundler_io.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "pitlab/core/error.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab {
namespace fs = std::filesystem;
namespace {

// Whitespace-separated tokens with the line each came from, read as they are asked for (a
// survey's bundle.out holds tens of millions): Bundler's format is a token stream whose line
// breaks are conventional only.
class Tokens {
 public:
  explicit Tokens(const fs::path& path) : path_(path), in_(path) {
    if (!in_) throw InputError({path.string()}, "cannot open the file");
    if (std::getline(in_, header_)) line_ = 1;
    if (!header_.empty() && header_.back() == '\r') header_.pop_back();
  }
  const std::string& header() const { return header_; }
  bool done() { return !fill(); }
  std::size_t line() { fill(); return line_; }
  double number(const char* what) {
    if (!fill()) throw InputError({path_.string(), line_}, fmt::format("the file ends where {} was expected", what));
    const std::string tok = next_;
    next_.clear();
    const std::optional<double> x = finite_number(tok);
    if (!x) throw InputError({path_.string(), line_}, fmt::format("{}: '{}' is not a finite number", what, tok));
    return *x;
  }
  // A whole number in [lo, hi].
  long whole(const char* what, long lo, long hi) {
    const std::size_t n = line();
    const double x = number(what);
    if (!(x == std::floor(x) && x >= static_cast<double>(lo) && x <= static_cast<double>(hi)))
      throw InputError({path_.string(), n}, fmt::format("{} {} is not a whole number in {}-{}", what, x, lo, hi));
    return static_cast<long>(x);
  }

 private:
  // The next token in next_ (reading lines as needed); false at the end of the file.
  bool fill() {
    while (next_.empty()) {
      if (words_ >> next_) return true;
      std::string text;
      if (!std::getline(in_, text)) return false;
      ++line_;
      words_.clear();
      words_.str(text);
    }
    return true;
  }
  fs::path path_;
  std::ifstream in_;
  std::string header_, next_;
  std::istringstream words_;
  std::size_t line_ = 0;
};

}  // namespace

BundlerModel read_bundler(const fs::path& bundle_out, const fs::path& list_txt) {
  Tokens t(bundle_out);
  if (t.header().rfind("# Bundle file v0.3", 0) != 0)
    throw InputError({bundle_out.string(), 1}, fmt::format("expected the header '# Bundle file v0.3' (got '{}')", t.header().substr(0, 40)));
  BundlerModel m;
  // Counts bounded by what the file can hold (a camera is 15 numbers, a point at least 7): a
  // corrupt count must not reserve gigabytes.
  const long cameras = t.whole("the number of cameras", 0, 10'000'000);
  const long points = t.whole("the number of points", 0, 1'000'000'000);
  m.cameras.resize(static_cast<std::size_t>(cameras));
  for (auto& c : m.cameras) {
    const std::size_t n = t.line();
    c.f = t.number("focal length"), c.k1 = t.number("k1"), c.k2 = t.number("k2");
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) c.R(r, k) = t.number("rotation");
    for (int k = 0; k < 3; ++k) c.t(k) = t.number("translation");
    if (!c.registered()) continue;
    if (!(c.f > 0)) throw InputError({bundle_out.string(), n}, fmt::format("camera {}: focal length {} is not positive", &c - m.cameras.data(), c.f));
    const double orth = (c.R * c.R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!(orth < 1e-4 && c.R.determinant() > 0))
      throw InputError({bundle_out.string(), n}, fmt::format("camera {}: the rotation is not one (|R R^T - I| = {:.3g}, det {:.4g})", &c - m.cameras.data(),
                                                            orth, c.R.determinant()));
  }
  for (long p = 0; p < points; ++p) {
    if (t.done()) throw InputError({bundle_out.string(), t.line()}, fmt::format("the header says {} points, the file holds {}", points, p));
    BundlerPoint pt;
    for (int k = 0; k < 3; ++k) pt.position(k) = t.number("point position");
    const long r = t.whole("colour", 0, 255), g = t.whole("colour", 0, 255), b = t.whole("colour", 0, 255);
    pt.colour = Rgb8{static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(b)};
    const long views = t.whole("the number of views", 0, cameras);
    for (long v = 0; v < views; ++v) {
      const std::size_t n = t.line();
      BundlerView w;
      w.camera = static_cast<int>(t.whole("view camera", 0, std::max(0L, cameras - 1)));
      w.key = static_cast<int>(t.whole("view key", 0, 2'000'000'000));
      w.xy.x() = t.number("view x"), w.xy.y() = t.number("view y");
      if (!m.cameras[static_cast<std::size_t>(w.camera)].registered())
        throw InputError({bundle_out.string(), n}, fmt::format("point {} is seen by camera {}, which was not reconstructed (f = 0)", p, w.camera));
      pt.views.push_back(w);
    }
    m.points.push_back(std::move(pt));
  }
  if (!t.done()) throw InputError({bundle_out.string(), t.line()}, fmt::format("more numbers than the header's {} cameras and {} points", cameras, points));

  std::ifstream in(list_txt);
  if (!in) throw InputError({list_txt.string()}, "cannot open the file");
  std::map<std::string, std::size_t> seen;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    std::istringstream s(line);
    std::string path;
    if (!(s >> path)) continue;  // a blank line (a trailing one)
    // Bundler's list may add "0 FOCAL" (the EXIF focal length it started from) after the path.
    const std::string name = fs::path(path).filename().string();
    if (const auto [it, added] = seen.emplace(name, n); !added)
      throw InputError({list_txt.string(), n}, fmt::format("image '{}' is listed twice (first on line {})", name, it->second));
    m.names.push_back(name);
  }
  if (m.names.size() != m.cameras.size())
    throw InputError({list_txt.string()}, fmt::format("{} images listed, {} cameras in {}: the list must name one image per camera, in order",
                                                      m.names.size(), m.cameras.size(), bundle_out.filename().string()));
  return m;
}

Pose pose_of(const BundlerCamera& c) {
  // Bundler's camera axes are pitlab's with y and z negated.
  const Eigen::Matrix3d cam_from_world = Eigen::Vector3d(1, -1, -1).asDiagonal() * c.R;
  Pose p;
  p.world_from_cam = cam_from_world.transpose();
  p.centre = -c.R.transpose() * c.t;
  return p;
}

Eigen::Vector2d pixel_of(const Eigen::Vector2d& xy, int width_px, int height_px) {
  return {xy.x() + 0.5 * (width_px - 1), 0.5 * (height_px - 1) - xy.y()};
}

Camera camera_of(const BundlerCamera& c, int width_px, int height_px) {
  Camera cam;
  cam.model = "Bundler";
  cam.width_px = width_px, cam.height_px = height_px;
  cam.fx_px = cam.fy_px = c.f;
  cam.cx_px = 0.5 * (width_px - 1), cam.cy_px = 0.5 * (height_px - 1);
  cam.distortion.k1 = c.k1, cam.distortion.k2 = c.k2;
  return cam;
}

}  // namespace pitlab

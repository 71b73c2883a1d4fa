#include "pitlab/core/metashape_io.hpp"

#include <Eigen/Dense>
#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <sstream>

#include "pitlab/core/error.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab {
namespace fs = std::filesystem;
namespace pt = boost::property_tree;
namespace {

struct Reader {
  fs::path file;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const { throw InputError({file.string(), 0, 0, where}, what); }
  std::vector<double> numbers(const std::string& text, const std::string& where) const {
    return finite_numbers(text, {file.string(), 0, 0, where});
  }
  double number(const pt::ptree& node, const std::string& path, const std::string& where, std::optional<double> fallback = std::nullopt) const {
    const auto v = node.get_optional<std::string>(path);
    if (!v) {
      if (fallback) return *fallback;
      fail(where + "/" + path, "missing");
    }
    const std::vector<double> x = numbers(*v, where + "/" + path);
    if (x.size() != 1) fail(where + "/" + path, "not one number");
    return x.front();
  }
  int whole(const pt::ptree& node, const std::string& path, const std::string& where) const {
    const double x = number(node, path, where);
    if (!(x == std::floor(x) && std::abs(x) < 2e9)) fail(where + "/" + path, fmt::format("{} is not a whole number", x));
    return static_cast<int>(x);
  }
};

}  // namespace

MetashapeModel read_metashape_xml(const fs::path& path) {
  const Reader r{path};
  pt::ptree doc;
  try {
    pt::read_xml(path.string(), doc);
  } catch (const pt::xml_parser_error& e) {
    if (!fs::exists(path)) throw InputError({path.string()}, "cannot open the file");
    throw InputError({path.string(), e.line()}, fmt::format("malformed XML: {}", e.message()));
  }
  const auto chunk_opt = doc.get_child_optional("document.chunk");
  if (!chunk_opt) r.fail("document/chunk", "missing: not a Metashape camera export (File > Export > Export Cameras, Agisoft XML)");
  const pt::ptree& chunk = *chunk_opt;
  MetashapeModel m;
  if (const auto sensors = chunk.get_child_optional("sensors"))
    for (const auto& [tag, s] : *sensors) {
      if (tag != "sensor") continue;
      MetashapeSensor sensor;
      sensor.id = r.whole(s, "<xmlattr>.id", "sensor");
      const std::string where = fmt::format("sensor {}", sensor.id);
      sensor.label = s.get<std::string>("<xmlattr>.label", "");
      const std::string type = s.get<std::string>("<xmlattr>.type", "frame");
      if (type != "frame") r.fail(where, "type '" + type + "' is not supported (frame cameras only)");
      // The adjusted calibration where there is one, else the only one.
      const pt::ptree* cal = nullptr;
      for (const auto& [ctag, c] : s)
        if (ctag == "calibration" && (!cal || c.get<std::string>("<xmlattr>.class", "") == "adjusted")) cal = &c;
      if (!cal) r.fail(where, "no calibration: Metashape writes one once the cameras are aligned");
      const auto res_opt = cal->get_child_optional("resolution") ? cal->get_child_optional("resolution") : s.get_child_optional("resolution");
      if (!res_opt) r.fail(where + "/resolution", "missing");
      const pt::ptree& res = *res_opt;
      sensor.width = r.whole(res, "<xmlattr>.width", where + "/resolution");
      sensor.height = r.whole(res, "<xmlattr>.height", where + "/resolution");
      if (!(sensor.width > 0 && sensor.height > 0)) r.fail(where + "/resolution", "not a positive size");
      const std::string cw = where + "/calibration";
      sensor.f = r.number(*cal, "f", cw);
      if (!(sensor.f > 0)) r.fail(cw + "/f", "the focal length is not positive");
      sensor.cx = r.number(*cal, "cx", cw, 0.0), sensor.cy = r.number(*cal, "cy", cw, 0.0);
      sensor.b1 = r.number(*cal, "b1", cw, 0.0), sensor.b2 = r.number(*cal, "b2", cw, 0.0);
      sensor.k1 = r.number(*cal, "k1", cw, 0.0), sensor.k2 = r.number(*cal, "k2", cw, 0.0), sensor.k3 = r.number(*cal, "k3", cw, 0.0);
      sensor.k4 = r.number(*cal, "k4", cw, 0.0);
      sensor.p1 = r.number(*cal, "p1", cw, 0.0), sensor.p2 = r.number(*cal, "p2", cw, 0.0);
      if (sensor.b2 != 0.0) r.fail(cw + "/b2", fmt::format("a skew of {} px: pitlab's camera has none", sensor.b2));
      if (sensor.k4 != 0.0) r.fail(cw + "/k4", "K4: pitlab's camera (OpenCV's) has radial terms to k3 only");
      m.sensors.push_back(sensor);
    }
  std::map<int, bool> sensor_ids;
  for (const auto& s : m.sensors) sensor_ids[s.id] = true;
  // Cameras at the top level of <cameras> and inside its <group>s.
  auto camera = [&](const pt::ptree& c) {
    MetashapeCamera cam;
    cam.id = r.whole(c, "<xmlattr>.id", "camera");
    const std::string where = fmt::format("camera {}", cam.id);
    cam.sensor_id = r.whole(c, "<xmlattr>.sensor_id", where);
    cam.label = c.get<std::string>("<xmlattr>.label", "");
    if (!sensor_ids.count(cam.sensor_id)) r.fail(where, fmt::format("sensor {} is not among the sensors", cam.sensor_id));
    if (const auto t = c.get_optional<std::string>("transform")) {
      const std::vector<double> v = r.numbers(*t, where + "/transform");
      if (v.size() != 16) r.fail(where + "/transform", fmt::format("{} numbers, not 16", v.size()));
      Eigen::Matrix4d T;
      for (int k = 0; k < 16; ++k) T(k / 4, k % 4) = v[static_cast<std::size_t>(k)];
      const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
      const double orth = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
      if (!(orth < 1e-5 && R.determinant() > 0 && T.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1))))
        r.fail(where + "/transform", fmt::format("not a rigid motion (|R R^T - I| = {:.3g})", orth));
      cam.transform = T;
    }
    m.cameras.push_back(cam);
  };
  if (const auto cameras = chunk.get_child_optional("cameras"))
    for (const auto& [tag, c] : *cameras) {
      if (tag == "camera") camera(c);
      if (tag == "group")
        for (const auto& [gtag, gc] : c)
          if (gtag == "camera") camera(gc);
    }
  std::map<int, std::size_t> marker_index;
  if (const auto markers = chunk.get_child_optional("markers"))
    for (const auto& [tag, mk] : *markers) {
      if (tag != "marker") continue;
      MetashapeMarker marker;
      marker.id = r.whole(mk, "<xmlattr>.id", "marker");
      marker.label = mk.get<std::string>("<xmlattr>.label", "");
      if (const auto ref = mk.get_child_optional("reference"))
        if (ref->get_optional<std::string>("<xmlattr>.x")) {
          const std::string where = fmt::format("marker {}/reference", marker.id);
          marker.reference = Eigen::Vector3d(r.number(*ref, "<xmlattr>.x", where), r.number(*ref, "<xmlattr>.y", where), r.number(*ref, "<xmlattr>.z", where));
        }
      marker_index[marker.id] = m.markers.size();
      m.markers.push_back(marker);
    }
  if (const auto frames = chunk.get_child_optional("frames"))
    for (const auto& [tag, fr] : *frames) {
      if (tag != "frame") continue;
      const auto frame_markers = fr.get_child_optional("markers");
      if (!frame_markers) continue;
      for (const auto& [mtag, mk] : *frame_markers) {
        if (mtag != "marker") continue;
        const int id = r.whole(mk, "<xmlattr>.marker_id", "frame/markers/marker");
        const auto it = marker_index.find(id);
        if (it == marker_index.end()) r.fail(fmt::format("frame/markers/marker {}", id), "not among the chunk's markers");
        for (const auto& [ltag, loc] : mk) {
          if (ltag != "location") continue;
          const std::string where = fmt::format("marker {}/location", id);
          const int cam = r.whole(loc, "<xmlattr>.camera_id", where);
          m.markers[it->second].projections.emplace_back(cam, Eigen::Vector2d(r.number(loc, "<xmlattr>.x", where), r.number(loc, "<xmlattr>.y", where)));
        }
      }
    }
  if (const auto t = chunk.get_child_optional("transform")) {
    m.has_transform = true;
    if (const auto rot = t->get_optional<std::string>("rotation")) {
      const std::vector<double> v = r.numbers(*rot, "chunk/transform/rotation");
      if (v.size() != 9) r.fail("chunk/transform/rotation", "not 9 numbers");
      for (int k = 0; k < 9; ++k) m.rotation(k / 3, k % 3) = v[static_cast<std::size_t>(k)];
    }
    if (const auto tr = t->get_optional<std::string>("translation")) {
      const std::vector<double> v = r.numbers(*tr, "chunk/transform/translation");
      if (v.size() != 3) r.fail("chunk/transform/translation", "not 3 numbers");
      m.translation = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    m.scale = r.number(*t, "scale", "chunk/transform", 1.0);
  }
  m.reference = chunk.get<std::string>("reference", "");
  return m;
}

Pose pose_of(const MetashapeCamera& c) {
  Pose p;
  p.world_from_cam = c.transform->topLeftCorner<3, 3>();
  p.centre = c.transform->topRightCorner<3, 1>();
  return p;
}

Camera camera_of(const MetashapeSensor& s) {
  Camera cam;
  cam.model = "Metashape " + s.label;
  cam.width_px = s.width, cam.height_px = s.height;
  cam.fx_px = s.f + s.b1, cam.fy_px = s.f;
  // Metashape's centre w / 2 is the image's middle with the corner at 0: (w - 1) / 2 in pitlab's.
  cam.cx_px = 0.5 * s.width + s.cx - 0.5, cam.cy_px = 0.5 * s.height + s.cy - 0.5;
  cam.distortion = {s.k1, s.k2, s.k3, s.p2, s.p1};  // OpenCV's p1 is Metashape's P2
  return cam;
}

Eigen::Vector2d pixel_of_metashape(const Eigen::Vector2d& xy) { return xy - Eigen::Vector2d(0.5, 0.5); }

}  // namespace pitlab

#include "pitlab/core/polygon_io.hpp"

#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/csv.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

Polygon read_csv_polygon(const fs::path& path, const Frame& default_frame) {
  CsvReader csv(path, ',');
  Polygon poly;
  poly.frame = default_frame;
  if (!csv.next()) throw InputError({path.string()}, "file has no header line 'x,y'");
  const auto& h = csv.fields();
  const bool with_ring = h.size() == 3 && h[2] == "ring";
  if (h.size() < 2 || h[0] != "x" || h[1] != "y" || (h.size() == 3 && !with_ring) || h.size() > 3)
    throw InputError({path.string(), csv.line()}, "header must be 'x,y' or 'x,y,ring'");
  if (auto f = comment_value(csv.comments(), "frame"); !f.empty()) poly.frame = Frame::parse(f, {path.string(), 0, 0, "comment 'frame'"});
  while (csv.next()) {
    if (csv.fields().size() != h.size())
      throw InputError(csv.where(0), fmt::format("expected {} fields, found {}", h.size(), csv.fields().size()));
    const Eigen::Vector2d p(csv.number(0, "x"), csv.number(1, "y"));
    if (!p.allFinite()) throw InputError(csv.where(0), "vertex is NaN or infinite");
    std::size_t ring = 0;
    if (with_ring) {
      const double r = csv.number(2, "ring");
      if (r < 0 || r != std::floor(r)) throw InputError(csv.where(2, "column 'ring'"), "ring must be an integer >= 0");
      // Holes are numbered 1, 2, ... in order: a number further on would allocate every ring before it.
      if (r > static_cast<double>(poly.holes.size() + 1))
        throw InputError(csv.where(2, "column 'ring'"), fmt::format("ring {} before ring {}: holes are numbered 1, 2, ... in order", r,
                                                                    poly.holes.size() + 1));
      ring = static_cast<std::size_t>(r);
    }
    if (ring == 0) {
      poly.outer.push_back(p);
    } else {
      if (poly.holes.size() < ring) poly.holes.resize(ring);
      poly.holes[ring - 1].push_back(p);
    }
  }
  return poly;
}

Ring json_ring(const json& coords, const std::string& file) {
  if (!coords.is_array()) throw InputError({file, 0, 0, "coordinates"}, "a polygon ring must be an array of positions");
  Ring ring;
  for (const auto& c : coords) {
    if (!c.is_array() || c.size() < 2 || !c[0].is_number() || !c[1].is_number())
      throw InputError({file, 0, 0, fmt::format("coordinates[{}]", ring.size())}, "a position must be [x, y]");
    ring.emplace_back(c[0].get<double>(), c[1].get<double>());
  }
  // GeoJSON closes rings by repeating the first position; pitlab stores open rings.
  if (ring.size() > 1 && ring.front() == ring.back()) ring.pop_back();
  return ring;
}

// The "type" member of a GeoJSON object; empty when the node is not an object or has no string type.
std::string type_of(const json& j) {
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string()) return {};
  return j["type"].get<std::string>();
}

Polygon read_geojson_polygon(const fs::path& path, const Frame& default_frame) {
  const json doc = read_json(path);
  Polygon poly;
  poly.frame = default_frame.is_named() ? default_frame : Frame::wgs84();
  if (!doc.is_object()) throw InputError({path.string()}, "a GeoJSON file holds an object (a Polygon, Feature or FeatureCollection)");
  if (doc.contains("pitlab_frame") && doc["pitlab_frame"].is_string())
    poly.frame = Frame::parse(doc["pitlab_frame"].get<std::string>(), {path.string(), 0, 0, "pitlab_frame"});
  const json* geom = &doc;
  if (type_of(doc) == "FeatureCollection") {
    if (!doc.contains("features") || !doc["features"].is_array() || doc["features"].empty())
      throw InputError({path.string(), 0, 0, "features"}, "FeatureCollection has no features");
    geom = &doc["features"][0];
  }
  if (type_of(*geom) == "Feature") {
    if (!geom->contains("geometry")) throw InputError({path.string(), 0, 0, "geometry"}, "Feature has no geometry");
    geom = &(*geom)["geometry"];
  }
  if (type_of(*geom) != "Polygon")
    throw InputError({path.string(), 0, 0, "type"},
                     fmt::format("expected a GeoJSON Polygon, found '{}'", type_of(*geom).empty() ? "(none)" : type_of(*geom)));
  if (!geom->contains("coordinates")) throw InputError({path.string(), 0, 0, "coordinates"}, "Polygon has no coordinates");
  const json& rings = (*geom)["coordinates"];
  if (!rings.is_array() || rings.empty()) throw InputError({path.string(), 0, 0, "coordinates"}, "Polygon has no rings");
  poly.outer = json_ring(rings[0], path.string());
  for (std::size_t i = 1; i < rings.size(); ++i) poly.holes.push_back(json_ring(rings[i], path.string()));
  return poly;
}

json ring_json(const Ring& r) {
  json a = json::array();
  for (const auto& p : r) a.push_back({p.x(), p.y()});
  if (!r.empty()) a.push_back({r.front().x(), r.front().y()});
  return a;
}

}  // namespace

Polygon read_polygon(const fs::path& path, const Frame& default_frame) {
  const std::string ext = lower_extension(path);
  Polygon poly;
  if (ext == ".csv") poly = read_csv_polygon(path, default_frame);
  else if (ext == ".geojson" || ext == ".json") {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError({path.string()}, "no such file");
    poly = read_geojson_polygon(path, default_frame);
  } else
    throw InputError({path.string()}, fmt::format("unknown polygon extension '{}' (expected .csv or .geojson)", ext));
  if (const std::string p = poly.problem(); !p.empty()) throw InputError({path.string()}, p);
  return poly;
}

void write_polygon_geojson(const fs::path& path, const Polygon& poly) {
  json rings = json::array({ring_json(poly.outer)});
  for (const auto& h : poly.holes) rings.push_back(ring_json(h));
  json doc = {{"type", "Feature"},
              {"properties", json::object()},
              {"geometry", {{"type", "Polygon"}, {"coordinates", rings}}}};
  if (poly.frame.kind() != FrameKind::Wgs84) doc["pitlab_frame"] = poly.frame.to_string();
  write_text_atomically(path, doc.dump(1) + "\n");
}

void write_polygon_csv(const fs::path& path, const Polygon& poly) {
  std::string text = fmt::format("# frame: {}\nx,y,ring\n", poly.frame.to_string());
  auto ring = [&](const Ring& r, std::size_t k) {
    for (const auto& p : r) text += fmt::format("{},{},{}\n", p.x(), p.y(), k);
  };
  ring(poly.outer, 0);
  for (std::size_t i = 0; i < poly.holes.size(); ++i) ring(poly.holes[i], i + 1);
  write_text_atomically(path, text);
}

}  // namespace pitlab

#include "pitlab/core/image_list.hpp"

#include <cmath>
#include <fmt/format.h>
#include <set>

#include "pitlab/core/csv.hpp"
#include "pitlab/core/error.hpp"

namespace pitlab {

ImageList read_image_list(const std::filesystem::path& path) {
  CsvReader csv(path, ',');
  if (!csv.next()) throw InputError({path.string()}, "empty image list (expected a header line with a 'name' column)");
  std::vector<std::string> header;
  for (auto f : csv.fields()) header.emplace_back(f);
  auto column = [&](const char* key) -> int {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == key) return static_cast<int>(i);
    return -1;
  };
  const int name = column("name");
  if (name < 0) throw InputError(csv.where(0), "the header has no 'name' column");
  // Columns are read by name: one pitlab does not know (x for x_m, a typo) would be dropped without
  // a word, and the positions with it.
  static const std::set<std::string> kKnown{"name", "time_s", "x_m", "y_m", "z_m", "lat_deg", "lon_deg", "h_m", "yaw_deg", "pitch_deg", "roll_deg"};
  for (std::size_t i = 0; i < header.size(); ++i)
    if (!kKnown.count(header[i]))
      throw InputError(csv.where(i, "column '" + header[i] + "'"),
                       "unknown column (known: name, time_s, x_m, y_m, z_m with a '# frame' comment, lat_deg, lon_deg, h_m, yaw_deg, pitch_deg, roll_deg)");
  const int x = column("x_m"), y = column("y_m"), z = column("z_m");
  const int lat = column("lat_deg"), lon = column("lon_deg"), h = column("h_m");
  const std::string frame_text = comment_value(csv.comments(), "frame");
  const bool xyz = x >= 0 && y >= 0 && z >= 0 && !frame_text.empty();
  const bool geodetic = lat >= 0 && lon >= 0 && h >= 0;
  if (x >= 0 && !xyz && !geodetic)
    throw InputError({path.string()}, "x_m/y_m/z_m need a '# frame: ...' comment naming their frame (or lat_deg/lon_deg/h_m columns)");
  ImageList list;
  if (xyz) list.frame = Frame::parse(frame_text, Location{path.string()});
  if (xyz && !list.frame.is_named())
    // Positions in a frame pitlab cannot place would be dropped later without a word (issue 27).
    throw InputError({path.string(), 0, 0, "comment 'frame'"},
                     fmt::format("x_m/y_m/z_m in frame '{}': positions need a named frame (ENU(lat,lon,h) of the grid's origin, UTM<zone><N|S>, "
                                 "WGS84, EPSG:<code>, or LOCAL(name) for a site grid without a geodetic anchor)",
                                 frame_text));
  std::optional<LocalEnu> enu;
  std::set<std::string> names;
  auto number = [&](int col, const char* what) {
    if (col >= static_cast<int>(csv.fields().size())) throw InputError(csv.where(static_cast<std::size_t>(col)), std::string("missing ") + what);
    const double v = csv.number(static_cast<std::size_t>(col), what);
    if (!std::isfinite(v)) throw InputError(csv.where(static_cast<std::size_t>(col)), std::string(what) + " is not a finite number");
    return v;
  };
  while (csv.next()) {
    ImageRecord r;
    if (name >= static_cast<int>(csv.fields().size()) || csv.fields()[static_cast<std::size_t>(name)].empty())
      throw InputError(csv.where(static_cast<std::size_t>(name)), "missing image name");
    r.name = std::string(csv.fields()[static_cast<std::size_t>(name)]);
    if (!names.insert(r.name).second) throw InputError(csv.where(static_cast<std::size_t>(name)), "image '" + r.name + "' is listed twice");
    if (xyz) {
      r.position = Eigen::Vector3d(number(x, "x_m"), number(y, "y_m"), number(z, "z_m"));
    } else if (geodetic) {
      const Geodetic g{number(lat, "lat_deg"), number(lon, "lon_deg"), number(h, "h_m")};
      if (!(g.lat_deg >= -90 && g.lat_deg <= 90))
        throw InputError(csv.where(static_cast<std::size_t>(lat), "column 'lat_deg'"), fmt::format("latitude {} outside [-90, 90]", g.lat_deg));
      if (!(g.lon_deg >= -180 && g.lon_deg <= 180))
        throw InputError(csv.where(static_cast<std::size_t>(lon), "column 'lon_deg'"), fmt::format("longitude {} outside [-180, 180]", g.lon_deg));
      if (!enu) enu.emplace(g), list.frame = Frame::enu(g);
      r.position = enu->enu_from_geodetic(g);
    }
    list.images.push_back(std::move(r));
  }
  if (list.images.empty()) throw InputError({path.string()}, "the image list has no images");
  return list;
}

}  // namespace pitlab

#include "pitlab/core/frame.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <vector>

#include "pitlab/core/error.hpp"
#include "pitlab/core/text.hpp"
#include "proj_crs.hpp"

namespace pitlab {
namespace {

const GeographicLib::Geocentric& wgs84() { return GeographicLib::Geocentric::WGS84(); }

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

std::string strip_spaces(std::string_view s) {
  std::string out;
  for (char c : s)
    if (!std::isspace(static_cast<unsigned char>(c))) out += c;
  return out;
}

// core/text.hpp's parser, finite values only, as the exception the frame parser reports.
double finite_number(std::string_view s, std::string_view what) {
  const std::optional<double> v = pitlab::parse_double(s);
  if (!v || !std::isfinite(*v)) throw std::invalid_argument(fmt::format("{} '{}' is not a number", what, s));
  return *v;
}

// A zone number as written in a frame name: a whole number 1..60 (checked before the conversion
// to int, which is undefined for a double out of int's range: "UTM1e300N").
int parse_zone(std::string_view s) {
  const double v = finite_number(s, "UTM zone");
  if (!(v >= 1 && v <= 60)) throw std::invalid_argument(fmt::format("UTM zone {} outside [1, 60]", s));
  if (v != std::floor(v)) throw std::invalid_argument(fmt::format("UTM zone {} is not a whole number", s));
  return static_cast<int>(v);
}

void check_geodetic(const Geodetic& g) {
  if (!(g.lat_deg >= -90.0 && g.lat_deg <= 90.0))
    throw std::invalid_argument(fmt::format("latitude {} outside [-90, 90]", g.lat_deg));
  if (!(g.lon_deg >= -180.0 && g.lon_deg <= 180.0))
    throw std::invalid_argument(fmt::format("longitude {} outside [-180, 180]", g.lon_deg));
  if (!std::isfinite(g.h_m)) throw std::invalid_argument("height is not finite");
}

}  // namespace

Frame Frame::enu(const Geodetic& anchor) {
  check_geodetic(anchor);
  Frame f;
  f.kind_ = FrameKind::LocalEnu;
  f.anchor_ = anchor;
  return f;
}

Frame Frame::ecef() {
  Frame f;
  f.kind_ = FrameKind::Ecef;
  return f;
}

Frame Frame::wgs84() {
  Frame f;
  f.kind_ = FrameKind::Wgs84;
  return f;
}

Frame Frame::utm(int zone, bool north) {
  if (zone < 1 || zone > 60) throw std::invalid_argument(fmt::format("UTM zone {} outside [1, 60]", zone));
  Frame f;
  f.kind_ = FrameKind::Utm;
  f.zone_ = zone;
  f.north_ = north;
  return f;
}

Frame Frame::utm_for(const Geodetic& point) {
  check_geodetic(point);
  return utm(GeographicLib::UTMUPS::StandardZone(point.lat_deg, point.lon_deg), point.lat_deg >= 0.0);
}

bool Frame::local_name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == ' ' || c == '_' || c == '-' || c == '.'; }

Frame Frame::local(std::string_view name) {
  const std::string_view n = trim(name);
  if (n.empty() || n.size() > 64) throw std::invalid_argument(fmt::format("local grid name '{}': 1-64 characters expected", name));
  for (const char c : n)
    if (!local_name_char(c))
      throw std::invalid_argument(fmt::format("local grid name '{}': only letters, digits, space, '_', '-' and '.' (not '{}')", name, c));
  Frame f;
  f.kind_ = FrameKind::Local;
  f.name_ = std::string(n);
  return f;
}

Frame Frame::epsg(int code) {
  if (code == 4978) return ecef();
  if (code == 4979 || code == 4326) return wgs84();
  if ((code > 32600 && code <= 32660) || (code > 32700 && code <= 32760)) return utm(code % 100, code < 32700);
  if (code <= 0) throw std::invalid_argument(fmt::format("EPSG:{} is not an EPSG code", code));
  const auto crs = detail::proj_crs(code);
  Frame f;
  f.kind_ = FrameKind::Epsg;
  f.code_ = code;
  f.geographic_ = crs->geographic();
  return f;
}

std::string Frame::epsg_name() const { return kind_ == FrameKind::Epsg ? detail::proj_crs(code_)->name() : std::string(); }
std::string Frame::epsg_wkt() const { return kind_ == FrameKind::Epsg ? detail::proj_crs(code_)->wkt() : std::string(); }
std::string Frame::epsg_operation() const {
  if (kind_ != FrameKind::Epsg) return "";
  const auto [name, accuracy] = detail::proj_crs(code_)->last_operation();
  if (name.empty()) return "";
  return accuracy >= 0 ? fmt::format("{} (accuracy {} m)", name, accuracy) : fmt::format("{} (accuracy unknown)", name);
}

Frame Frame::parse(std::string_view text) {
  const std::string s = upper(strip_spaces(text));
  if (s.empty() || s == "UNKNOWN" || s == "LOCAL") return Frame();
  if (s.starts_with("LOCAL(") && s.ends_with(")")) {
    // The name as written (its case and inner spaces kept).
    const std::string_view t = trim(text);
    const std::size_t open = t.find('(');
    return local(t.substr(open + 1, t.size() - open - 2));
  }
  if (s == "ECEF" || s == "EPSG:4978") return ecef();
  if (s == "WGS84" || s == "EPSG:4979" || s == "EPSG:4326") return wgs84();
  if (s.starts_with("ENU(") && s.ends_with(")")) {
    const std::string_view body(s.data() + 4, s.size() - 5);
    std::vector<std::string_view> parts;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= body.size(); ++i) {
      if (i == body.size() || body[i] == ',') {
        parts.push_back(body.substr(start, i - start));
        start = i + 1;
      }
    }
    if (parts.size() != 3) throw std::invalid_argument("ENU frame needs ENU(lat_deg,lon_deg,h_m)");
    return enu({finite_number(parts[0], "latitude"), finite_number(parts[1], "longitude"),
                finite_number(parts[2], "height")});
  }
  if (s.starts_with("EPSG:326") || s.starts_with("EPSG:327")) {
    const int zone = parse_zone(std::string_view(s).substr(8));
    return utm(zone, s[7] == '6');
  }
  if (s.starts_with("UTM") && s.size() > 4 && (s.back() == 'N' || s.back() == 'S')) {
    const int zone = parse_zone(std::string_view(s).substr(3, s.size() - 4));
    return utm(zone, s.back() == 'N');
  }
  if (s.starts_with("EPSG:")) {
    const double v = finite_number(std::string_view(s).substr(5), "EPSG code");
    if (!(v >= 1 && v <= 999999 && v == std::floor(v))) throw std::invalid_argument(fmt::format("EPSG code {} is not a whole number 1-999999", s.substr(5)));
    return epsg(static_cast<int>(v));
  }
  throw std::invalid_argument(fmt::format(
      "unknown frame '{}' (expected ENU(lat,lon,h), ECEF, WGS84, UTM<zone><N|S>, EPSG:<code>, LOCAL(name) or unknown)", text));
}

Frame Frame::parse(std::string_view text, const Location& where) {
  try {
    return parse(text);
  } catch (const std::invalid_argument& e) {
    throw InputError(where, e.what());
  }
}

int Frame::epsg() const {
  switch (kind_) {
    case FrameKind::Ecef: return 4978;
    case FrameKind::Wgs84: return 4979;
    case FrameKind::Utm: return (north_ ? 32600 : 32700) + zone_;
    case FrameKind::Epsg: return code_;
    default: return 0;
  }
}

std::string Frame::to_string() const {
  switch (kind_) {
    case FrameKind::LocalEnu:
      return fmt::format("ENU({},{},{})", anchor_.lat_deg, anchor_.lon_deg, anchor_.h_m);
    case FrameKind::Ecef: return "ECEF";
    case FrameKind::Wgs84: return "WGS84";
    case FrameKind::Utm: return fmt::format("UTM{}{}", zone_, north_ ? 'N' : 'S');
    case FrameKind::Epsg: return fmt::format("EPSG:{}", code_);
    case FrameKind::Local: return fmt::format("LOCAL({})", name_);
    default: return "unknown";
  }
}

bool Frame::operator==(const Frame& o) const {
  if (kind_ != o.kind_) return false;
  if (kind_ == FrameKind::LocalEnu)
    return anchor_.lat_deg == o.anchor_.lat_deg && anchor_.lon_deg == o.anchor_.lon_deg && anchor_.h_m == o.anchor_.h_m;
  if (kind_ == FrameKind::Utm) return zone_ == o.zone_ && north_ == o.north_;
  if (kind_ == FrameKind::Epsg) return code_ == o.code_;
  if (kind_ == FrameKind::Local) return name_ == o.name_;
  return true;
}

Eigen::Vector3d ecef_from_geodetic(const Geodetic& g) {
  Eigen::Vector3d x;
  wgs84().Forward(g.lat_deg, g.lon_deg, g.h_m, x.x(), x.y(), x.z());
  return x;
}

Geodetic geodetic_from_ecef(const Eigen::Vector3d& x) {
  Geodetic g;
  wgs84().Reverse(x.x(), x.y(), x.z(), g.lat_deg, g.lon_deg, g.h_m);
  return g;
}

UtmCoordinate utm_from_geodetic(const Geodetic& g, int zone) {
  UtmCoordinate u;
  double gamma = 0.0, k = 0.0;
  const int setzone = zone >= 1 ? zone : GeographicLib::UTMUPS::STANDARD;
  try {
    GeographicLib::UTMUPS::Forward(g.lat_deg, g.lon_deg, u.zone, u.north, u.easting_m, u.northing_m, gamma, k,
                                   setzone);
  } catch (const GeographicLib::GeographicErr& e) {
    throw Error(fmt::format("latitude {} longitude {} has no UTM coordinates{}: {}", g.lat_deg, g.lon_deg,
                            zone >= 1 ? fmt::format(" in zone {}", zone) : std::string(), e.what()));
  }
  return u;
}

UtmCoordinate utm_from_geodetic(const Geodetic& g, int zone, bool north) {
  UtmCoordinate u = utm_from_geodetic(g, zone);
  if (u.north == north) return u;
  // A point across the equator from the frame's hemisphere: GeographicLib puts it in its own
  // hemisphere's false northing; Transfer moves it to the frame's, continuing the northing across
  // the equator, and Reverse checks it against that hemisphere's range (GeographicLib's: -9,100 to
  // 9,600 km north, 900 to 19,600 km south), refusing it where that ends.
  UtmCoordinate t;
  t.north = north;
  try {
    GeographicLib::UTMUPS::Transfer(u.zone, u.north, u.easting_m, u.northing_m, u.zone, north, t.easting_m,
                                    t.northing_m, t.zone);
    double lat = 0.0, lon = 0.0;
    GeographicLib::UTMUPS::Reverse(t.zone, north, t.easting_m, t.northing_m, lat, lon);
  } catch (const GeographicLib::GeographicErr&) {
    throw Error(fmt::format("latitude {} longitude {} lies outside UTM {}{}'s range: use UTM{}{}", g.lat_deg,
                            g.lon_deg, u.zone, north ? 'N' : 'S', u.zone, north ? 'S' : 'N'));
  }
  return t;
}

Geodetic geodetic_from_utm(const UtmCoordinate& u, double h_m) {
  Geodetic g;
  g.h_m = h_m;
  try {
    GeographicLib::UTMUPS::Reverse(u.zone, u.north, u.easting_m, u.northing_m, g.lat_deg, g.lon_deg);
  } catch (const GeographicLib::GeographicErr& e) {
    throw Error(fmt::format("easting {} northing {} is not a UTM {}{} coordinate: {}", u.easting_m, u.northing_m,
                            u.zone, u.north ? 'N' : 'S', e.what()));
  }
  return g;
}

LocalEnu::LocalEnu(const Geodetic& anchor) : anchor_(anchor) {
  check_geodetic(anchor);
  origin_ecef_ = ecef_from_geodetic(anchor);
  // GeographicLib returns the row-major rotation from local (ENU) to geocentric axes.
  std::vector<double> m(9);
  double x, y, z;
  wgs84().Forward(anchor.lat_deg, anchor.lon_deg, anchor.h_m, x, y, z, m);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) ecef_from_enu_(r, c) = m[static_cast<std::size_t>(3 * r + c)];
}

Eigen::Vector3d LocalEnu::enu_from_ecef(const Eigen::Vector3d& x) const {
  return ecef_from_enu_.transpose() * (x - origin_ecef_);
}
Eigen::Vector3d LocalEnu::ecef_from_enu(const Eigen::Vector3d& e) const { return origin_ecef_ + ecef_from_enu_ * e; }
Eigen::Vector3d LocalEnu::enu_from_geodetic(const Geodetic& g) const { return enu_from_ecef(ecef_from_geodetic(g)); }
Geodetic LocalEnu::geodetic_from_enu(const Eigen::Vector3d& e) const { return geodetic_from_ecef(ecef_from_enu(e)); }

FrameConverter::FrameConverter(const Frame& from, const Frame& to) : from_(from), to_(to) {
  identity_ = from == to;
  if (identity_) return;
  if (from.kind() == FrameKind::Local || to.kind() == FrameKind::Local)
    throw Error(fmt::format("cannot convert between frames {} and {}: a local grid has no geodetic anchor in pitlab (give data in "
                            "one frame, or convert them with the grid's own definition, e.g. its EPSG code or ENU origin)",
                            from.to_string(), to.to_string()));
  if (!from.is_georeferenced() || !to.is_georeferenced())
    throw Error(fmt::format("cannot convert between frames {} and {}: a frame without georeference can only be "
                            "related to others by a similarity transform (Helmert)",
                            from.to_string(), to.to_string()));
  if (from.kind() == FrameKind::LocalEnu) from_enu_ = std::make_shared<LocalEnu>(from.anchor());
  if (to.kind() == FrameKind::LocalEnu) to_enu_ = std::make_shared<LocalEnu>(to.anchor());
  if (from.kind() == FrameKind::Epsg) from_proj_ = detail::proj_crs(from.epsg());
  if (to.kind() == FrameKind::Epsg) to_proj_ = detail::proj_crs(to.epsg());
}

Eigen::Vector3d FrameConverter::to_ecef(const Eigen::Vector3d& p) const {
  switch (from_.kind()) {
    case FrameKind::Ecef: return p;
    case FrameKind::LocalEnu: return from_enu_->ecef_from_enu(p);
    case FrameKind::Wgs84: return ecef_from_geodetic({p.y(), p.x(), p.z()});
    case FrameKind::Utm:
      return ecef_from_geodetic(geodetic_from_utm({from_.utm_zone(), from_.utm_north(), p.x(), p.y()}, p.z()));
    case FrameKind::Epsg: return static_cast<const detail::ProjCrs*>(from_proj_.get())->to_ecef(p);
    default: break;
  }
  throw Error("frame conversion from an unknown frame");
}

Eigen::Vector3d FrameConverter::from_ecef(const Eigen::Vector3d& x) const {
  switch (to_.kind()) {
    case FrameKind::Ecef: return x;
    case FrameKind::LocalEnu: return to_enu_->enu_from_ecef(x);
    case FrameKind::Wgs84: {
      const Geodetic g = geodetic_from_ecef(x);
      return {g.lon_deg, g.lat_deg, g.h_m};
    }
    case FrameKind::Utm: {
      const Geodetic g = geodetic_from_ecef(x);
      const UtmCoordinate u = utm_from_geodetic(g, to_.utm_zone(), to_.utm_north());
      return {u.easting_m, u.northing_m, g.h_m};
    }
    case FrameKind::Epsg: return static_cast<const detail::ProjCrs*>(to_proj_.get())->from_ecef(x);
    default: break;
  }
  throw Error("frame conversion to an unknown frame");
}

Eigen::Vector3d FrameConverter::operator()(const Eigen::Vector3d& p) const {
  if (identity_) return p;
  return from_ecef(to_ecef(p));
}

}  // namespace pitlab

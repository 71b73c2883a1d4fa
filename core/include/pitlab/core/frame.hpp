// Named coordinate frames and conversions between them: on the WGS84 ellipsoid through
// GeographicLib (Karney 2011 for geocentric conversions, Karney 2011 "Transverse Mercator with an
// accuracy of a few nanometers" for UTM), any other EPSG CRS through PROJ.
//
// A `Frame` value travels with every cloud, raster, GCP set and polygon so that a report can say which
// frame a number is in. Axis conventions of 3D coordinates stored in each frame:
//   LocalEnu : x = east, y = north, z = up, metres, origin at the anchor; the tangent plane to the
//              ellipsoid at the anchor (EPSG method 9837, "Geographic/topocentric conversions").
//   Ecef     : geocentric X, Y, Z in metres (EPSG:4978).
//   Wgs84    : x = longitude (deg, east positive), y = latitude (deg), z = ellipsoidal height (m);
//              the GIS axis order used by PLY/CSV tools, EPSG:4979 with axes swapped.
//   Utm      : x = easting, y = northing (m, with the standard false easting/northing), z = ellipsoidal
//              height (m) -- not an orthometric height; pitlab has no geoid model.
//   Epsg     : any other EPSG CRS, geographic or projected, on any datum (a national grid, ETRS89,
//              NAD83, ...), converted through PROJ (libproj): x = easting or longitude (deg), y =
//              northing or latitude (GIS order whatever the CRS's own axis order), z = ellipsoidal
//              height on the CRS's own datum. A datum change is whatever operation PROJ chooses
//              without network grids (Frame::epsg_operation names it and its accuracy).
//   Local    : a named engineering grid with no geodetic anchor (a mine's or a site's own
//              coordinate system, "LOCAL(name)"): x, y horizontal and z up in metres, as the site
//              defines them. Coordinates in one Local frame are compared and adjusted as they are
//              (GNSS priors, GCPs, DEMs, volumes); no conversion to or from any other frame exists,
//              since the grid's relation to the earth is not known to pitlab.
//   Unknown  : a model frame with no georeference (e.g. an SfM reconstruction before Helmert).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>

namespace pitlab {

struct Location;  // error.hpp

// WGS84 ellipsoidal coordinates.
struct Geodetic {
  double lat_deg = 0.0;  // [-90, 90]
  double lon_deg = 0.0;  // [-180, 180]
  double h_m = 0.0;      // height above the ellipsoid
};

enum class FrameKind { Unknown, LocalEnu, Ecef, Wgs84, Utm, Epsg, Local };

class Frame {
 public:
  Frame() = default;  // Unknown
  static Frame unknown() { return Frame(); }
  static Frame enu(const Geodetic& anchor);
  static Frame ecef();
  static Frame wgs84();
  // zone in [1, 60]; north = northern hemisphere.
  static Frame utm(int zone, bool north);
  // UTM frame of the standard zone containing a point.
  static Frame utm_for(const Geodetic& point);
  // Any EPSG CRS PROJ knows; the codes pitlab converts itself (4978, 4979, 4326, 326zz, 327zz)
  // give those frames. Throws std::invalid_argument for an unknown code or a vertical or
  // compound CRS.
  static Frame epsg(int code);
  // A local engineering grid by its name: 1-64 characters of letters, digits, space, '_', '-', '.'
  // (so that it can stand in a CSV comment, a PLY header and a WKT string); throws
  // std::invalid_argument otherwise.
  static Frame local(std::string_view name);
  // Whether `c` may stand in a local grid's name (the rule Frame::local checks).
  static bool local_name_char(char c);

  // Parses the forms printed by to_string() plus EPSG codes: "ENU(39.13,27.58,250)", "ECEF",
  // "EPSG:4978", "WGS84", "EPSG:4979", "EPSG:4326", "UTM35N", "UTM 35S", "EPSG:32635", any other
  // "EPSG:<code>" (through PROJ, e.g. "EPSG:27700"), "LOCAL(mine grid)" (the name as written),
  // "unknown".
  // Throws std::invalid_argument with the reason; callers add the file/field location.
  static Frame parse(std::string_view text);
  // The same, reporting a bad name as an InputError at `where` (a file, line or key).
  static Frame parse(std::string_view text, const Location& where);

  FrameKind kind() const { return kind_; }
  // Whether the frame is tied to the earth (convertible to the others); a Local grid is not.
  bool is_georeferenced() const { return kind_ != FrameKind::Unknown && kind_ != FrameKind::Local; }
  // Whether coordinates in it can be placed at all: every frame but Unknown (a Local grid's
  // coordinates compare with others in the same grid).
  bool is_named() const { return kind_ != FrameKind::Unknown; }
  const std::string& local_name() const { return name_; }  // Local only
  const Geodetic& anchor() const { return anchor_; }  // LocalEnu only
  int utm_zone() const { return zone_; }              // Utm only
  bool utm_north() const { return north_; }           // Utm only
  // EPSG code of the CRS: 4978 (ECEF), 4979 (WGS84 3D), 326zz/327zz (UTM), the code of an Epsg
  // frame; 0 for ENU and Unknown.
  int epsg() const;
  // Coordinates in degrees (WGS84, or a geographic EPSG CRS), not metres.
  bool is_geographic() const { return kind_ == FrameKind::Wgs84 || (kind_ == FrameKind::Epsg && geographic_); }
  // Epsg only: the CRS's name, its OGC WKT, and the operation PROJ used to reach WGS84 in the
  // last conversion, with its stated accuracy (e.g. "... + OSGB36 to WGS 84 (6) + ... (accuracy
  // 2 m)"; empty before the first conversion).
  std::string epsg_name() const;
  std::string epsg_wkt() const;
  std::string epsg_operation() const;
  std::string to_string() const;

  bool operator==(const Frame& other) const;

 private:
  FrameKind kind_ = FrameKind::Unknown;
  Geodetic anchor_{};
  int zone_ = 0;
  bool north_ = true;
  int code_ = 0;            // Epsg
  bool geographic_ = false; // Epsg
  std::string name_;        // Local
};

// Geocentric (EPSG:4978) from geodetic and back.
Eigen::Vector3d ecef_from_geodetic(const Geodetic& g);
Geodetic geodetic_from_ecef(const Eigen::Vector3d& ecef_m);

// UTM coordinates in a given zone (zone < 1 picks the standard zone of the point).
struct UtmCoordinate {
  int zone = 0;
  bool north = true;
  double easting_m = 0.0;
  double northing_m = 0.0;
};
// Outside the zone's range (GeographicLib's, e.g. more than about 9 degrees of longitude off its
// meridian) these throw Error naming the coordinates.
UtmCoordinate utm_from_geodetic(const Geodetic& g, int zone = 0);
// The same in a fixed hemisphere (a frame's, e.g. UTM30N for a point 10 km south of the equator:
// northing -11 km, UTM northings continuing across the equator as GeographicLib allows, to
// -9,100 km north and 19,600 km south); Error where that range ends.
UtmCoordinate utm_from_geodetic(const Geodetic& g, int zone, bool north);
Geodetic geodetic_from_utm(const UtmCoordinate& utm, double h_m);

// A local east-north-up tangent frame at an anchor: the same rotation and origin as
// GeographicLib::LocalCartesian (taken from GeographicLib::Geocentric), exposed so that ECEF <-> ENU
// needs no detour through geodetic coordinates. Immutable; cheap to copy.
class LocalEnu {
 public:
  explicit LocalEnu(const Geodetic& anchor);
  const Geodetic& anchor() const { return anchor_; }
  Eigen::Vector3d enu_from_geodetic(const Geodetic& g) const;
  Geodetic geodetic_from_enu(const Eigen::Vector3d& enu_m) const;
  Eigen::Vector3d enu_from_ecef(const Eigen::Vector3d& ecef_m) const;
  Eigen::Vector3d ecef_from_enu(const Eigen::Vector3d& enu_m) const;
  // Columns are the east, north and up unit vectors expressed in ECEF.
  const Eigen::Matrix3d& ecef_from_enu_rotation() const { return ecef_from_enu_; }

 private:
  Geodetic anchor_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d ecef_from_enu_;
};

// Converts 3D coordinates from one georeferenced frame to another (exactly, through ECEF).
// Throws pitlab::Error if either frame is Unknown or Local and the frames differ.
class FrameConverter {
 public:
  FrameConverter(const Frame& from, const Frame& to);
  Eigen::Vector3d operator()(const Eigen::Vector3d& p) const;
  bool is_identity() const { return identity_; }

 private:
  Eigen::Vector3d to_ecef(const Eigen::Vector3d& p) const;
  Eigen::Vector3d from_ecef(const Eigen::Vector3d& x) const;
  Frame from_, to_;
  bool identity_ = false;
  std::shared_ptr<const LocalEnu> from_enu_, to_enu_;
  std::shared_ptr<const void> from_proj_, to_proj_;  // detail::ProjCrs (core/src/proj_crs.hpp)
};

}  // namespace pitlab

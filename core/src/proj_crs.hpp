// Conversion of an EPSG CRS's coordinates to and from geocentric WGS84 (EPSG:4978) through PROJ
// (libproj 9), for the frames pitlab does not convert itself (core/frame.hpp FrameKind::Epsg:
// national grids, other datums, any projection). Internal to core.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

namespace pitlab::detail {

class ProjCrs {
 public:
  // Throws std::invalid_argument where PROJ does not know the code or the CRS is not a
  // geographic, geocentric or projected CRS (a vertical or compound CRS needs a geoid model,
  // which pitlab does not have).
  explicit ProjCrs(int epsg);
  ~ProjCrs();
  ProjCrs(const ProjCrs&) = delete;
  ProjCrs& operator=(const ProjCrs&) = delete;

  // The CRS's coordinates in GIS order (x = easting or longitude in degrees, y = northing or
  // latitude, z = ellipsoidal height in metres on the CRS's own datum) from and to ECEF.
  Eigen::Vector3d to_ecef(const Eigen::Vector3d& p) const;
  Eigen::Vector3d from_ecef(const Eigen::Vector3d& x) const;

  bool geographic() const { return geographic_; }  // coordinates in degrees
  const std::string& name() const { return name_; }
  // The coordinate operation PROJ used for the last conversion (its name; empty before the
  // first) and its stated accuracy in metres (-1: unknown; a datum change PROJ has no
  // parameters for is a "ballpark" offset of up to hundreds of metres).
  std::pair<std::string, double> last_operation() const;
  const std::string& wkt() const { return wkt_; }

 private:
  struct Handles;
  std::unique_ptr<Handles> h_;
  void note_operation() const;  // with PROJ's lock held
  std::optional<Eigen::Vector3d> transform(bool forward, const Eigen::Vector3d& p) const;  // nullopt off the domain
  bool geographic_ = false;
  std::string name_, wkt_;
  mutable std::string operation_;
  mutable double accuracy_m_ = -1;
};

// One ProjCrs per code, the last 32 codes used kept for the program (PROJ's database lookups are
// slow to repeat; a transformation with its candidate operations holds a lot of memory).
std::shared_ptr<const ProjCrs> proj_crs(int epsg);

}  // namespace pitlab::detail

#include "pitlab/core/orientation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace pitlab {

namespace {
constexpr double kDeg = std::numbers::pi / 180;
}

double PlaneOrientation::strike_deg() const { return std::fmod(dip_direction_deg + 270.0, 360.0); }

Eigen::Vector3d upward_normal(const PlaneOrientation& o) {
  const double d = o.dip_deg * kDeg, a = o.dip_direction_deg * kDeg;
  return {std::sin(d) * std::sin(a), std::sin(d) * std::cos(a), std::cos(d)};
}

PlaneOrientation orientation_of(const Eigen::Vector3d& normal) {
  Eigen::Vector3d n = normal.normalized();
  if (n.z() < 0) n = -n;
  PlaneOrientation o;
  o.dip_deg = std::acos(std::clamp(n.z(), -1.0, 1.0)) / kDeg;
  o.dip_direction_deg = std::fmod(std::atan2(n.x(), n.y()) / kDeg + 360.0, 360.0);
  return o;
}

double angle_between_planes_deg(const Eigen::Vector3d& n1, const Eigen::Vector3d& n2) {
  // atan2 of |cross| and |dot| keeps full precision near 0 and 90 degrees, where acos does not.
  return std::atan2(n1.cross(n2).norm(), std::abs(n1.dot(n2))) / kDeg;
}

}  // namespace pitlab

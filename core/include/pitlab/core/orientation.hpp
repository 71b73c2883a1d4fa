// The orientation of a plane as structural geologists and mine engineers give it: dip and dip
// direction, or strike and dip by the right-hand rule. Shared by the scenes (true joint sets of a
// rock face) and the estimators (plane fits of point clouds), so that truth and estimate use one
// convention.
//
//   dip_deg            angle of steepest descent below the horizontal, [0, 90]
//   dip_direction_deg  azimuth of that descent, clockwise from north (ENU +y), [0, 360)
//   strike_deg         dip direction - 90 (right-hand rule: the plane dips to the right of the strike)
//
// The upward unit normal of a plane in ENU is n = (sin(dip) sin(dipdir), sin(dip) cos(dipdir), cos(dip)).
#pragma once

#include <Eigen/Core>

namespace pitlab {

struct PlaneOrientation {
  double dip_direction_deg = 0.0;
  double dip_deg = 0.0;
  double strike_deg() const;  // right-hand rule, [0, 360)
};

Eigen::Vector3d upward_normal(const PlaneOrientation& o);
// The orientation of the plane with unit normal n of either sign (a vertical plane: the dip
// direction of n itself). n must be non-zero.
PlaneOrientation orientation_of(const Eigen::Vector3d& normal);
// Angle in degrees between two planes (between their normals, sign ignored), [0, 90].
double angle_between_planes_deg(const Eigen::Vector3d& n1, const Eigen::Vector3d& n2);

}  // namespace pitlab

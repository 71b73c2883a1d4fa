// Ground control points and check points: surveyed target centres with per-axis standard deviations.
// Control points (role Control) constrain georeferencing; check points (role Check) are held out and
// only used to measure accuracy.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pitlab/core/frame.hpp"

namespace pitlab {

enum class GcpRole { Control, Check };
const char* to_string(GcpRole role);                     // "control" / "check"
std::optional<GcpRole> parse_gcp_role(std::string_view);  // case-insensitive; also "gcp", "cp"

struct Gcp {
  std::string id;
  GcpRole role = GcpRole::Control;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // in the set's frame
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Zero();   // 1-sigma per axis (x, y, z) in metres
};

struct GcpSet {
  Frame frame;
  std::vector<Gcp> points;

  std::vector<const Gcp*> with_role(GcpRole role) const;
  const Gcp* find(std::string_view id) const;
};

// The datum's translation uncertainty that a set of control points gives a georeferencing (metres,
// per axis, 1 sigma): the standard error of the weighted mean of their survey errors,
// (sum 1 / sigma_i^2)^(-1/2) over the control points (a 7-parameter fit to n points of sigma fixes
// its translation at their centroid to sigma / sqrt(n); rotation and scale errors neglected). Used
// as the systematic part of a volume's uncertainty (estimators/volume.hpp). Points whose sigma is 0
// on an axis are skipped on it; nullopt when no control point has a sigma on every axis. `used`,
// when given, names the control points to count (e.g. those not rejected).
std::optional<Eigen::Vector3d> datum_sigma(const GcpSet& set, const std::vector<std::string>* used = nullptr);

}  // namespace pitlab

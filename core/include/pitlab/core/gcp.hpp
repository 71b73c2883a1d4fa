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

}  // namespace pitlab

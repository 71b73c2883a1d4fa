#include "pitlab/core/gcp.hpp"
#include "pitlab/core/text.hpp"

#include <algorithm>
#include <cctype>

namespace pitlab {

const char* to_string(GcpRole role) { return role == GcpRole::Control ? "control" : "check"; }

std::optional<GcpRole> parse_gcp_role(std::string_view s) {
  const std::string l = to_lower(s);
  if (l == "control" || l == "gcp") return GcpRole::Control;
  if (l == "check" || l == "cp" || l == "checkpoint") return GcpRole::Check;
  return std::nullopt;
}

std::vector<const Gcp*> GcpSet::with_role(GcpRole role) const {
  std::vector<const Gcp*> out;
  for (const auto& g : points)
    if (g.role == role) out.push_back(&g);
  return out;
}

const Gcp* GcpSet::find(std::string_view id) const {
  for (const auto& g : points)
    if (g.id == id) return &g;
  return nullptr;
}

std::optional<Eigen::Vector3d> datum_sigma(const GcpSet& set, const std::vector<std::string>* used) {
  Eigen::Vector3d weight = Eigen::Vector3d::Zero();
  for (const Gcp* g : set.with_role(GcpRole::Control)) {
    if (used && std::find(used->begin(), used->end(), g->id) == used->end()) continue;
    for (int a = 0; a < 3; ++a)
      if (g->sigma_m[a] > 0) weight[a] += 1.0 / (g->sigma_m[a] * g->sigma_m[a]);
  }
  if (!(weight.array() > 0).all()) return std::nullopt;
  return weight.cwiseInverse().cwiseSqrt();
}

}  // namespace pitlab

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

}  // namespace pitlab

#include "pitlab/core/gcp_io.hpp"

#include <cmath>
#include <fmt/format.h>
#include <map>
#include <stdexcept>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/csv.hpp"

namespace pitlab {

namespace {
constexpr const char* kColumns[] = {"id", "role", "x", "y", "z", "sx", "sy", "sz"};
}

GcpSet read_gcp_csv(const std::filesystem::path& path, const Frame& default_frame) {
  CsvReader csv(path, ',');
  GcpSet set;
  set.frame = default_frame;
  if (!csv.next()) throw InputError({path.string()}, "file has no header line 'id,role,x,y,z,sx,sy,sz'");
  const auto& header = csv.fields();
  bool header_ok = header.size() == 8;
  for (std::size_t i = 0; header_ok && i < 8; ++i) header_ok = header[i] == kColumns[i];
  if (!header_ok) throw InputError({path.string(), csv.line()}, "header must be 'id,role,x,y,z,sx,sy,sz'");
  if (const std::string f = comment_value(csv.comments(), "frame"); !f.empty())
    set.frame = Frame::parse(f, {path.string(), 0, 0, "comment 'frame'"});
  std::map<std::string, std::size_t, std::less<>> seen;
  while (csv.next()) {
    const auto& f = csv.fields();
    if (f.size() != 8) throw InputError(csv.where(0), fmt::format("expected 8 fields, found {}", f.size()));
    Gcp g;
    g.id = std::string(f[0]);
    if (g.id.empty()) throw InputError(csv.where(0, "column 'id'"), "empty id");
    if (auto it = seen.find(g.id); it != seen.end())
      throw InputError(csv.where(0, "column 'id'"), fmt::format("duplicate id '{}' (first on line {})", g.id, it->second));
    seen.emplace(g.id, csv.line());
    const auto role = parse_gcp_role(f[1]);
    if (!role) throw InputError(csv.where(1, "column 'role'"), fmt::format("role '{}' is not control or check", f[1]));
    g.role = *role;
    for (int a = 0; a < 3; ++a) {
      const auto k = static_cast<std::size_t>(a);
      g.position[a] = csv.number(2 + k, kColumns[2 + k]);
      if (!std::isfinite(g.position[a])) throw InputError(csv.where(2 + k, std::string("column '") + kColumns[2 + k] + "'"), "coordinate is NaN or infinite");
      g.sigma_m[a] = csv.number(5 + k, kColumns[5 + k]);
      if (!(g.sigma_m[a] >= 0.0) || !std::isfinite(g.sigma_m[a]))
        throw InputError(csv.where(5 + k, std::string("column '") + kColumns[5 + k] + "'"),
                         "sigma must be a finite number >= 0 (metres)");
    }
    set.points.push_back(std::move(g));
  }
  return set;
}

void write_gcp_csv(const std::filesystem::path& path, const GcpSet& gcps) {
  std::string text = fmt::format("# frame: {}\nid,role,x,y,z,sx,sy,sz\n", gcps.frame.to_string());
  for (const auto& g : gcps.points) {
    if (g.id.find_first_of(",\n") != std::string::npos)
      throw Error(fmt::format("{}: GCP id '{}' contains a comma or newline", path.string(), g.id));
    text += fmt::format("{},{},{},{},{},{},{},{}\n", g.id, to_string(g.role), g.position.x(), g.position.y(),
                        g.position.z(), g.sigma_m.x(), g.sigma_m.y(), g.sigma_m.z());
  }
  write_text_atomically(path, text);
}

}  // namespace pitlab

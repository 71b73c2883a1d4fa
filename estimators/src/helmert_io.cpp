#include "pitlab/estimators/helmert_io.hpp"

#include <fmt/format.h>

#include <map>
#include <string>

#include "pitlab/core/csv.hpp"
#include "pitlab/core/error.hpp"

namespace pitlab::estimators {

std::vector<PointPair> read_point_pairs(const std::filesystem::path& path) {
  CsvReader csv(path);
  if (!csv.next()) throw InputError({path.string()}, "empty file: expected a header line");
  const auto col = header_columns(csv, {"id", "src_x", "src_y", "src_z", "dst_x", "dst_y", "dst_z"});
  const std::size_t columns = csv.fields().size();
  std::vector<PointPair> out;
  std::map<std::string, std::size_t> line_of;  // a point paired twice would count twice in the fit
  while (csv.next()) {
    // Every row as wide as the header (a named column's index may lie anywhere in it: fuzzing found a
    // row shorter than the header read past its end).
    if (csv.fields().size() != columns) throw InputError(csv.where(0), fmt::format("expected {} fields, found {}", columns, csv.fields().size()));
    PointPair p;
    p.id = std::string(csv.fields()[col.at("id")]);
    if (p.id.empty()) throw InputError(csv.where(col.at("id"), "id"), "empty id");
    if (const auto [it, added] = line_of.emplace(p.id, csv.line()); !added)
      throw InputError(csv.where(col.at("id"), "id"), fmt::format("duplicate id '{}' (first on line {})", p.id, it->second));
    const char* axes[] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      const std::string sx = fmt::format("src_{}", axes[a]), dx = fmt::format("dst_{}", axes[a]);
      p.src(a) = csv.number(col.at(sx), sx);
      p.dst(a) = csv.number(col.at(dx), dx);
      const std::string ss = fmt::format("src_s{}", axes[a]), ds = fmt::format("dst_s{}", axes[a]);
      if (col.count(ss)) p.src_sigma(a) = csv.number(col.at(ss), ss);
      if (col.count(ds)) p.dst_sigma(a) = csv.number(col.at(ds), ds);
    }
    if (!p.src.allFinite() || !p.dst.allFinite()) throw InputError(csv.where(0, "point " + p.id), "non-finite coordinate");
    out.push_back(p);
  }
  return out;
}

}  // namespace pitlab::estimators

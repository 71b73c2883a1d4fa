// pitlab profile RASTER... --line "x1,y1 x2,y2 ..." --spacing 1 -o profile.csv: heights (or DoD
// values) of one or more rasters along a polyline (estimators/dem.hpp profile), one column each.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include "command.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/estimators/dem.hpp"

namespace pitlab::cli {
namespace {

struct ProfileArgs {
  std::vector<std::string> rasters;
  std::string line, line_file, out;
  double spacing = 1.0;
};

Ring parse_line(const std::string& text) {
  Ring r;
  std::istringstream in(text);
  std::string vertex;
  while (in >> vertex) {
    double x = 0, y = 0;
    char comma = 0;
    std::istringstream v(vertex);
    if (!(v >> x >> comma >> y) || comma != ',' || !v.eof())
      throw Error(fmt::format("--line: vertex '{}' is not x,y (vertices separated by spaces)", vertex));
    r.emplace_back(x, y);
  }
  return r;
}

}  // namespace

Runner add_profile(CLI::App& app) {
  auto* sub = app.add_subcommand("profile", "raster values (DEM heights, DoD) along a polyline");
  auto a = std::make_shared<ProfileArgs>();
  sub->add_option("RASTER", a->rasters, "GeoTIFFs to sample, one column each")->required();
  auto* line = sub->add_option("--line", a->line, "polyline vertices \"x1,y1 x2,y2 ...\" in the rasters' frame");
  sub->add_option("--line-file", a->line_file, "polyline as a CSV (x,y) or GeoJSON polygon's ring")->excludes(line);
  sub->add_option("--spacing", a->spacing, "station spacing, m (seed 002: 1)")->check(CLI::PositiveNumber);
  sub->add_option("-o,--out", a->out, "output CSV")->required();
  return [a]() {
    if (a->line.empty() && a->line_file.empty()) throw Error("profile: give --line or --line-file");
    const Ring line = a->line.empty() ? read_polygon(a->line_file).outer : parse_line(a->line);
    std::vector<std::vector<estimators::ProfileSample>> columns;
    std::string csv = "station_m,x,y";
    for (const auto& path : a->rasters) {
      columns.push_back(estimators::profile(read_geotiff(path), line, a->spacing));
      csv += "," + std::filesystem::path(path).stem().string();
    }
    csv += "\n";
    for (std::size_t i = 0; i < columns[0].size(); ++i) {
      const auto& s = columns[0][i];
      csv += fmt::format("{:.3f},{:.3f},{:.3f}", s.station_m, s.xy.x(), s.xy.y());
      for (const auto& c : columns) csv += std::isnan(c[i].value) ? std::string(",") : fmt::format(",{:.4f}", c[i].value);
      csv += "\n";
    }
    write_text_atomically(a->out, csv);
    fmt::print("profile: {} stations at {} m along {:.1f} m; wrote {}\n", columns[0].size(), a->spacing, columns[0].back().station_m, a->out);
    return 0;
  };
}

}  // namespace pitlab::cli

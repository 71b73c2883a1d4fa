// pitlab dem CLOUD --res 0.1 -o DEM.tif: a point cloud gridded to a DEM GeoTIFF (estimators/dem.hpp):
// TIN linear interpolation (default) or mean/min/max/median binning; --counts writes the points
// per cell beside it; --like grids onto another raster's cells.
#include <fmt/format.h>

#include <memory>

#include "command.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/estimators/dem.hpp"

namespace pitlab::cli {
namespace {

struct DemArgs {
  std::string cloud, out, method = "tin", frame, like, counts;
  double res = 0.1, max_edge = 0.0, max_cells = 5e8;
};

}  // namespace

Runner add_dem(CLI::App& app) {
  auto* sub = app.add_subcommand("dem", "grid a point cloud to a DEM GeoTIFF (TIN interpolation or binning)");
  auto a = std::make_shared<DemArgs>();
  sub->add_option("CLOUD", a->cloud, "point cloud (.ply .las .csv .xyz) in a map frame (ENU, UTM or a projected EPSG CRS)")->required();
  sub->add_option("-o,--out", a->out, "output GeoTIFF")->required();
  sub->add_option("--res", a->res, "cell size, metres (seed 000: 0.1)")->check(CLI::PositiveNumber);
  sub->add_option("--method", a->method, "tin, mean, min, max or median");
  sub->add_option("--max-edge", a->max_edge, "TIN: longest interpolated triangle edge, m (0 = 5 x the mean point spacing)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--like", a->like, "grid onto this raster's cells (another epoch's DEM)");
  sub->add_option("--counts", a->counts, "also write the points per cell to this GeoTIFF");
  sub->add_option("--frame", a->frame, "frame of a cloud whose file names none");
  sub->add_option("--max-cells", a->max_cells, "refuse grids larger than this (8 bytes per cell)");
  return [a]() {
    estimators::DemOptions o;
    o.method = estimators::dem_method_from_string(a->method);
    o.resolution_m = a->res;
    o.max_edge_m = a->max_edge;
    o.max_cells = static_cast<std::size_t>(a->max_cells);
    if (!a->like.empty()) {
      const Raster like = read_geotiff(a->like);
      o.grid = estimators::grid_of(like);
      o.resolution_m = like.transform.cell_width;
    }
    if (const std::string p = o.problem(); !p.empty()) throw Error("dem: " + p);
    CloudReadOptions ro;
    if (!a->frame.empty()) ro.default_frame = frame_option(a->frame, "--frame");
    const PointCloud cloud = read_cloud(a->cloud, ro);
    const estimators::Dem d = estimators::grid_dem(cloud, o);
    write_geotiff(a->out, d.heights);
    if (!a->counts.empty()) write_geotiff(a->counts, d.counts);
    fmt::print("dem: {} points -> {} x {} cells of {} m ({}), {:.1f} % with data{}\n", d.points, d.heights.width, d.heights.height,
               o.resolution_m, to_string(o.method), 100.0 * d.heights.valid_count() / d.heights.values.size(),
               o.method == estimators::DemMethod::Tin ? fmt::format(", max edge {:.3g} m", d.max_edge_m) : "");
    fmt::print("wrote {}\n", a->out);
    return 0;
  };
}

}  // namespace pitlab::cli

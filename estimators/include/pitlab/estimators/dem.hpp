// DEM gridding: a point cloud to a north-up raster of heights (the cloud's frame, metres), and
// heights along a profile line.
//
// Methods:
//   Tin     linear interpolation on the 2D Delaunay triangulation of the points (CGAL; each cell
//           centre takes the height of the plane of the triangle it falls in, as MATLAB's
//           griddata 'linear' that seed 000 uses). Cells under a triangle with an edge longer than
//           max_edge_m are nodata: long edges bridge holes and the outside of concave clouds.
//   Mean, Min, Max, Median   binning: the statistic of the points whose (x, y) fall in the cell;
//           nodata where no point does.
// Grids snap to multiples of the resolution (origin = floor(min / res) res), so two epochs
// gridded at one resolution share cell edges and can be differenced cell by cell.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/point_cloud.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/raster.hpp"

namespace pitlab::estimators {

enum class DemMethod { Tin, Mean, Min, Max, Median };
const char* to_string(DemMethod m);                 // "tin", "mean", ...
DemMethod dem_method_from_string(const std::string& name);  // throws InputError naming the choices

// A raster's geometry without its values.
struct Grid {
  GeoTransform transform;
  int width = 0, height = 0;
  std::size_t cells() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
};
Grid grid_of(const Raster& r);

// The grid at `resolution_m` that covers [min, max] in x and y, snapped to multiples of the
// resolution. Throws InputError if it would exceed max_cells (with the cell count and memory).
Grid snapped_grid(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double resolution_m, std::size_t max_cells);

struct DemOptions {
  double resolution_m = 0.1;
  DemMethod method = DemMethod::Tin;
  // Tin: longest triangle edge that is interpolated (metres); 0 = automatic: 5 x the mean point
  // spacing sqrt(area / n) of the cloud's bounding box, and at least 3 cells.
  double max_edge_m = 0.0;
  std::optional<Grid> grid;  // grid to fill (e.g. another epoch's); default: snapped to the cloud
  // A float64 raster of 500 million cells takes 4 GB; larger grids are refused with their size.
  std::size_t max_cells = 500'000'000;

  std::string problem() const;  // empty if usable
};

struct Dem {
  Raster heights;       // in the cloud's frame; NaN = nodata
  Raster counts;        // points per cell (binning) or per cell of the grid under the TIN
  double max_edge_m = 0.0;  // the edge limit used (Tin)
  std::size_t points = 0;
};

// Throws InputError for an empty cloud, a non-finite coordinate, or bad options.
Dem grid_dem(const PointCloud& cloud, const DemOptions& options = {});

// Heights along a polyline at `spacing_m` (stations 0, s, 2s, ..., and the end), bilinearly
// interpolated between cell centres; NaN where a neighbouring cell is nodata or outside.
struct ProfileSample {
  double station_m = 0.0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double value = 0.0;
};
std::vector<ProfileSample> profile(const Raster& raster, const Ring& line, double spacing_m);

// Bilinear interpolation at (x, y) between the four nearest cell centres; NaN if any is nodata.
double sample_bilinear(const Raster& raster, const Eigen::Vector2d& xy);

}  // namespace pitlab::estimators

// Raster: a single-band float64 grid with a north-up geotransform, a frame and NaN as nodata.
// Used for DSMs, DEMs of difference, error maps and masks.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "pitlab/core/frame.hpp"

namespace pitlab {

// GDAL's affine geotransform without rotation terms: the top-left corner of cell (col, row) is
//   x = origin_x + col * cell_width,  y = origin_y + row * cell_height,
// with cell_height < 0 for the usual north-up raster. Units are those of the raster's frame (metres).
struct GeoTransform {
  double origin_x = 0.0;
  double origin_y = 0.0;
  double cell_width = 1.0;
  double cell_height = -1.0;

  Eigen::Vector2d cell_center(double col, double row) const {
    return {origin_x + (col + 0.5) * cell_width, origin_y + (row + 0.5) * cell_height};
  }
  // Fractional (col, row) of a position; cell (c, r) covers [c, c+1) x [r, r+1).
  Eigen::Vector2d col_row(const Eigen::Vector2d& xy) const {
    return {(xy.x() - origin_x) / cell_width, (xy.y() - origin_y) / cell_height};
  }
  double cell_area() const { return std::abs(cell_width * cell_height); }
};

struct Raster {
  int width = 0;   // columns
  int height = 0;  // rows
  GeoTransform transform;
  Frame frame;
  std::vector<double> values;  // row-major, values[row * width + col]; NaN = nodata

  static Raster filled(int width, int height, const GeoTransform& t, const Frame& frame,
                       double value = std::numeric_limits<double>::quiet_NaN()) {
    return {width, height, t, frame, std::vector<double>(static_cast<std::size_t>(width) * height, value)};
  }
  double& at(int col, int row) { return values[static_cast<std::size_t>(row) * width + col]; }
  double at(int col, int row) const { return values[static_cast<std::size_t>(row) * width + col]; }
  // The value of the cell holding the point (x, y) of the raster's frame; NaN off the grid.
  double value_at(const Eigen::Vector2d& xy) const {
    const Eigen::Vector2d cr = transform.col_row(xy);
    const double c = std::floor(cr.x()), r = std::floor(cr.y());
    if (!(c >= 0 && r >= 0 && c < width && r < height)) return std::numeric_limits<double>::quiet_NaN();
    return at(static_cast<int>(c), static_cast<int>(r));
  }
  std::size_t valid_count() const {
    std::size_t n = 0;
    for (double v : values) n += std::isnan(v) ? 0 : 1;
    return n;
  }
};

}  // namespace pitlab

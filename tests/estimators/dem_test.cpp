// DEM gridding against analytic truth: linear interpolation reproduces a plane exactly, binning
// statistics by hand, nodata over a hole, grid snapping, profiles along a known plane, bad input.
#include <cmath>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/estimators/dem.hpp"

namespace pitlab::estimators {
namespace {

double plane(double x, double y) { return 0.3 * x - 0.2 * y + 12.5; }

PointCloud plane_cloud(int n, std::uint64_t seed, double hole_radius = 0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 20);
  PointCloud c;
  c.frame = Frame::utm(35, true);
  while (static_cast<int>(c.size()) < n) {
    const double x = u(rng), y = u(rng);
    if (std::hypot(x - 10, y - 10) < hole_radius) continue;
    // UTM-sized coordinates: the triangulation must work relative to the grid origin.
    c.positions.emplace_back(500000 + x, 4300000 + y, plane(x, y));
  }
  return c;
}

TEST(Dem, TinReproducesAPlaneExactly) {
  DemOptions o;
  o.resolution_m = 0.5;
  const Dem d = grid_dem(plane_cloud(2000, 1), o);
  std::size_t valid = 0;
  for (int r = 0; r < d.heights.height; ++r) {
    for (int c = 0; c < d.heights.width; ++c) {
      const double z = d.heights.at(c, r);
      if (std::isnan(z)) continue;
      ++valid;
      const Eigen::Vector2d xy = d.heights.transform.cell_center(c, r);
      EXPECT_NEAR(z, plane(xy.x() - 500000, xy.y() - 4300000), 1e-8);  // rounding at 4.3e6 m
    }
  }
  // The convex hull of 2000 random points covers nearly the whole 20 m square (1600 cells).
  EXPECT_GT(valid, 1500u);
  EXPECT_EQ(d.heights.frame, Frame::utm(35, true));
  double points = 0;
  for (double n : d.counts.values) points += n;
  EXPECT_EQ(points, 2000.0);
}

TEST(Dem, GridsSnapToMultiplesOfTheResolution) {
  DemOptions o;
  o.resolution_m = 0.25;
  const Dem a = grid_dem(plane_cloud(500, 1), o), b = grid_dem(plane_cloud(500, 2), o);
  for (const Dem* d : {&a, &b}) {
    EXPECT_NEAR(std::remainder(d->heights.transform.origin_x, 0.25), 0.0, 1e-6);
    EXPECT_NEAR(std::remainder(d->heights.transform.origin_y, 0.25), 0.0, 1e-6);
    EXPECT_EQ(d->heights.transform.cell_height, -0.25);
  }
}

TEST(Dem, LongEdgesOverAHoleAreNodata) {
  DemOptions o;
  o.resolution_m = 0.5;
  o.max_edge_m = 1.5;  // 4000 points on 400 m^2: spacing ~0.3 m
  const Dem d = grid_dem(plane_cloud(4000, 3, 3.0), o);
  const Eigen::Vector2d centre(500010, 4300010);
  const Eigen::Vector2d cr = d.heights.transform.col_row(centre);
  EXPECT_TRUE(std::isnan(d.heights.at(static_cast<int>(cr.x()), static_cast<int>(cr.y()))));
  const Eigen::Vector2d side = d.heights.transform.col_row(centre + Eigen::Vector2d(5, 0));
  EXPECT_FALSE(std::isnan(d.heights.at(static_cast<int>(side.x()), static_cast<int>(side.y()))));
  // Without the limit the hole is bridged by the plane's own triangles: still exact there.
  o.max_edge_m = 100;
  const Dem bridged = grid_dem(plane_cloud(4000, 3, 3.0), o);
  EXPECT_NEAR(bridged.heights.at(static_cast<int>(cr.x()), static_cast<int>(cr.y())), plane(10, 10), 0.3);
}

TEST(Dem, BinningStatisticsByHand) {
  PointCloud c;
  c.frame = Frame::enu({47, 19, 100});
  // Cell [0, 1) x [0, 1): 1, 2, 6, 7; cell [1, 2) x [0, 1): 5.
  for (double z : {1.0, 7.0, 2.0, 6.0}) c.positions.emplace_back(0.5, 0.5, z);
  c.positions.emplace_back(1.5, 0.5, 5.0);
  c.positions.emplace_back(1.99, 0.99, 5.0);
  DemOptions o;
  o.resolution_m = 1.0;
  o.grid = Grid{{0, 1, 1, -1}, 2, 1};
  const std::vector<std::pair<DemMethod, double>> expected = {
      {DemMethod::Mean, 4.0}, {DemMethod::Min, 1.0}, {DemMethod::Max, 7.0}, {DemMethod::Median, 4.0}};
  for (const auto& [m, v] : expected) {
    o.method = m;
    const Dem d = grid_dem(c, o);
    EXPECT_DOUBLE_EQ(d.heights.at(0, 0), v) << to_string(m);
    EXPECT_DOUBLE_EQ(d.heights.at(1, 0), 5.0) << to_string(m);
    EXPECT_EQ(d.counts.at(0, 0), 4.0);
    EXPECT_EQ(d.counts.at(1, 0), 2.0);
  }
  c.positions.emplace_back(0.2, 0.2, 100.0);  // odd count: the middle value
  o.method = DemMethod::Median;
  EXPECT_DOUBLE_EQ(grid_dem(c, o).heights.at(0, 0), 6.0);
  EXPECT_EQ(dem_method_from_string("median"), DemMethod::Median);
}

TEST(Dem, ProfileAlongAPlaneAtItsSpacing) {
  DemOptions o;
  o.resolution_m = 0.5;
  const Dem d = grid_dem(plane_cloud(3000, 4), o);
  const Ring line = {{500002, 4300002}, {500012, 4300002}, {500012, 4300007.5}};
  const auto p = profile(d.heights, line, 1.0);
  ASSERT_EQ(p.size(), 17u);  // stations 0..15 and the end at 15.5
  EXPECT_DOUBLE_EQ(p[12].station_m, 12.0);
  EXPECT_NEAR(p[12].xy.x(), 500012, 1e-9);
  EXPECT_NEAR(p[12].xy.y(), 4300004, 1e-9);
  EXPECT_DOUBLE_EQ(p.back().station_m, 15.5);
  for (const auto& s : p) EXPECT_NEAR(s.value, plane(s.xy.x() - 500000, s.xy.y() - 4300000), 1e-7);  // bilinear is exact on a plane
  EXPECT_TRUE(std::isnan(sample_bilinear(d.heights, {400000, 4300000})));
}

TEST(DemBadInput, EachErrorNamesTheProblem) {
  DemOptions o;
  o.resolution_m = 0;
  PITLAB_EXPECT_INPUT_ERROR(grid_dem(plane_cloud(10, 1), o), "resolution must be > 0");
  o.resolution_m = 1e-4;  // 20 m x 20 m at 0.1 mm: 4e10 cells
  PITLAB_EXPECT_INPUT_ERROR(grid_dem(plane_cloud(10, 1), o), "cells", "GB", "coarser resolution");
  PITLAB_EXPECT_INPUT_ERROR(grid_dem(PointCloud{}, {}), "no points");
  PointCloud geo = plane_cloud(10, 1);
  geo.frame = Frame::wgs84();
  PITLAB_EXPECT_INPUT_ERROR(grid_dem(geo, {}), "map frame");
  PITLAB_EXPECT_INPUT_ERROR(dem_method_from_string("kriging"), "unknown DEM method 'kriging'");
  PITLAB_EXPECT_INPUT_ERROR(profile(Raster{}, {{0, 0}}, 1.0), "at least 2 vertices");
}

}  // namespace
}  // namespace pitlab::estimators

// DoD volumes against analytic truth: exact mask fractions (the polygon's area), a constant and a
// smooth change integrated over a polygon, the uncertainty parts by hand, LoD thresholding on
// pure noise, grid alignment; and the pool below its deck from a simulated photogrammetric cloud.
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/estimators/dem.hpp"
#include "pitlab/estimators/volume.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/sim/survey.hpp"

namespace pitlab::estimators {
namespace {

const Frame kEnu = Frame::enu({39.13, 27.58, 250});

Raster grid(double res, int w, int h, double value = 0.0) { return Raster::filled(w, h, {-50, 50, res, -res}, kEnu, value); }

// A rotated, concave polygon with a hole: an L shape.
Polygon l_shape() {
  Polygon p;
  p.frame = kEnu;
  const double a = 0.3;
  auto rotated = [a](const Ring& ring) {
    Ring out;
    for (const auto& v : ring)
      out.emplace_back(std::cos(a) * v.x() - std::sin(a) * v.y() + 0.123, std::sin(a) * v.x() + std::cos(a) * v.y() - 0.456);
    return out;
  };
  p.outer = rotated({{-30, -20}, {25, -20}, {25, 0}, {0, 0}, {0, 30}, {-30, 30}});
  p.holes.push_back(rotated({{-20, -10}, {-20, 0}, {-10, 0}, {-10, -10}}));
  return p;
}

TEST(MaskFractions, SumToThePolygonArea) {
  const Polygon p = l_shape();
  const double truth = 55 * 20 + 30 * 30 - 100;  // shoelace by hand: 1900 m^2
  ASSERT_NEAR(p.area(), truth, 1e-9);
  for (const double res : {1.0, 0.37, 0.1}) {
    const Raster g = grid(res, static_cast<int>(100 / res), static_cast<int>(100 / res));
    const Raster f = mask_fractions(g, p);
    double sum = 0;
    for (double v : f.values) sum += v;
    EXPECT_NEAR(sum * res * res / truth, 1.0, 1e-9) << res;
  }
}

// A 12 x 10 grid of 0.5 m cells, stable but for a change of 2 x 3 cells: cells whose centres lie
// farther than 1.0 m (two cells) from every changed cell's centre stay, counted by hand (the
// Euclidean distance to the nearest changed cell centre, the block at columns 5-6, rows 4-6).
// The grid's edge is no boundary, and a distance of 0 keeps every stable cell.
TEST(Eroded, StableCellsFartherThanTheBufferFromTheChangeStay) {
  Raster r = Raster::filled(12, 10, GeoTransform{0, 5, 0.5, -0.5}, Frame{}, 1.0);
  for (int row = 4; row <= 6; ++row)
    for (int col = 5; col <= 6; ++col) r.at(col, row) = 0.0;
  const Raster e = eroded(r, 1.0);
  std::size_t kept = 0, expected = 0;
  for (int row = 0; row < 10; ++row)
    for (int col = 0; col < 12; ++col) {
      double d2 = 1e9;
      for (int rr = 4; rr <= 6; ++rr)
        for (int cc = 5; cc <= 6; ++cc) d2 = std::min(d2, 0.25 * ((col - cc) * (col - cc) + (row - rr) * (row - rr)));
      const bool keep = std::sqrt(d2) > 1.0 + 1e-9;
      expected += keep, kept += e.at(col, row) > 0;
      EXPECT_EQ(e.at(col, row) > 0, keep) << col << " " << row;
    }
  EXPECT_EQ(kept, expected);
  // The block (6) and the cells within two cells of it: its 6 x 7 box less three cells at each corner (24).
  EXPECT_EQ(kept, 120u - 6u - 24u);
  const Raster all = eroded(r, 0.0);
  EXPECT_EQ(std::count(all.values.begin(), all.values.end(), 1.0), 114);
  EXPECT_THROW(eroded(r, -1.0), InputError);
}

TEST(Volume, ConstantAndSmoothChangesOverAPolygon) {
  const Polygon p = l_shape();
  Raster dod = grid(0.5, 200, 200, -2.0);
  VolumeOptions o;
  o.mask = p;
  VolumeResult v = volume(dod, o);
  EXPECT_NEAR(v.net_m3, -2.0 * 1900, 1e-6);
  EXPECT_NEAR(v.cut_m3, 2.0 * 1900, 1e-6);
  EXPECT_EQ(v.fill_m3, 0.0);
  EXPECT_NEAR(v.mask_area_m2, 1900, 1e-6);
  // A heap dz = 3 exp(-r^2 / 2 s^2), s = 10 m, in a 100 m square: 3 x 2 pi s^2 = 1885 m^3 less the
  // 1.1e-6 of it beyond 5 s (the midpoint rule on a smooth function errs far less).
  for (int r = 0; r < dod.height; ++r)
    for (int c = 0; c < dod.width; ++c) {
      const Eigen::Vector2d xy = dod.transform.cell_center(c, r);
      dod.at(c, r) = 3 * std::exp(-xy.squaredNorm() / 200);
    }
  v = volume(dod, {});
  EXPECT_NEAR(v.fill_m3 / (3 * 2 * std::numbers::pi * 100), 1.0, 3e-6);
  // Nodata inside the mask is reported, not counted as zero change silently.
  dod.at(100, 100) = std::nan("");
  v = volume(dod, {});
  EXPECT_NEAR(v.nodata_area_m2, 0.25, 1e-12);
}

// The uncertainty parts for a 100 m x 100 m area of 1 m cells, sigma 3 cm and 4 cm per DEM
// (5 cm per cell of the DoD): random 1 x sqrt(10,000) x 0.05 = 5 m^3; a correlated 5 cm error of
// 50 m range over A = 10,000 m^2 (L = 56.4 m >= a): 10,000 x 0.05 x sqrt(2500 / (5 x 3183)) =
// 198 m^3; a 2 cm systematic error: 200 m^3.
// A hole holding change: a 10 x 10 m area of 0.5 m cells, 2 m of cut over its west 2 m (40 cells
// x 10 rows of 400: 10 % of the area, 40 m^3). With the cut's cells without data the net misses
// all of it, and the volume says so: coverage 0.9 < 0.95, incomplete. With 1 % without data it
// is complete by the default 0.95 and incomplete by a user's 0.995.
TEST(Volume, AreaWithTooLittleDataIsFlaggedIncomplete) {
  Raster dod = grid(0.5, 20, 20, 0.0);
  for (int r = 0; r < 20; ++r)
    for (int c = 0; c < 4; ++c) dod.at(c, r) = -2.0;
  VolumeResult v = volume(dod, {});
  EXPECT_NEAR(v.net_m3, -40.0, 1e-9);
  EXPECT_DOUBLE_EQ(v.coverage, 1.0);
  EXPECT_FALSE(v.incomplete);
  for (int r = 0; r < 20; ++r)
    for (int c = 0; c < 2; ++c) dod.at(c, r) = std::nan("");
  v = volume(dod, {});
  EXPECT_NEAR(v.net_m3, -20.0, 1e-9);
  EXPECT_NEAR(v.coverage, 0.9, 1e-12);
  EXPECT_TRUE(v.incomplete);
  for (int r = 0; r < 20; ++r) dod.at(1, r) = -2.0;
  for (int r = 4; r < 20; ++r) dod.at(0, r) = -2.0;
  v = volume(dod, {});
  EXPECT_NEAR(v.coverage, 0.99, 1e-12);
  EXPECT_FALSE(v.incomplete);
  VolumeOptions strict;
  strict.min_coverage = 0.995;
  EXPECT_TRUE(volume(dod, strict).incomplete);
  strict.min_coverage = 1.5;
  EXPECT_THROW(volume(dod, strict), InputError);
}

TEST(Volume, UncertaintyPartsByHand) {
  const Raster dod = Raster::filled(100, 100, {0, 100, 1, -1}, kEnu, 0.0);
  VolumeOptions o;
  o.sigma_before_m = 0.03, o.sigma_after_m = 0.04;
  o.correlated_sigma_m = 0.05, o.correlation_range_m = 50;
  o.systematic_sigma_m = 0.02;
  const VolumeResult v = volume(dod, o);
  EXPECT_NEAR(v.sigma.random_m3, 5.0, 1e-9);
  const double l2 = 10000 / std::numbers::pi;
  EXPECT_NEAR(v.sigma.correlated_m3, 10000 * 0.05 * std::sqrt(2500 / (5 * l2)), 1e-9);
  EXPECT_NEAR(v.sigma.correlated_m3, 198.2, 0.1);
  EXPECT_NEAR(v.sigma.systematic_m3, 200.0, 1e-9);
  EXPECT_NEAR(v.sigma.total_m3, std::hypot(5.0, v.sigma.correlated_m3, 200.0), 1e-9);
  // The correlated factor is continuous where the area's radius equals the range: 1/5 both ways.
  o.correlation_range_m = std::sqrt(l2);
  EXPECT_NEAR(volume(dod, o).sigma.correlated_m3, 10000 * 0.05 * std::sqrt(0.2), 1e-6);
  o.correlation_range_m = std::sqrt(l2) * (1 + 1e-9);
  EXPECT_NEAR(volume(dod, o).sigma.correlated_m3, 10000 * 0.05 * std::sqrt(0.2), 1e-3);
}

// Pure noise of 5 cm per cell (two DEMs of 3.54 cm each) and a real 1 m deep cut of 400 m^2. For
// normal noise the expectations are closed forms (phi the standard normal density): LoD = 1.96
// sigma flags 5 % of the noise cells; each tail adds sigma phi(1.96) = 0.0584 sigma per cell to
// the thresholded cut and fill, against sigma phi(0) = 0.399 sigma per cell to the unthresholded
// ones. Tolerances are 5 standard deviations of those sums over 39,600 cells.
// The gap term by hand (issue 26): a 1 m grid, 20 x 10 cells, ground at 0 west of a 2 m step
// down (columns 10-19 at -2). Bridged (no points): columns 8-11 across the step, one hole bounded
// by 0 and -2, whose cells not beside a measured cell (columns 9-10, 20 cells) get 2 / sqrt(12);
// a 3 x 3 block around (4, 5) beside a measured +1 at (2, 5), whose centre gets 1 / sqrt(12); a
// single cell at (15, 7) (beside measured cells: ordinary gridding, 0). Holes are one unknown
// each: 20 m^2 x 0.57735 = 11.547 m^3 and 0.28868 m^3, in quadrature; a cell without a value is NaN.
TEST(Volume, GapTermOfBridgedHolesByHand) {
  Raster dem = Raster::filled(20, 10, {0, 10, 1, -1}, kEnu, 0.0), counts = Raster::filled(20, 10, {0, 10, 1, -1}, kEnu, 3.0);
  for (int r = 0; r < 10; ++r)
    for (int c = 10; c < 20; ++c) dem.at(c, r) = -2.0;
  for (int r = 0; r < 10; ++r)
    for (int c = 8; c < 12; ++c) dem.at(c, r) = -0.4 * (c - 7), counts.at(c, r) = 0.0;  // what a TIN across the step gives
  dem.at(2, 5) = 1.0;
  for (int r = 4; r <= 6; ++r)
    for (int c = 3; c <= 5; ++c) counts.at(c, r) = 0.0;
  counts.at(15, 7) = 0.0;
  dem.at(17, 2) = std::numeric_limits<double>::quiet_NaN(), counts.at(17, 2) = 0.0;
  const Raster s = bridged_sigma(dem, counts);
  EXPECT_NEAR(s.at(9, 0), 2.0 / std::sqrt(12.0), 1e-12);
  EXPECT_NEAR(s.at(10, 6), 2.0 / std::sqrt(12.0), 1e-12);
  EXPECT_EQ(s.at(8, 3), 0.0);  // beside the measured column 7
  EXPECT_NEAR(s.at(4, 5), 1.0 / std::sqrt(12.0), 1e-12);
  EXPECT_EQ(s.at(3, 5), 0.0);
  EXPECT_EQ(s.at(15, 7), 0.0);
  EXPECT_EQ(s.at(0, 0), 0.0);
  EXPECT_TRUE(std::isnan(s.at(17, 2)));
  VolumeOptions o;
  o.bridged_after = s;
  const VolumeResult v = volume(minus_plane(dem, 0.0), o);
  EXPECT_NEAR(v.sigma.gap_m3, std::hypot(20.0 * 2.0 / std::sqrt(12.0), 1.0 / std::sqrt(12.0)), 1e-9);
  EXPECT_NEAR(v.sigma.total_m3, v.sigma.gap_m3, 1e-9);  // no other term given
  EXPECT_NEAR(v.bridged_area_m2, 21.0, 1e-9);
  // Both DEMs bridged alike (a DoD): the two epochs' holes are independent unknowns.
  o.bridged_before = s;
  EXPECT_NEAR(volume(minus_plane(dem, 0.0), o).sigma.gap_m3, std::sqrt(2.0) * v.sigma.gap_m3, 1e-9);
  EXPECT_THROW(bridged_sigma(dem, Raster::filled(19, 10, {0, 10, 1, -1}, kEnu, 1.0)), InputError);
}

TEST(Volume, LevelOfDetectionRejectsNoiseAndKeepsChange) {
  std::mt19937_64 rng(5);
  const double sigma = 0.05;
  std::normal_distribution<double> n(0, sigma);
  Raster dod = Raster::filled(200, 200, {0, 200, 1, -1}, kEnu, 0.0);
  for (double& v : dod.values) v = n(rng);
  for (int r = 50; r < 70; ++r)
    for (int c = 50; c < 70; ++c) dod.at(c, r) -= 1.0;
  VolumeOptions o;
  o.sigma_before_m = o.sigma_after_m = sigma / std::sqrt(2.0);
  const VolumeResult v = volume(dod, o);
  const double cells = 40000 - 400;
  EXPECT_NEAR(v.lod_area_m2 - 400, cells * 0.05, 5 * std::sqrt(cells * 0.05 * 0.95));        // binomial
  EXPECT_NEAR(v.lod_cut_m3, 400 + cells * sigma * 0.05844, 5 * 0.369 * sigma * std::sqrt(cells));
  EXPECT_NEAR(v.lod_fill_m3, cells * sigma * 0.05844, 5 * 0.369 * sigma * std::sqrt(cells));
  EXPECT_NEAR(v.cut_m3, 400 + cells * sigma * 0.39894, 5 * 0.584 * sigma * std::sqrt(cells));  // 2x the thresholded noise and more
  EXPECT_NEAR(v.lod_net_m3, -400.0, 5 * std::sqrt(2.0) * 0.369 * sigma * std::sqrt(cells));
  EXPECT_NEAR(v.mean_lod_m, 1.96 * sigma, 1e-12);
}

TEST(DemDifference, AlignedGridsDifferOnTheirIntersection) {
  const Raster a = Raster::filled(10, 8, {100, 200, 0.5, -0.5}, kEnu, 3.0);
  const Raster b = Raster::filled(10, 8, {101, 199.5, 0.5, -0.5}, kEnu, 1.0);  // 2 columns right, 1 row down
  const Raster d = dem_difference(a, b);
  EXPECT_EQ(d.width, 8);
  EXPECT_EQ(d.height, 7);
  EXPECT_DOUBLE_EQ(d.transform.origin_x, 101);
  EXPECT_DOUBLE_EQ(d.transform.origin_y, 199.5);
  for (double v : d.values) EXPECT_DOUBLE_EQ(v, 2.0);
  const Raster shifted = Raster::filled(10, 8, {100.2, 200, 0.5, -0.5}, kEnu, 1.0);
  PITLAB_EXPECT_INPUT_ERROR(dem_difference(a, shifted), "do not share cells");
  Raster utm = b;
  utm.frame = Frame::utm(35, true);
  PITLAB_EXPECT_INPUT_ERROR(dem_difference(a, utm), "different frames", "UTM35N");
  const Raster far = Raster::filled(10, 8, {500, 200, 0.5, -0.5}, kEnu, 1.0);
  PITLAB_EXPECT_INPUT_ERROR(dem_difference(a, far), "do not overlap");
}

TEST(VolumeBadInput, EachErrorNamesTheProblem) {
  const Raster dod = grid(1.0, 100, 100, 0.0);
  VolumeOptions o;
  o.mask = Polygon{kEnu, {{0, 0}, {10, 10}, {10, 0}, {0, 10}}, {}};  // a bow tie
  PITLAB_EXPECT_INPUT_ERROR(volume(dod, o), "mask polygon", "self-intersect");
  o.mask = Polygon{kEnu, {{500, 500}, {510, 500}, {510, 510}}, {}};
  PITLAB_EXPECT_INPUT_ERROR(volume(dod, o), "outside the raster");
  o.mask = Polygon{Frame::utm(35, true), {{0, 0}, {10, 0}, {10, 10}}, {}};
  PITLAB_EXPECT_INPUT_ERROR(volume(dod, o), "the mask is in UTM35N");
  o.mask.reset();
  o.correlated_sigma_m = 0.1;
  PITLAB_EXPECT_INPUT_ERROR(volume(dod, o), "correlation range");
  PITLAB_EXPECT_INPUT_ERROR(volume(grid(1.0, 10, 10, std::nan("")), {}), "no data");
}

// Seed 000's pool test: the volume below the deck plane from a photogrammetric cloud (the ray-cast
// path of sim/: each point's error is the stereo depth error of its cameras, 0.3 px matching)
// of flights/pool_quick.yaml sampled every pixel (8.2 cm GSD, ~150 points / m^2), gridded by TIN at
// 5 cm. The mask is the basin outline grown by 1 m, so that the walls lie wholly inside it and the
// deck around adds only zero-mean noise.
TEST(PoolVolume, BelowTheDeckFromASimulatedCloudWithinHalfAPercent) {
  const std::filesystem::path src = PITLAB_SOURCE_DIR;
  const scenes::BuiltScene s = scenes::build_scene(scenes::load_scene(src / "scenes/pool.yaml"));
  sim::FlightSpec spec = sim::load_flight(src / "flights/pool_quick.yaml");
  const RayCaster caster(s.ground.mesh);
  const sim::FlightPlan plan = sim::plan_flight(spec.plan, spec.camera, s.extent.outer, caster);
  sim::RaycastOptions ro;
  ro.spacing_px = 1.0;
  ro.matching_sigma_px = 0.3;
  const PointCloud cloud = sim::raycast_cloud(plan, caster, ro, s.frame);
  DemOptions d;
  d.resolution_m = 0.05;
  const Dem dem = grid_dem(cloud, d);
  VolumeOptions o;
  const Bounds2 b = bounds_of(s.mask.outer);
  o.mask = Polygon{s.frame, {{b.min.x() - 1, b.min.y() - 1}, {b.max.x() + 1, b.min.y() - 1}, {b.max.x() + 1, b.max.y() + 1},
                             {b.min.x() - 1, b.max.y() + 1}}, {}};
  const VolumeResult v = volume(minus_plane(dem.heights, 0.0), o);
  double truth = 0;
  for (const auto& tv : s.volumes)
    if (tv.name == "pool_below_deck") truth = tv.closed_form_m3.value();
  ASSERT_NEAR(truth, 25 * 12.5 * (1.2 + 2.0) / 2, 1e-9);  // 500 m^3
  EXPECT_NEAR(-v.net_m3 / truth, 1.0, 0.005);
  EXPECT_LT(v.nodata_area_m2, 0.01 * v.mask_area_m2);
  std::printf("pool: %zu points, truth %.2f m3, estimate %.2f m3 (%.3f %%)\n", cloud.size(), truth, -v.net_m3,
              100 * (-v.net_m3 / truth - 1));
}

}  // namespace
}  // namespace pitlab::estimators

// The pool scene against closed-form geometry: volumes, solid validity, DSM heights, targets.
#include <cmath>
#include <numbers>
#include <random>

#include "../core/test_util.hpp"
#include "scene_test_util.hpp"
#include "pitlab/scenes/pool.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/scenes/surface.hpp"

namespace pitlab::scenes {
namespace {
using test::TempDir;

// The divergence-theorem volume of an exactly planar mesh differs from the formula only by rounding
// (sums of ~50 products of numbers <= 1e3): 1e-9 relative is the bound and far above it.
constexpr double kVolumeRelTol = 1e-9;
// DSM heights come from ray/plane intersections in float64: 1e-6 m is the bound.
constexpr double kHeightTol_m = 1e-6;

double box_minus_solid(const Mesh& m, const PoolOptions& o, double base_depth_m) {
  const double box = (o.length_m + 2 * (o.deck_width_m + o.surround_m)) * (o.width_m + 2 * (o.deck_width_m + o.surround_m)) *
                     (o.deep_depth_m + base_depth_m);
  return box - enclosed_volume(m);
}

class PoolShapes : public ::testing::TestWithParam<PoolOptions> {};

TEST_P(PoolShapes, MeshVolumeEqualsClosedForm) {
  const PoolOptions o = GetParam();
  const Mesh m = make_pool_solid(o, 1.0);
  EXPECT_EQ(solid_problem(m), "");
  const double formula = o.length_m * o.width_m * (o.shallow_depth_m + o.deep_depth_m) / 2;  // trapezoid prism
  EXPECT_NEAR(box_minus_solid(m, o, 1.0) / formula, 1.0, kVolumeRelTol);
  EXPECT_DOUBLE_EQ(pool_volume_closed_form(o), formula);
}

TEST_P(PoolShapes, DsmEqualsAnalyticSurfaceAwayFromWalls) {
  const PoolOptions o = GetParam();
  const Mesh m = make_pool_solid(o, 1.0);
  const SurfaceSampler s(m);
  std::mt19937_64 rng(3);
  const double hx = o.length_m / 2 + o.deck_width_m, hy = o.width_m / 2 + o.deck_width_m;
  std::uniform_real_distribution<double> ux(-hx, hx), uy(-hy, hy);
  int basin = 0;
  for (int i = 0; i < 2000; ++i) {
    const double x = ux(rng), y = uy(rng);
    const double dx = std::abs(x) - o.length_m / 2, dy = std::abs(y) - o.width_m / 2;
    if (std::abs(dx) < 1e-3 || std::abs(dy) < 1e-3) continue;  // on a wall the DSM is ambiguous
    const bool in_basin = dx < 0 && dy < 0;
    const double truth = in_basin ? -(o.shallow_depth_m + (o.deep_depth_m - o.shallow_depth_m) * (x + o.length_m / 2) / o.length_m) : 0.0;
    basin += in_basin;
    // (x, y) along the pool's length and width; the scene's ENU turned by rotation_deg (closed form).
    const double a = o.rotation_deg * std::numbers::pi / 180;
    const auto z = s.height(std::cos(a) * x - std::sin(a) * y, std::sin(a) * x + std::cos(a) * y);
    ASSERT_TRUE(z.has_value());
    EXPECT_NEAR(*z, truth, kHeightTol_m) << "at " << x << ", " << y;
  }
  EXPECT_GT(basin, 200);  // the sample covers the floor, not just the deck
  // The surround is flat at deck level out to its edge, and nothing lies beyond it.
  const double a = o.rotation_deg * std::numbers::pi / 180;
  EXPECT_NEAR(*s.height(std::cos(a) * (hx + o.surround_m - 0.5), std::sin(a) * (hx + o.surround_m - 0.5)), 0.0, kHeightTol_m);
  EXPECT_FALSE(s.height(std::cos(a) * (hx + o.surround_m + 1), std::sin(a) * (hx + o.surround_m + 1)).has_value());
}

INSTANTIATE_TEST_SUITE_P(Shapes, PoolShapes,
                         ::testing::Values(PoolOptions{}, PoolOptions{50.0, 21.0, 1.8, 1.8, 3.0, 0.3},
                                           PoolOptions{10.3, 4.7, 0.9, 3.4, 2.2, 0.2},
                                           PoolOptions{25.0, 12.5, 1.2, 2.0, 5.0, 0.3, 20.0, 33.0},     // turned (issue 27)
                                           PoolOptions{10.3, 4.7, 0.9, 3.4, 2.2, 0.2, 20.0, -121.5}));

std::string scene_yaml(const std::string& pool, const std::string& targets = "") {
  return "name: t\nseed: 5\nanchor: {lat_deg: 47.5, lon_deg: 19.0, h_m: 110}\npool:\n" + pool + targets;
}

// A turned pool's scene: its truth volume (the solid's, by the divergence theorem over the turned
// mesh) equals the closed form, its mask and extent are the turned rectangles (same areas), and its
// targets lie on the turned deck, clear of the basin.
TEST(PoolScene, TurnedPoolKeepsItsVolumeAndTargetsOnTheDeck) {
  TempDir dir;
  test::write_file(dir / "s.yaml", scene_yaml("  length_m: 25\n  rotation_deg: 40\n", "targets: {layout: perimeter, count: 8, check_count: 3, size_m: 1}\n"));
  const BuiltScene b = build_scene(load_scene(dir / "s.yaml"));
  EXPECT_NEAR(b.volumes[0].mesh_m3 / (25.0 * 12.5 * (1.2 + 2.0) / 2), 1.0, kVolumeRelTol);
  EXPECT_NEAR(b.mask.area(), 25.0 * 12.5, 1e-9);
  EXPECT_NEAR(b.extent.area(), 35.0 * 22.5, 1e-9);
  const double a = 40 * std::numbers::pi / 180;
  EXPECT_TRUE(b.mask.contains({std::cos(a) * 12.0, std::sin(a) * 12.0}));   // near the deep end, along the turned axis
  EXPECT_FALSE(b.mask.contains({12.0, 0.0 - 9.0}));
  ASSERT_EQ(b.targets.points.size(), 8u);
  for (const auto& g : b.targets.points) {
    // Back into the pool's own axes: on the deck, outside the basin by the disc's radius.
    const double x = std::cos(a) * g.position.x() + std::sin(a) * g.position.y(), y = -std::sin(a) * g.position.x() + std::cos(a) * g.position.y();
    EXPECT_TRUE(std::abs(x) > 12.5 + 0.5 || std::abs(y) > 6.25 + 0.5) << g.id;
    EXPECT_LE(std::abs(x), 17.5 - 0.5) << g.id;
    EXPECT_LE(std::abs(y), 11.25 - 0.5) << g.id;
  }
}

TEST(PoolScene, BuildsTruthAndTargets) {
  TempDir dir;
  test::write_file(dir / "s.yaml", scene_yaml("  length_m: 25\n", "targets: {layout: random, count: 10, check_count: 4, size_m: 1, min_spacing_m: 4}\n"));
  const BuiltScene b = build_scene(load_scene(dir / "s.yaml"));
  ASSERT_EQ(b.volumes.size(), 1u);
  EXPECT_NEAR(b.volumes[0].mesh_m3, 25.0 * 12.5 * (1.2 + 2.0) / 2, 500.0 * kVolumeRelTol);
  ASSERT_EQ(b.targets.points.size(), 10u);
  EXPECT_EQ(b.targets.with_role(GcpRole::Check).size(), 4u);
  for (const auto& g : b.targets.points) {
    // Whole disc on the deck: outside the basin by its radius, inside the deck extent.
    const bool clear_of_basin = std::abs(g.position.x()) > 12.5 + 0.5 || std::abs(g.position.y()) > 6.25 + 0.5;
    EXPECT_TRUE(clear_of_basin) << g.id;
    EXPECT_LE(std::abs(g.position.x()), 17.5 - 0.5);
    EXPECT_LE(std::abs(g.position.y()), 11.25 - 0.5);
    EXPECT_EQ(g.position.z(), 0.0);
    for (const auto& h : b.targets.points)
      if (&h != &g) {
        EXPECT_GE((h.position - g.position).norm(), 4.0);
      }
  }
  // Same seed, same layout.
  EXPECT_EQ(build_scene(load_scene(dir / "s.yaml")).targets.points[3].position, b.targets.points[3].position);
}

TEST(PoolScene, WritesFilesWithTruthInEveryFrame) {
  TempDir dir;
  test::write_file(dir / "s.yaml", scene_yaml("  length_m: 25\n"));
  const BuiltScene b = build_scene(load_scene(dir / "s.yaml"));
  const SceneFiles f = write_scene(b, dir / "out");
  for (const auto& p : {f.mesh, f.truth, f.dsm, f.mask, f.targets}) EXPECT_TRUE(std::filesystem::exists(p)) << p;
  const auto truth = nlohmann::json::parse(test::read_file(f.truth));
  EXPECT_EQ(truth["schema"], "pitlab.scene_truth");
  EXPECT_EQ(truth["utm_frame"], "UTM34N");  // 19.0 E is in zone 34
  const auto& t0 = truth["targets"][0];
  const LocalEnu enu({47.5, 19.0, 110});
  const Eigen::Vector3d p(t0["enu_m"][0], t0["enu_m"][1], t0["enu_m"][2]);
  EXPECT_NEAR(t0["wgs84"]["h_m"].get<double>(), enu.geodetic_from_enu(p).h_m, 1e-9);
  EXPECT_EQ(truth["config"]["pool"]["length_m"], 25.0);
}

TEST(PoolSceneBadInput, EachErrorNamesTheField) {
  TempDir dir;
  auto expect = [&](const std::string& yaml, std::initializer_list<std::string> parts) {
    test::expect_scene_error(dir, yaml, parts);
  };
  expect(scene_yaml("  length_m: -25\n"), {"scene.yaml:5:3", "pool.length_m", "must be > 0"});
  expect(scene_yaml("  width_m: 0\n"), {"pool.width_m", "must be > 0"});
  expect(scene_yaml("  shallow_depth_m: 2.5\n  deep_depth_m: 1.0\n"), {"pool.deep_depth_m", "depth profile inverted"});
  expect(scene_yaml("  lenght_m: 25\n"), {"scene.yaml:5:3", "pool.lenght_m", "unknown key"});
  expect(scene_yaml("  length_m: 25\n", "targets: {count: 200, size_m: 1}\n"), {"targets.count", "overlap"});
  expect(scene_yaml("  deck_width_m: 0.8\n", "targets: {size_m: 1}\n"), {"targets.size_m", "does not fit"});
  expect(scene_yaml("  length_m: 25\n", "targets: {count: 3, check_count: 3}\n"), {"targets.check_count"});
  expect("name: t\nanchor: {lat_deg: 95, lon_deg: 0, h_m: 0}\npool: {}\n", {"anchor.lat_deg", "must be <= 90"});
  expect("name: t\nanchor: {lat_deg: 45, lon_deg: 0, h_m: 0}\n", {"no kind"});
  expect(scene_yaml("  length_m: 25\n", "sun: {utc: \"2024-06-21T22:00:00Z\"}\n"), {"sun.utc", "dark"});
  expect(scene_yaml("  length_m: 25\n", "sun: {utc: \"2024-06-21T10:00:00Z\", elevation_deg: 40}\n"), {"sun.utc", "not both"});
  expect(scene_yaml("  length_m: 25\n", "sun: {utc: \"tomorrow\"}\n"), {"sun.utc", "not a UTC time"});
}

}  // namespace
}  // namespace pitlab::scenes

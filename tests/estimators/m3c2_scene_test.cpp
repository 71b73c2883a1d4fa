// M3C2's change ratio (seed 002 Eq. 8) on the scenes' own edits: a landslide block with steep
// sides sliding 3.5 m horizontally (ratio near +1 on its front face, -1 on its back face) and a
// cut lowering the floor by 3 m (ratio near 0, distance -3 m). The truth is the edit itself.
#include <cmath>
#include <random>

#include "../core/test_util.hpp"
#include "epoch_clouds.hpp"
#include "pitlab/estimators/m3c2.hpp"

namespace pitlab::estimators {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(M3C2OnSceneEdits, SlidingBlockVersusLoweredFloor) {
  test::TempDir dir;
  // The pit of scenes/pit_floor_cut.yaml (floor at -60 m, 90 m x 55 m, rotated 20 degrees) with a
  // 16 m x 10 m block 3 m high, sides at 75 degrees, sliding 3.5 m south, and a 3 m deep cut north
  // of it.
  std::string yaml = test::read_file(std::filesystem::path(PITLAB_SOURCE_DIR) / "scenes/pit_floor_cut.yaml");
  yaml = yaml.substr(0, yaml.find("epochs:"));
  yaml +=
      "epochs:\n  - name: slide\n    edits:\n"
      "      - {type: landslide, centre_m: [0, 0], size_m: [16, 10], height_m: 3, repose_angle_deg: 75, displacement_m: [0, -3.5]}\n"
      "      - {type: cut, centre_m: [0, 14], size_m: [16, 8], depth_m: 3, wall_angle_deg: 60}\n";
  test::write_file(dir / "slide.yaml", yaml);
  const scenes::BuiltScene b = scenes::build_scene(scenes::load_scene(dir / "slide.yaml"));
  ASSERT_EQ(b.epochs.size(), 2u);
  // 400 points per m^2 with 1 cm noise, over the block and the cut only.
  const PointCloud ref = test::sample_surface(b.epochs[0].ground.mesh, b.frame, 400, 0.01, 1, 10, 19);
  const PointCloud cmp = test::sample_surface(b.epochs[1].ground.mesh, b.frame, 400, 0.01, 2, 10, 19);
  M3C2Options o;
  o.normal_scales_m = {1.0};
  o.projection_scale_m = 1.0;
  o.max_depth_m = 5.0;

  // Core points by position from the truth: the middle of the block's front (south) and back
  // (north) faces, whose plan is the 0.80 m band inside the 16 x 10 footprint's edge (the footprint
  // is the block's base), and the cut's floor away from its walls.
  const double floor_z = -60.0, run = 3 / std::tan(75 * std::numbers::pi / 180);
  std::vector<Eigen::Vector3d> front, back, cut;
  for (const auto& p : ref.positions) {
    const double h = p.z() - floor_z;
    if (std::abs(p.x()) < 6 && h > 0.8 && h < 2.2) {
      if (p.y() > -5 && p.y() < -5 + run) front.push_back(p);
      if (p.y() < 5 && p.y() > 5 - run) back.push_back(p);
    }
    if (std::abs(p.x()) < 5 && std::abs(p.y() - 14) < 2 && cut.size() < 400) cut.push_back(p);
  }
  ASSERT_GT(front.size(), 200u);
  ASSERT_GT(back.size(), 200u);
  ASSERT_EQ(cut.size(), 400u);
  auto field = [&](const std::vector<Eigen::Vector3d>& core, auto get) {
    std::vector<double> v;
    for (const auto& r : m3c2(ref, cmp, core, o))
      if (r.status == M3C2Status::Ok) v.push_back(get(r));
    EXPECT_GT(v.size(), core.size() * 9 / 10);
    return v;
  };
  const auto ratio = [](const M3C2Point& r) { return r.c_ratio; };
  const auto distance = [](const M3C2Point& r) { return r.distance_m; };
  // The faces move 3.5 m along y; their normals lean 15 degrees from horizontal, so M3C2 measures
  // 3.5 sin(75) = 3.38 m along them and the ratio is sin(75) = 0.966 (signed).
  EXPECT_NEAR(median(field(front, ratio)), std::sin(75 * std::numbers::pi / 180), 0.03);
  EXPECT_NEAR(median(field(back, ratio)), -std::sin(75 * std::numbers::pi / 180), 0.03);
  EXPECT_NEAR(median(field(front, distance)), 3.5 * std::sin(75 * std::numbers::pi / 180), 0.05);
  EXPECT_NEAR(median(field(back, distance)), -3.5 * std::sin(75 * std::numbers::pi / 180), 0.05);
  // The lowered floor: vertical change, ratio ~0 (its sign is the distance's: negative).
  EXPECT_NEAR(median(field(cut, distance)), -3.0, 0.01);
  const auto cut_ratio = field(cut, ratio);
  EXPECT_LT(std::abs(median(cut_ratio)), 0.02);
  EXPECT_LE(median(cut_ratio), 0.0);
}

}  // namespace
}  // namespace pitlab::estimators

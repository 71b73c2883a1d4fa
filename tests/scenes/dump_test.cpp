// The terraced dump scene (seed 001's detritus dump) against truths that do not use the pit
// code it mirrors: a square dump's volume above its toe from frustum volumes, and its surface
// height from the inward distance to the toe.
#include <algorithm>
#include <cmath>
#include <random>

#include "../core/test_util.hpp"
#include "scene_test_util.hpp"
#include "pitlab/scenes/open_pit.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/scenes/surface.hpp"

namespace pitlab::scenes {
namespace {
using test::TempDir;

// A 100 m square toe, two 10 m lifts at 45 degrees, a 5 m berm: the lower lift rises from the
// 100 m square to an 80 m one, the berm runs to 70 m, the upper lift rises to the 50 m plateau.
// Each lift is a square frustum, V = h (A1 + A2 + sqrt(A1 A2)) / 3, over everything below it.
const std::string kSquareDump =
    "name: d\nseed: 4\nanchor: {lat_deg: 25.19, lon_deg: 116.41, h_m: 400}\ndump:\n"
    "  outline: {shape: polygon, vertices_m: [[-50, -50], [50, -50], [50, 50], [-50, 50]]}\n"
    "  lifts: 2\n  lift_height_m: 10\n  face_angle_deg: 45\n  berm_width_m: 5\n  extent_m: [-100, -100, 100, 100]\n";
constexpr double kSquareDumpVolume_m3 = 10.0 / 3 * (100.0 * 100 + 80 * 80 + 100 * 80) + 10.0 / 3 * (70.0 * 70 + 50 * 50 + 70 * 50);

// Height of the square dump from the inward distance s to its toe: faces rise 1 m per metre
// (45 degrees), the berm is flat at 10 m, the plateau at 20 m. NaN outside the toe.
double square_dump_height(const Eigen::Vector2d& p) {
  const double s = 50.0 - std::max(std::abs(p.x()), std::abs(p.y()));
  if (s < 0) return std::nan("");
  if (s <= 10) return s;
  if (s <= 15) return 10.0;
  return std::min(10.0 + (s - 15), 20.0);
}

TEST(DumpScene, SquareDumpVolumeIsTheSumOfItsFrustaAndItsSurfaceRisesAsDesigned) {
  TempDir dir;
  test::write_file(dir / "d.yaml", kSquareDump + "targets: {layout: random, count: 80, check_count: 10, size_m: 1, min_spacing_m: 2}\n");
  const BuiltScene b = build_scene(load_scene(dir / "d.yaml"));
  EXPECT_EQ(b.spec.kind, "dump");
  ASSERT_EQ(b.volumes.size(), 1u);
  EXPECT_EQ(b.volumes[0].name, "dump_above_toe");
  EXPECT_EQ(b.volumes[0].side, VolumeSide::AbovePlane);
  // Planar faces: the mesh (CGAL corefinement) and the offset-area closed form agree with the
  // frusta to rounding; 1e-6 m x the 10^4 m^2 toe is the corefinement's slab (surface.hpp).
  EXPECT_NEAR(b.volumes[0].mesh_m3, kSquareDumpVolume_m3, 1e-6 * 1e4 + 1e-9 * kSquareDumpVolume_m3);
  EXPECT_NEAR(b.volumes[0].closed_form_m3.value(), kSquareDumpVolume_m3, 1e-9 * kSquareDumpVolume_m3);

  const SurfaceSampler s(b.ground.mesh);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-60, 60);
  int inside = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d p = test::draws(u, u, rng);
    const double truth = square_dump_height(p);
    const auto z = s.height(p.x(), p.y());
    ASSERT_TRUE(z.has_value());
    if (std::isnan(truth)) continue;
    ++inside;
    EXPECT_NEAR(*z, truth, 1e-6) << p.transpose();
  }
  EXPECT_GT(inside, 1000);
  // Targets lie on flat ground only: the natural ground outside the toe, the berm or the plateau.
  // 80 random targets: the berm (1,500 m^2) and the plateau (2,500 m^2) of the 40,000 m^2 site
  // get some (this seed: several of each), the faces none.
  ASSERT_EQ(b.targets.points.size(), 80u);
  int on_berm = 0, on_plateau = 0;
  for (const auto& g : b.targets.points) {
    const double truth = square_dump_height(g.position.head<2>());
    if (std::isnan(truth)) continue;
    on_berm += std::abs(g.position.z() - 10.0) < 1e-6;
    on_plateau += std::abs(g.position.z() - 20.0) < 1e-6;
    EXPECT_TRUE(std::abs(g.position.z() - 10.0) < 1e-6 || std::abs(g.position.z() - 20.0) < 1e-6) << g.id << " at " << g.position.transpose();
  }
  EXPECT_GT(on_berm, 0);
  EXPECT_GT(on_plateau, 0);
}

TEST(DumpSceneBadInput, EachErrorNamesTheField) {
  TempDir dir;
  auto expect = [&](const std::string& yaml, std::initializer_list<std::string> parts) {
    test::expect_scene_error(dir, yaml, parts);
  };
  // Two lifts need 2 x 10 + 5 = 25 m from the toe inwards; a 40 m square has 20.
  expect("name: d\nanchor: {lat_deg: 25, lon_deg: 116, h_m: 0}\ndump:\n"
         "  outline: {shape: polygon, vertices_m: [[-20, -20], [20, -20], [20, 20], [-20, 20]]}\n"
         "  lifts: 2\n  lift_height_m: 10\n  face_angle_deg: 45\n  berm_width_m: 5\n  extent_m: [-100, -100, 100, 100]\n",
         {"dump.outline", "too small", "25.0 m"});
  expect(kSquareDump + "  ramp: {width_m: 10}\n", {"dump.ramp"});
  expect(kSquareDump + "open_pit: {}\n", {"one kind"});
  expect(kSquareDump + "epochs: [{name: e, edits: []}]\n", {"epochs", "open_pit scenes only"});
  // The 100 m toe and its 25 m apron need 75 m each side of the centre.
  expect(kSquareDump.substr(0, kSquareDump.find("  extent_m")) + "  extent_m: [-60, -60, 60, 60]\n", {"dump.extent_m", "apron"});
}

}  // namespace
}  // namespace pitlab::scenes

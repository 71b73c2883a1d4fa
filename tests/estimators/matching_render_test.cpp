// Matching on real renders: two overlapping nadir views of the pool scene rendered by povray. Every
// verified match is checked against the scene's geometry (the ray through the feature in image a
// meets the true surface; that point projected into image b must be the matched feature), which
// does not come from the matcher.
#include <opencv2/imgcodecs.hpp>

#include "../core/test_util.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/estimators/features.hpp"
#include "pitlab/scenes/povray.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/sim/flight.hpp"
#include "pitlab/sim/render.hpp"

namespace pitlab::estimators {
namespace {
using test::TempDir;

TEST(MatchingOnRenders, VerifiedMatchesAreGeometricallyTrue) {
  if (sim::povray_version().empty()) GTEST_SKIP() << "povray is not installed";
  TempDir dir;
  test::write_file(dir / "pool.yaml", "name: pool\nanchor: {lat_deg: 47.5, lon_deg: 19.0, h_m: 110}\npool: {}\n");
  const scenes::BuiltScene scene = scenes::build_scene(scenes::load_scene(dir / "pool.yaml"));
  write_text_atomically(dir / "scene.inc", scenes::povray_scene(scene));
  Camera cam;
  cam.width_px = 480, cam.height_px = 320;
  cam.fx_px = cam.fy_px = 420, cam.cx_px = 239.5, cam.cy_px = 159.5;
  Pose a, b;
  a.world_from_cam = b.world_from_cam = sim::world_from_camera(0, 0, 0);
  a.centre = {-6, 0, 18};  // 20 m x 14 m footprints, 60 % overlap
  b.centre = {2, 0, 18};
  sim::render_images(dir / "scene.inc", {{"a", cam, a, dir / "a.png"}, {"b", cam, b, dir / "b.png"}}, {0.1, 3, 0, dir / "cache"});
  FeatureOptions fo;
  fo.max_features = 3000;
  const Features fa = image_features(dir / "a.png", fo, dir / "fcache"), fb = image_features(dir / "b.png", fo, dir / "fcache");
  const PairMatches m = match_pair(fa, fb, MatchOptions{}, cam);
  ASSERT_GE(m.matches.size(), 200u) << "putative " << m.putative;
  const RayCaster ground(scene.ground.mesh);
  int good = 0;
  for (const auto& [i, j] : m.matches) {
    const Eigen::Vector2d pa = fa.xy[static_cast<std::size_t>(i)].cast<double>(), pb = fb.xy[static_cast<std::size_t>(j)].cast<double>();
    const auto hit = ground.first_hit(a.centre, a.world_from_cam * *cam.ray(pa));
    if (!hit) continue;
    const auto pred = cam.project(b.cam_from_world_point(hit->point));
    if (pred && (*pred - pb).norm() < 1.5) ++good;
  }
  // SIFT localises to a few tenths of a pixel; 1.5 px is generous for true matches. A small
  // share may be repeated tile texture that happens to satisfy the epipolar constraint.
  RecordProperty("verified_matches", static_cast<int>(m.matches.size()));
  EXPECT_GE(good, 0.95 * static_cast<double>(m.matches.size())) << good << " of " << m.matches.size();
}

}  // namespace
}  // namespace pitlab::estimators

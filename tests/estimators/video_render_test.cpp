// Seed 003's video method on a rendered video: the 640 x 480 video camera at half resolution,
// 6 fps at 2 m/s along 8 m beside the pool (scenes/pool.yaml) at 10 m height looking north 40
// degrees down, ~18 m range (about 1 degree of parallax per frame). (The rock face itself renders
// at ~4 s a frame from its 7 MB mesh: too slow for a test.) Judged against the truth the tracker
// never sees: the true poses and the true surface (ray cast through each tracked feature).
//
// Tolerances:
//  - keyframes: the true mean triangulation angle with the previous keyframe is at least 3 degrees
//    less the essential-matrix estimate's error (0.3 degrees) and at most one frame's parallax
//    beyond 3 degrees (plus the same 0.3), unless the keyframe was forced by lost tracks;
//  - KLT: tracked positions in the next keyframe within 0.5 px of the true projection on average
//    (KLT is a sub-pixel method; a few frames of drift and the render's noise add up to ~0.2 px);
//  - SfM on the tracks (>= 3 keyframes each): every keyframe registers, reprojection RMSE below
//    1.5 px (the seed's 3 px epipolar threshold lets some drifted tracks through: measured 0.99 px
//    while the mean KLT error is 0.17 px), and the camera centres after a similarity within 1 GSD
//    (3.8 cm; measured 0.92 GSD). One straight strip of keyframes 3 degrees apart is weak
//    geometry: a point's depth is good to ~0.2 px / f x range / sin 3 deg = 14 cm, so centimetres
//    of centre error are expected; the bound catches a failed reconstruction (metres), not finesse.
#include "../core/test_util.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/estimators/reconstruction.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/sim/render.hpp"
#include "pitlab/sim/survey.hpp"
#include "pitlab/validation/poses.hpp"

#include <numbers>

namespace pitlab::estimators {
namespace {
namespace fs = std::filesystem;

TEST(VideoOnRenders, KeyframesTracksAndStructureFromMotion) {
  if (sim::povray_version().empty()) GTEST_SKIP() << "povray is not installed";
  test::TempDir dir;
  const fs::path src = PITLAB_SOURCE_DIR;
  const scenes::BuiltScene s = scenes::build_scene(scenes::load_scene(src / "scenes/pool.yaml"));
  const scenes::SceneFiles files = scenes::write_scene(s, dir / "scene");
  test::write_file(dir / "video.yaml",
                   "name: pool_video\nseed: 5\ncamera: {preset: video_640, scale: 0.5}\n"
                   "plan:\n  area: extent\n  video:\n    fps: 6.0\n    speed_mps: 2.0\n"
                   "    path_m: [[-10.0, -16.0, 10.0], [-2.0, -16.0, 10.0]]\n    look_azimuth_deg: 0.0\n    look_elevation_deg: -40.0\n"
                   "gnss: {mode: dgps}\nrender: {antialias: 0.1}\n");
  const sim::FlightSpec spec = sim::load_flight(dir / "video.yaml");
  const sim::SurveyInputs in{s.frame, &s.ground.mesh, s.targets, s.extent.outer, s.mask.outer, files.pov_include};
  const sim::FlightResult flight = sim::run_flight(in, spec, dir / "flight", sim::FlightMode::Render);
  const auto& shots = flight.plan.shots;
  ASSERT_GE(shots.size(), 20u);  // 25 frames
  const Camera& cam = flight.plan.camera;
  std::vector<fs::path> frames;
  for (const auto& shot : shots) frames.push_back(dir / "flight/images" / shot.name);

  const VideoTracks v = track_video(frames, cam);
  ASSERT_GE(v.keyframes.size(), 5u);
  const RayCaster ground(s.ground.mesh);
  const double per_frame_deg = std::atan(flight.plan.trigger_distance_m / flight.plan.video_range_m) * 180 / std::numbers::pi;
  double err_sum = 0.0;
  int err_n = 0;
  for (const PairMatches& p : v.pairs) {
    if (p.j != p.i + 1) continue;  // the consecutive links
    const Pose& a = shots[static_cast<std::size_t>(v.keyframes[static_cast<std::size_t>(p.i)])].pose;
    const Pose& b = shots[static_cast<std::size_t>(v.keyframes[static_cast<std::size_t>(p.j)])].pose;
    double angle = 0.0;
    int n = 0;
    for (const auto& [fa, fb] : p.matches) {
      const auto hit = ground.first_hit(a.centre, a.world_from_cam * *cam.ray(v.features[static_cast<std::size_t>(p.i)].xy[static_cast<std::size_t>(fa)].cast<double>()));
      if (!hit) continue;
      angle += std::acos((hit->point - a.centre).normalized().dot((hit->point - b.centre).normalized())), ++n;
      const auto px = cam.project(b.cam_from_world_point(hit->point));
      if (px) err_sum += (*px - v.features[static_cast<std::size_t>(p.j)].xy[static_cast<std::size_t>(fb)].cast<double>()).norm(), ++err_n;
    }
    ASSERT_GT(n, 50);
    const double deg = angle / n * 180 / std::numbers::pi;
    EXPECT_GE(deg, 3.0 - 0.3) << "keyframe " << p.j;
    if (p.j + 1 < static_cast<int>(v.keyframes.size())) {
      EXPECT_LE(deg, 3.0 + per_frame_deg + 0.3) << "keyframe " << p.j;
    }
  }
  ASSERT_GT(err_n, 0);
  EXPECT_LT(err_sum / err_n, 0.5) << "KLT positions against the true projections";

  std::vector<ImageInput> inputs;
  for (std::size_t i = 0; i < shots.size(); ++i) inputs.push_back({frames[i], shots[i].name, std::nullopt});
  ReconstructionOptions o;
  o.progress = ProgressStyle::Silent;
  const Reconstruction r = reconstruct_video(inputs, Frame(), cam, o);
  ASSERT_FALSE(r.components.empty());
  const SfmResult& m = r.components.front().model;
  EXPECT_EQ(m.registered(), static_cast<int>(v.keyframes.size()));
  std::vector<validation::NamedPose> est, truth;
  for (std::size_t k = 0; k < r.images.size(); ++k)
    if (m.poses[k]) est.push_back({r.images[k].name, *m.poses[k]});
  for (const auto& shot : shots) truth.push_back({shot.name, shot.pose});
  const auto acc = validation::pose_accuracy(est, truth, validation::PoseAlignment::Similarity);
  RecordProperty("centre_rmse_gsd", std::to_string(acc.centre_rmse_m / flight.plan.rendered_gsd_m));
  EXPECT_LT(m.reprojection_rmse_px, 1.5);
  EXPECT_LT(acc.centre_rmse_m, flight.plan.rendered_gsd_m);
}

}  // namespace
}  // namespace pitlab::estimators

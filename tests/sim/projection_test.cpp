// The guard on the POV-Ray camera convention (sim/render.hpp): a scene with targets rendered by
// the real povray from nadir and oblique cameras; the target centres detected in the images by
// OpenCV must lie where the pinhole model (core/camera.hpp) projects their true positions.
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <tuple>
#include <cstdlib>
#include <fmt/format.h>
#include <numbers>

#include "../core/target_detect.hpp"
#include "../core/test_util.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/scenes/povray.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/sim/flight.hpp"
#include "pitlab/sim/render.hpp"

namespace pitlab::sim {
namespace {
using test::TempDir;

// Issue 4: within 0.5 px (mean). Measured 0.09 px: the detector is biased by about 0.1 px on
// these 10-20 px discs, more where they are foreshortened. 0.25 px still leaves a half-pixel
// error of the convention (0.72 px) far outside, which the second check below demonstrates.
constexpr double kMeanError_px = 0.25;
constexpr double kMaxError_px = 0.5;
constexpr double kAntialias = 0.0;  // supersample every pixel: adaptive AA leaves stair-stepped edges

TEST(PovRayProjection, TargetsAppearWhereThePinholeModelPutsThem) {
  if (povray_version().empty()) GTEST_SKIP() << "povray is not installed";
  TempDir dir;
  test::write_file(dir / "pool.yaml",
                   "name: pool\nanchor: {lat_deg: 47.5, lon_deg: 19.0, h_m: 110}\npool: {}\n"
                   "targets: {layout: perimeter, count: 16, check_count: 4, size_m: 2.0}\n");
  const scenes::BuiltScene scene = scenes::build_scene(scenes::load_scene(dir / "pool.yaml"));
  write_text_atomically(dir / "scene.inc", scenes::povray_scene(scene));

  Camera cam;
  cam.width_px = 480, cam.height_px = 360;
  cam.fx_px = cam.fy_px = 420.0;
  cam.cx_px = 239.5, cam.cy_px = 179.5;
  // The 2 m targets lie every 6 m along the middle of the deck, 15 m east-west and 8.75 m north-south
  // of the centre. Nadir views from 22 m over two corners of the deck, one with the image top
  // east, and obliques from four sides looking down at 25-45 degrees, one rolled.
  std::vector<Pose> poses;
  for (const auto& [c, yaw] : {std::pair{Eigen::Vector3d(-9, -4, 22), 0.0}, {Eigen::Vector3d(9, 4, 22), 90.0}}) {
    Pose p;
    p.world_from_cam = world_from_camera(yaw, 0.0, 0.0);
    p.centre = c;
    poses.push_back(p);
  }
  for (const auto& [c, at, roll] : {std::tuple{Eigen::Vector3d(-30, -22, 14), Eigen::Vector3d(-12, -8, 0), 0.0},
                                    {Eigen::Vector3d(34, 4, 16), Eigen::Vector3d(15, 2, 0), 0.0},
                                    {Eigen::Vector3d(4, 30, 15), Eigen::Vector3d(2, 9, 0), 15.0},
                                    {Eigen::Vector3d(-34, 10, 18), Eigen::Vector3d(-13, 4, 0), 0.0}}) {
    Pose p = Pose::look_at(c, at, {0, 0, 1});
    p.world_from_cam = p.world_from_cam * Eigen::AngleAxisd(roll * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    poses.push_back(p);
  }
  std::vector<RenderJob> jobs;
  for (std::size_t i = 0; i < poses.size(); ++i) jobs.push_back({fmt::format("view{}", i), cam, poses[i], dir / fmt::format("view{}.png", i)});
  const RenderStats stats = render_images(dir / "scene.inc", jobs, {kAntialias, 3, 0, dir / "cache"});
  EXPECT_EQ(stats.rendered, static_cast<int>(jobs.size()));

  const RayCaster ground(scene.ground.mesh);
  Camera shifted = cam;  // the classic mistake: POV-Ray's pixel centres taken as OpenCV's
  shifted.cx_px += 0.5, shifted.cy_px += 0.5;
  double sum = 0.0, sum_shifted = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    cv::Mat gray;
    cv::imread(jobs[i].output_png.string(), cv::IMREAD_GRAYSCALE).convertTo(gray, CV_32F);
    ASSERT_FALSE(gray.empty());
    for (const auto& g : scene.targets.points) {
      const Eigen::Vector3d pc = poses[i].cam_from_world_point(g.position);
      const auto px = cam.project(pc);
      // Only targets well inside the image, whose disc is at least 6 px in radius even where
      // foreshortened (the detector's window must stay on the checkerboard), and not hidden
      // by the pool's walls.
      if (!px || px->x() < 12 || px->y() < 12 || px->x() > cam.width_px - 13 || px->y() > cam.height_px - 13) continue;
      const Eigen::Vector3d to_cam = poses[i].centre - g.position;
      if (cam.fx_px * 1.0 * to_cam.normalized().z() / to_cam.norm() < 6.0) continue;
      if (!ground.visible(poses[i].centre, g.position, 0.05)) continue;
      const auto found = test::detect_cross(gray, *px, 3);  // a convention error moves it < 1 px
      ASSERT_TRUE(found.has_value());
      const Eigen::Vector2d measured(found->x, found->y);
      const double err = (measured - *px).norm();
      EXPECT_LT(err, kMaxError_px) << jobs[i].name << " " << g.id << " predicted " << px->transpose() << " measured "
                                   << measured.transpose();
      sum += err;
      sum_shifted += (measured - *shifted.project(pc)).norm();
      ++n;
    }
  }
  ASSERT_GE(n, 24) << "too few target sightings to test the convention";
  RecordProperty("mean_error_px", std::to_string(sum / n));
  RecordProperty("mean_error_half_pixel_shifted_px", std::to_string(sum_shifted / n));
  std::printf("%d sightings in %zu images: mean error %.4f px (%.4f px with the principal point shifted by 0.5 px)\n", n,
              jobs.size(), sum / n, sum_shifted / n);
  EXPECT_LT(sum / n, kMeanError_px);
  EXPECT_GT(sum_shifted / n, 0.5);

  // Rendering again finds every image in the cache.
  EXPECT_EQ(render_images(dir / "scene.inc", jobs, {kAntialias, 3, 0, dir / "cache"}).cached, static_cast<int>(jobs.size()));
}

// Issue 28: the scene include's path is written into each view's .pov file and the render ran
// through a shell. A study folder named with quotes, a command substitution and a POV-Ray
// directive renders as any other: the path reaches POV-Ray as a string and povray runs without a shell.
TEST(PovRayRender, HostileFolderNamesAreOnlyNames) {
  if (povray_version().empty()) GTEST_SKIP() << "povray is not installed";
  TempDir dir;
  const std::string marker = (dir / "PWNED").string();
  const std::filesystem::path folder = dir / ("we\"ird\" 'it''s' $(touch " + marker + ") `touch " + marker + "`; #declare X = 1;");
  std::filesystem::create_directories(folder);
  test::write_file(folder / "scene.inc", "sphere { <0, 0, 0>, 1 pigment { rgb 1 } }\nlight_source { <0, 10, -10> rgb 1 }\n");
  Camera cam;
  cam.width_px = 32, cam.height_px = 24;
  cam.fx_px = cam.fy_px = 30.0;
  cam.cx_px = 15.5, cam.cy_px = 11.5;
  Pose p = Pose::look_at({0, -5, 0}, {0, 0, 0}, {0, 0, 1});
  const RenderStats stats = render_images(folder / "scene.inc", {{"hostile", cam, p, folder / "view.png"}}, {0.1, 3, 1, folder / "cache"});
  EXPECT_EQ(stats.rendered, 1);
  const cv::Mat img = cv::imread((folder / "view.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(img.at<unsigned char>(12, 16), 100);  // the white sphere at the centre, lit
  EXPECT_FALSE(std::filesystem::exists(marker));
  // A deep folder: POV-Ray's strings hold at most 256 characters, a study folder's path need not.
  std::filesystem::path deep = folder;
  for (int k = 0; k < 5; ++k) deep /= std::string(60, static_cast<char>('a' + k));
  std::filesystem::create_directories(deep);
  std::filesystem::copy_file(folder / "scene.inc", deep / "scene.inc");
  EXPECT_EQ(render_images(deep / "scene.inc", {{"deep", cam, p, deep / "view.png"}}, {0.1, 3, 1, deep / "cache"}).rendered, 1);
  EXPECT_TRUE(std::filesystem::exists(deep / "view.png"));
}

}  // namespace
}  // namespace pitlab::sim

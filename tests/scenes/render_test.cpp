// The POV-Ray export seen through the real povray binary: targets rendered by an orthographic
// camera straight down must appear where the ENU -> POV-Ray axis mapping and pixel convention put
// them. Target centres are detected in the image by OpenCV (Harris maximum + cornerSubPix on the
// checkerboard's centre cross), not taken from the prediction.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>

#include "pitlab/core/atomic_file.hpp"

#include "../core/target_detect.hpp"
#include "../core/test_util.hpp"
#include "pitlab/scenes/povray.hpp"
#include "pitlab/scenes/scene.hpp"

namespace pitlab::scenes {
namespace {
using test::TempDir;

// Issue 3: each centre within 0.5 px. With 20 px targets and anti-aliasing the detector is good to
// a few hundredths of a pixel, so a 0.15 px mean bound still leaves a half-pixel convention error
// (0.5 px in x and y, 0.71 px in all) far outside.
constexpr double kMaxError_px = 0.5;
constexpr double kMeanError_px = 0.15;

TEST(PovRayRender, TargetsAppearAtTheirPredictedPixels) {
  if (std::system("povray --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "povray is not installed";
  TempDir dir;
  test::write_file(dir / "pool.yaml",
                   "name: pool\nanchor: {lat_deg: 47.5, lon_deg: 19.0, h_m: 110}\npool: {}\n"
                   "targets: {layout: random, count: 12, check_count: 4, size_m: 1.0, min_spacing_m: 3}\n");
  const BuiltScene scene = build_scene(load_scene(dir / "pool.yaml"));
  const OrthoView view = ortho_view_of(scene, 0.05);
  write_text_atomically(dir / "scene.inc", povray_scene(scene));
  write_text_atomically(dir / "top.pov", povray_ortho_camera(view, "scene.inc"));
  const std::string cmd = fmt::format("cd {} && povray +Itop.pov +Otop.png +W{} +H{} +A0.1 +AM2 +R3 -D +FN >povray.log 2>&1",
                                      dir.path().string(), view.width_px, view.height_px);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_file(dir / "povray.log");
  const cv::Mat image = cv::imread((dir / "top.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty());
  cv::Mat gray;
  image.convertTo(gray, CV_32F);

  double sum = 0.0, sum_naive = 0.0;
  for (const auto& g : scene.targets.points) {
    const Eigen::Vector2d predicted = ortho_pixel(view, g.position);
    const auto found = test::detect_cross(gray, predicted, 6);
    ASSERT_TRUE(found.has_value()) << g.id;
    const Eigen::Vector2d measured(found->x, found->y);
    const double err = (measured - predicted).norm();
    EXPECT_LT(err, kMaxError_px) << g.id << " predicted " << predicted.transpose() << " measured " << measured.transpose();
    sum += err;
    // The same prediction without POV-Ray's half-pixel offset: must be measurably worse, or this
    // test could not catch that convention error.
    sum_naive += (measured - (predicted + Eigen::Vector2d(0.5, 0.5))).norm();
  }
  const double n = static_cast<double>(scene.targets.points.size());
  RecordProperty("mean_error_px", std::to_string(sum / n));
  RecordProperty("mean_error_half_pixel_shifted_px", std::to_string(sum_naive / n));
  std::printf("mean target error %.4f px (%.4f px with the half-pixel convention error)\n", sum / n, sum_naive / n);
  EXPECT_LT(sum / n, kMeanError_px);
  EXPECT_GT(sum_naive / n, 0.5);
}

}  // namespace
}  // namespace pitlab::scenes

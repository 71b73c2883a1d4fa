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

// Texture-poor surfaces: the deck rendered with low_texture contrast 0.1 keeps a tenth of its
// grey-level variation (a 3 x 3 m patch of flat deck, straight down, so shading is constant):
// the measured ratio is bounded by 0.2 (anti-aliasing and the colour map's clipping make it
// differ a little from 0.1), and an unknown material is an error naming it.
TEST(PovRayRender, LowTextureKeepsItsShareOfTheContrast) {
  if (std::system("povray --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "povray is not installed";
  TempDir dir;
  auto patch_sd = [&](const std::string& extra) {
    test::write_file(dir / "pool.yaml", "name: pool\nanchor: {lat_deg: 47.5, lon_deg: 19.0, h_m: 110}\npool: {surround_m: 2}\n"
                                        "targets: {layout: random, count: 4, check_count: 1, size_m: 1.0, min_spacing_m: 3}\n" + extra);
    const BuiltScene scene = build_scene(load_scene(dir / "pool.yaml"));
    const OrthoView view = ortho_view_of(scene, 0.1);
    write_text_atomically(dir / "scene.inc", povray_scene(scene));
    write_text_atomically(dir / "top.pov", povray_ortho_camera(view, "scene.inc"));
    const std::string cmd = fmt::format("cd {} && povray +Itop.pov +Otop.png +W{} +H{} -A -D +FN >povray.log 2>&1", dir.path().string(),
                                        view.width_px, view.height_px);
    EXPECT_EQ(std::system(cmd.c_str()), 0) << test::read_file(dir / "povray.log");
    const cv::Mat image = cv::imread((dir / "top.png").string(), cv::IMREAD_GRAYSCALE);
    // The deck beyond the coping on the pool's long axis (the basin ends at x = 12.5 m, the deck at 17.5 m).
    const Eigen::Vector2d c = ortho_pixel(view, {15.0, 0.0, 0.0});
    cv::Scalar mean, sd;
    cv::meanStdDev(image(cv::Rect(static_cast<int>(c.x()) - 15, static_cast<int>(c.y()) - 15, 30, 30)), mean, sd);
    return sd[0];
  };
  const double rich = patch_sd(""), poor = patch_sd("low_texture: {materials: [deck], contrast: 0.1}\n");
  RecordProperty("sd_rich", std::to_string(rich));
  RecordProperty("sd_poor", std::to_string(poor));
  EXPECT_GT(rich, 10.0);
  EXPECT_LT(poor / rich, 0.2);
  test::write_file(dir / "bad.yaml", "name: pool\nanchor: {lat_deg: 47.5, lon_deg: 19.0, h_m: 110}\npool: {}\nlow_texture: {materials: [sand]}\n");
  try {
    (void)load_scene(dir / "bad.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("unknown material 'sand'"));
  }
}

// A mover (haul truck) is where its shuttle puts it at the render's PitlabTime: straight down at
// 0.1 m per pixel, the difference from the same scene without it marks the truck (and its
// shadow); at t = 2 s it has moved 12 m (120 px) along its track (on the deck beside the basin)
// from t = 0, at t = 7 s it is on its way back (24 m track at 6 m/s: 42 m travelled, 6 m from
// the start). And a render's own sun direction (PitlabSunDirection, for sun motion) replaces the
// scene's: the deck in a 10 degree sun is far darker than in a 60 degree one (Lambert: sin 10 /
// sin 60 = 0.2 of the direct light).
TEST(PovRayRender, MoversFollowTheRendersTimeAndTheSunItsDirection) {
  if (std::system("povray --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "povray is not installed";
  TempDir dir;
  const std::string base = "name: pool\nanchor: {lat_deg: 47.5, lon_deg: 19.0, h_m: 110}\npool: {}\n"
                           "targets: {layout: random, count: 4, check_count: 1, size_m: 1.0, min_spacing_m: 3}\n";
  auto render = [&](const std::string& extra, const std::string& prelude, const std::string& name) {
    test::write_file(dir / (name + ".yaml"), base + extra);
    const BuiltScene scene = build_scene(load_scene(dir / (name + ".yaml")));
    const OrthoView view = ortho_view_of(scene, 0.1);
    write_text_atomically(dir / (name + ".inc"), povray_scene(scene));
    std::string cam = povray_ortho_camera(view, name + ".inc");
    cam.replace(cam.find("#include"), 0, prelude);
    write_text_atomically(dir / (name + ".pov"), cam);
    const std::string cmd = fmt::format("cd {} && povray +I{}.pov +O{}.png +W{} +H{} -A -D +FN >povray.log 2>&1", dir.path().string(), name,
                                        name, view.width_px, view.height_px);
    EXPECT_EQ(std::system(cmd.c_str()), 0) << test::read_file(dir / "povray.log");
    cv::Mat img = cv::imread((dir / (name + ".png")).string(), cv::IMREAD_GRAYSCALE);
    return std::pair{img, view};
  };
  const std::string truck = "movers: [{from: [-12, 9.3], to: [12, 9.3], speed_mps: 6, size_m: [6, 3, 3]}]\n";
  const auto [empty, view] = render("", "", "empty");
  auto centre_x = [&](const cv::Mat& with) {
    cv::Mat diff;
    cv::absdiff(with, empty, diff);
    const cv::Moments m = cv::moments(diff > 30, true);
    EXPECT_GT(m.m00, 500.0);  // the truck's 6 x 3 m are 1800 px
    return m.m10 / m.m00;
  };
  const double x0 = centre_x(render(truck, "#declare PitlabTime = 0;\n", "t0").first);
  const double x2 = centre_x(render(truck, "#declare PitlabTime = 2;\n", "t2").first);
  const double x7 = centre_x(render(truck, "#declare PitlabTime = 7;\n", "t7").first);
  EXPECT_NEAR(x2 - x0, 120.0, 2.0);
  EXPECT_NEAR(x7 - x0, 60.0, 2.0);
  const Eigen::Vector2d deck = ortho_pixel(view, {0.0, -9.0, 0.0});
  auto deck_mean = [&](const cv::Mat& img) {
    return cv::mean(img(cv::Rect(static_cast<int>(deck.x()) - 20, static_cast<int>(deck.y()) - 20, 40, 40)))[0];
  };
  const double low = deck_mean(render("", "#declare PitlabSunDirection = <0, 0.17365, 0.98481>;\n", "low").first);
  const double high = deck_mean(render("", "#declare PitlabSunDirection = <0, 0.86603, 0.5>;\n", "high").first);
  RecordProperty("deck_low_sun", std::to_string(low));
  RecordProperty("deck_high_sun", std::to_string(high));
  EXPECT_LT(low, 0.7 * high);  // measured 0.58 (the ambient and the sky light lift the low sun)
}

}  // namespace
}  // namespace pitlab::scenes

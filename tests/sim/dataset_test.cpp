// The dataset a flight writes, read back by other code: EXIF through GDAL's JPEG driver (not the
// library that wrote it), lens distortion against the camera model's own projection, sensor
// noise against its sigma, and target observations against a hand-computed projection.
#include <gdal_priv.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#include "../core/test_util.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/sim/images.hpp"
#include "pitlab/sim/survey.hpp"

namespace pitlab::sim {
namespace {

EffectOptions effects_with(bool distortion, double motion_blur_px, double vignetting, double noise_sigma) {
  EffectOptions o;
  o.distortion = distortion, o.motion_blur_px = motion_blur_px, o.vignetting = vignetting, o.noise_sigma = noise_sigma;
  return o;
}
using test::TempDir;

// A centred pinhole camera of w x h pixels and focal length f pixels.
Camera pinhole(int w, int h, double f) {
  Camera c;
  c.width_px = w, c.height_px = h;
  c.fx_px = c.fy_px = f;
  c.cx_px = (w - 1) / 2.0, c.cy_px = (h - 1) / 2.0;
  return c;
}

// "(39) (7) (48.0012)" -> decimal degrees.
double exif_degrees(const char* text) {
  double d = 0, m = 0, s = 0;
  EXPECT_EQ(std::sscanf(text, " (%lf) (%lf) (%lf)", &d, &m, &s), 3) << text;
  return d + m / 60 + s / 3600;
}

TEST(Dataset, ExifGpsReadsBackThroughGdal) {
  TempDir dir;
  const cv::Mat image(48, 64, CV_8UC3, cv::Scalar(90, 120, 150));
  const ExifInfo exif{"DJI", "FC6310S", 8.8, {39.1312345, 27.5809876, 281.25}, "2024:09:15 08:00:12"};
  write_jpeg(dir / "a.jpg", image, exif, 90);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"a.jpg"});  // no temporary left behind
  GDALAllRegister();
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen((dir / "a.jpg").c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  ASSERT_NE(ds->GetMetadataItem("EXIF_GPSLatitude"), nullptr);
  // 1e-4 arc seconds of resolution: 3 mm.
  EXPECT_NEAR(exif_degrees(ds->GetMetadataItem("EXIF_GPSLatitude")), 39.1312345, 1e-7);
  EXPECT_NEAR(exif_degrees(ds->GetMetadataItem("EXIF_GPSLongitude")), 27.5809876, 1e-7);
  EXPECT_STREQ(ds->GetMetadataItem("EXIF_GPSLatitudeRef"), "N");
  EXPECT_STREQ(ds->GetMetadataItem("EXIF_GPSLongitudeRef"), "E");
  EXPECT_NEAR(std::atof(std::string(ds->GetMetadataItem("EXIF_GPSAltitude")).substr(1).c_str()), 281.25, 1e-3);
  EXPECT_STREQ(ds->GetMetadataItem("EXIF_Make"), "DJI");
  EXPECT_STREQ(ds->GetMetadataItem("EXIF_Model"), "FC6310S");
  EXPECT_NEAR(std::atof(std::string(ds->GetMetadataItem("EXIF_FocalLength")).substr(1).c_str()), 8.8, 1e-3);
  EXPECT_EQ(ds->GetRasterXSize(), 64);
  GDALClose(ds);
}

TEST(Dataset, DistortionMovesPointsWhereTheCameraModelProjectsThem) {
  Camera cam = pinhole(400, 300, 350);
  cam.distortion = {-0.12, 0.03, 0.0, 0.001, -0.0005};
  for (const auto& ideal : {Eigen::Vector2d(320.0, 60.0), Eigen::Vector2d(50.0, 250.0), Eigen::Vector2d(360.0, 262.0)}) {
    cv::Mat img(cam.height_px, cam.width_px, CV_8UC1, cv::Scalar(0));
    cv::circle(img, cv::Point(static_cast<int>(ideal.x()), static_cast<int>(ideal.y())), 3, cv::Scalar(255), cv::FILLED);
    const cv::Mat out = apply_effects(img, cam, effects_with(true, 0.0, 0.0, 0.0), 1);
    const cv::Moments m = cv::moments(out, false);
    const Eigen::Vector2d found(m.m10 / m.m00, m.m01 / m.m00);
    // Where the model sends the ideal point: project() applies the distortion.
    const Eigen::Vector3d ray((std::floor(ideal.x()) - cam.cx_px) / cam.fx_px, (std::floor(ideal.y()) - cam.cy_px) / cam.fy_px, 1.0);
    const Eigen::Vector2d expected = *cam.project(ray);
    EXPECT_LT((found - expected).norm(), 0.15) << "ideal " << ideal.transpose() << " found " << found.transpose() << " expected "
                                               << expected.transpose();
    EXPECT_GT((expected - ideal).norm(), 1.0);  // the distortion is large enough to matter here
  }
}

TEST(Dataset, SensorNoiseHasItsSigma) {
  const Camera cam = pinhole(400, 300, 300);
  const cv::Mat grey(300, 400, CV_8UC1, cv::Scalar(128));
  const cv::Mat noisy = apply_effects(grey, cam, effects_with(false, 0.0, 0.0, 4.0), 9);
  cv::Scalar mean, sd;
  cv::meanStdDev(noisy, mean, sd);
  // 120000 pixels; rounding to integers adds 1/12 grey level^2 of variance: sqrt(16 + 1/12).
  EXPECT_NEAR(sd[0], std::sqrt(16.0 + 1.0 / 12), 0.05);
  EXPECT_NEAR(mean[0], 128.0, 0.05);
  EXPECT_EQ(cv::norm(apply_effects(grey, cam, effects_with(false, 0.0, 0.0, 4.0), 9), noisy), 0.0);  // seeded
}

// Vignetting scales brightness by 1 - v r^2 (r = 1 at the corners); motion blur smears a point
// into a vertical run of speed x exposure / GSD pixels, conserving its energy.
TEST(Dataset, VignettingAndMotionBlurFollowTheirFormulas) {
  const Camera cam = pinhole(201, 101, 200);
  const cv::Mat grey(101, 201, CV_8UC1, cv::Scalar(200));
  const cv::Mat v = apply_effects(grey, cam, effects_with(false, 0.0, 0.25, 0.0), 1);
  EXPECT_EQ(v.at<unsigned char>(50, 100), 200);                       // centre: r = 0
  EXPECT_NEAR(v.at<unsigned char>(0, 0), 200 * (1 - 0.25), 1.0);      // corner: r = 1
  cv::Mat dot(101, 201, CV_8UC1, cv::Scalar(0));
  dot.at<unsigned char>(50, 100) = 210;
  const cv::Mat b = apply_effects(dot, cam, effects_with(false, 7.0, 0.0, 0.0), 1);
  for (int dy = -3; dy <= 3; ++dy) EXPECT_EQ(b.at<unsigned char>(50 + dy, 100), 30) << dy;  // 210 / 7
  EXPECT_EQ(b.at<unsigned char>(54, 100), 0);
  EXPECT_EQ(b.at<unsigned char>(50, 101), 0);  // along the flight direction only
}

// Rolling shutter: a dot at row y0 of the middle row's view lands at y = (y0 - s/2) / (1 - s/H)
// (images.hpp), found by its intensity centroid; the middle row stays, the top moves up by about
// s/2 and the bottom down; columns do not move. And the target observations move the same way.
// Exposure gain scales a flat image exactly.
TEST(Dataset, RollingShutterMovesRowsAlongTheTrackAndGainScales) {
  const Camera cam = pinhole(201, 301, 300);
  EffectOptions o;
  o.rolling_shutter_px = 12.0;
  for (const double y0 : {30.0, 150.0, 270.0}) {
    cv::Mat dot(301, 201, CV_32FC1, cv::Scalar(0));
    cv::circle(dot, cv::Point(100 * 16, static_cast<int>(y0 * 16)), 3 * 16, cv::Scalar(100), cv::FILLED, cv::LINE_AA, 4);
    const cv::Mat out = apply_effects(dot, cam, o, 1);
    const cv::Moments m = cv::moments(out), m0 = cv::moments(dot);
    const double y_drawn = m0.m01 / m0.m00;  // the anti-aliased disc's own centroid
    const double expected = (y_drawn - 6.0) / (1.0 - 12.0 / 301);
    EXPECT_NEAR(m.m01 / m.m00, expected, 0.05) << y0;
    EXPECT_NEAR(m.m10 / m.m00, m0.m10 / m0.m00, 1e-3);
  }
  const cv::Mat grey(301, 201, CV_8UC1, cv::Scalar(100));
  EffectOptions g;
  g.gain = 1.2;
  EXPECT_EQ(cv::countNonZero(apply_effects(grey, cam, g, 1) != 120), 0);

  Mesh ground;
  const auto a = ground.add_vertex(MeshPoint(-100, -100, 0)), b = ground.add_vertex(MeshPoint(100, -100, 0)),
             c = ground.add_vertex(MeshPoint(100, 100, 0)), d = ground.add_vertex(MeshPoint(-100, 100, 0));
  ground.add_face(a, b, c);
  ground.add_face(a, c, d);
  FlightPlan plan;
  plan.camera = cam;
  Shot shot;
  shot.name = "IMG_0001.jpg";
  shot.pose.world_from_cam = world_from_camera(0, 0, 0);
  shot.pose.centre = {0, 0, 50};
  plan.shots = {shot};
  GcpSet targets;
  targets.points.push_back({"T1", GcpRole::Control, {3, 12, 0}, {0.02, 0.02, 0.02}});
  const auto ideal = observe_targets(plan, targets, RayCaster(ground), false, 0.0, 1);
  const auto moved = observe_targets(plan, targets, RayCaster(ground), false, 0.0, 1, 12.0);
  ASSERT_EQ(ideal.size(), 1u);
  ASSERT_EQ(moved.size(), 1u);
  EXPECT_NEAR(moved[0].pixel.y(), (ideal[0].pixel.y() - 6.0) / (1.0 - 12.0 / 301), 1e-9);
  EXPECT_EQ(moved[0].pixel.x(), ideal[0].pixel.x());
}

// Cloud shadows: the Boolean model covers its `cover` fraction of the ground (sampled on a 2 km
// square: about 600 independent shadow-sized cells, so 3 standard errors are 0.06), the field
// drifts with the wind as a whole, and a nadir image's brightness field is the ground's factor
// under each pixel (exact at the grid's nodes).
TEST(Dataset, CloudShadowsCoverTheirFractionAndDriftWithTheWind) {
  CloudShadowSettings cs;
  cs.cover = 0.4, cs.size_m = 40, cs.darkness = 0.6, cs.wind_mps = 8, cs.wind_from_deg = 270;  // from the west: moving east
  const Eigen::AlignedBox2d area(Eigen::Vector2d(-1000, -1000), Eigen::Vector2d(1000, 1000));
  const CloudShadows clouds(cs, area, 600.0, 7);
  EXPECT_NEAR(clouds.velocity().x(), 8.0, 1e-9);
  EXPECT_NEAR(clouds.velocity().y(), 0.0, 1e-9);
  int shaded = 0, n = 0;
  for (double x = -990; x < 1000; x += 10)
    for (double y = -990; y < 1000; y += 10, ++n) shaded += clouds.factor({x, y}, 300.0) < 1.0 - cs.darkness / 2;
  EXPECT_NEAR(static_cast<double>(shaded) / n, 0.4, 0.06);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(12, -40), Eigen::Vector2d(-300, 250)})
    EXPECT_DOUBLE_EQ(clouds.factor(p + Eigen::Vector2d(80, 0), 10.0), clouds.factor(p, 0.0));
  double lo = 1.0;
  for (double x = -990; x < 1000; x += 10) lo = std::min(lo, clouds.factor({x, 0}, 0));
  EXPECT_NEAR(lo, 1.0 - cs.darkness, 1e-9);  // full shadow somewhere on a 2 km line

  Mesh ground;
  const auto a = ground.add_vertex(MeshPoint(-2000, -2000, 0)), b = ground.add_vertex(MeshPoint(2000, -2000, 0)),
             c = ground.add_vertex(MeshPoint(2000, 2000, 0)), d = ground.add_vertex(MeshPoint(-2000, 2000, 0));
  ground.add_face(a, b, c);
  ground.add_face(a, c, d);
  const Camera cam = pinhole(161, 121, 100);
  Pose pose;
  pose.world_from_cam = world_from_camera(0, 0, 0);
  pose.centre = {30, -20, 200};
  const cv::Mat f = illumination_field(clouds, cam, pose, 42.0, RayCaster(ground), 8);
  ASSERT_EQ(f.rows, 121);
  ASSERT_EQ(f.cols, 161);
  for (const auto& [px, py] : {std::pair{0, 0}, std::pair{80, 56}, std::pair{160, 120}, std::pair{40, 96}}) {
    const Eigen::Vector3d ray = pose.world_from_cam * *cam.ray({static_cast<double>(px), static_cast<double>(py)});
    const Eigen::Vector3d g = pose.centre + ray * (-pose.centre.z() / ray.z());
    EXPECT_NEAR(f.at<float>(py, px), clouds.factor(g.head<2>(), 42.0), 1e-5) << px << "," << py;
  }
}

TEST(Dataset, TargetObservationsAndOdmGcpList) {
  TempDir dir;
  Mesh ground;
  const auto a = ground.add_vertex(MeshPoint(-100, -100, 0)), b = ground.add_vertex(MeshPoint(100, -100, 0)),
             c = ground.add_vertex(MeshPoint(100, 100, 0)), d = ground.add_vertex(MeshPoint(-100, 100, 0));
  ground.add_face(a, b, c);
  ground.add_face(a, c, d);
  const RayCaster caster(ground);
  FlightPlan plan;
  plan.camera = pinhole(400, 300, 500);
  Shot s;
  s.name = "IMG_0001.jpg";
  s.pose.world_from_cam = world_from_camera(0, 0, 0);
  s.pose.centre = {10, 20, 50};
  plan.shots = {s};
  const Frame enu = Frame::enu({39.13, 27.58, 250});
  GcpSet truth;
  truth.frame = enu;
  // Under the camera; 5 m east and 3 m north of it (x = cx + 500 x 5 / 50, y = cy - 500 x 3 / 50);
  // far outside the image.
  truth.points = {{"G1", GcpRole::Control, {10, 20, 0}, {}}, {"C1", GcpRole::Check, {15, 23, 0}, {}},
                  {"G2", GcpRole::Control, {90, 20, 0}, {}}};
  const auto obs = observe_targets(plan, truth, caster, false, 0.0, 1);
  ASSERT_EQ(obs.size(), 2u);
  EXPECT_TRUE(obs[0].pixel.isApprox(Eigen::Vector2d(199.5, 149.5), 1e-9));
  EXPECT_TRUE(obs[1].pixel.isApprox(Eigen::Vector2d(249.5, 119.5), 1e-9));
  write_odm_gcp_list(dir / "gcp_list.txt", truth, GcpRole::Control, obs, enu);
  const std::string text = test::read_file(dir / "gcp_list.txt");
  EXPECT_EQ(text.substr(0, text.find('\n')), "EPSG:32635");
  EXPECT_THAT(text, ::testing::HasSubstr(" 200.00 150.00 IMG_0001.jpg G1\n"));  // corner-origin pixels
  EXPECT_THAT(text, ::testing::Not(::testing::HasSubstr("C1")));
}

}  // namespace
}  // namespace pitlab::sim

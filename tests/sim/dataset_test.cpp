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
    const cv::Mat out = apply_effects(img, cam, {true, 0.0, 0.0, 0.0}, 1);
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
  const cv::Mat noisy = apply_effects(grey, cam, {false, 0.0, 0.0, 4.0}, 9);
  cv::Scalar mean, sd;
  cv::meanStdDev(noisy, mean, sd);
  // 120000 pixels; rounding to integers adds 1/12 grey level^2 of variance: sqrt(16 + 1/12).
  EXPECT_NEAR(sd[0], std::sqrt(16.0 + 1.0 / 12), 0.05);
  EXPECT_NEAR(mean[0], 128.0, 0.05);
  EXPECT_EQ(cv::norm(apply_effects(grey, cam, {false, 0.0, 0.0, 4.0}, 9), noisy), 0.0);  // seeded
}

// Vignetting scales brightness by 1 - v r^2 (r = 1 at the corners); motion blur smears a point
// into a vertical run of speed x exposure / GSD pixels, conserving its energy.
TEST(Dataset, VignettingAndMotionBlurFollowTheirFormulas) {
  const Camera cam = pinhole(201, 101, 200);
  const cv::Mat grey(101, 201, CV_8UC1, cv::Scalar(200));
  const cv::Mat v = apply_effects(grey, cam, {false, 0.0, 0.25, 0.0}, 1);
  EXPECT_EQ(v.at<unsigned char>(50, 100), 200);                       // centre: r = 0
  EXPECT_NEAR(v.at<unsigned char>(0, 0), 200 * (1 - 0.25), 1.0);      // corner: r = 1
  cv::Mat dot(101, 201, CV_8UC1, cv::Scalar(0));
  dot.at<unsigned char>(50, 100) = 210;
  const cv::Mat b = apply_effects(dot, cam, {false, 7.0, 0.0, 0.0}, 1);
  for (int dy = -3; dy <= 3; ++dy) EXPECT_EQ(b.at<unsigned char>(50 + dy, 100), 30) << dy;  // 210 / 7
  EXPECT_EQ(b.at<unsigned char>(54, 100), 0);
  EXPECT_EQ(b.at<unsigned char>(50, 101), 0);  // along the flight direction only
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

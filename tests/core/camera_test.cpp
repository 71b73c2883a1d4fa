// Camera projection against OpenCV's cv::projectPoints (an independent implementation of the same
// Brown-Conrady model), and pose conventions against hand-derived directions.
#include <opencv2/calib3d.hpp>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/pose.hpp"
#include "pitlab/core/transform.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {

Camera survey_camera() {
  Camera c;
  c.model = "test";
  c.width_px = 4000;
  c.height_px = 3000;
  c.fx_px = 3200.0;
  c.fy_px = 3201.5;
  c.cx_px = 1999.5 + 12.3;
  c.cy_px = 1499.5 - 7.1;
  c.distortion = {-0.12, 0.08, -0.01, 0.0015, -0.0008};
  return c;
}

TEST(Camera, ProjectionMatchesOpenCv) {
  const Camera cam = survey_camera();
  std::vector<cv::Point3d> pts;
  for (double x = -0.6; x <= 0.6; x += 0.2)
    for (double y = -0.45; y <= 0.45; y += 0.15) pts.emplace_back(x * 50.0, y * 50.0, 50.0);
  const cv::Matx33d K(cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1);
  const auto& d = cam.distortion;
  const std::vector<double> dist = {d.k1, d.k2, d.p1, d.p2, d.k3};  // OpenCV's order
  std::vector<cv::Point2d> expected;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, expected);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto px = cam.project({pts[i].x, pts[i].y, pts[i].z});
    ASSERT_TRUE(px.has_value());
    EXPECT_NEAR(px->x(), expected[i].x, 1e-9);
    EXPECT_NEAR(px->y(), expected[i].y, 1e-9);
  }
  EXPECT_FALSE(cam.project({0, 0, -1}).has_value());
}

TEST(Camera, RayInvertsProjection) {
  const Camera cam = survey_camera();
  for (double u : {0.0, 500.0, 2011.8, 3999.0})
    for (double v : {0.0, 1492.4, 2999.0}) {
      const auto ray = cam.ray({u, v});
      ASSERT_TRUE(ray.has_value());
      const auto px = cam.project(*ray * 37.0);
      ASSERT_TRUE(px.has_value());
      EXPECT_NEAR(px->x(), u, 1e-8);  // fixed-point undistortion converges to 1e-14 normalised
      EXPECT_NEAR(px->y(), v, 1e-8);
    }
}

TEST(Camera, ValidationNamesTheProblem) {
  Camera c = survey_camera();
  EXPECT_EQ(c.problem(), "");
  c.fx_px = 0.0;
  EXPECT_THAT(c.problem(), ::testing::HasSubstr("fx_px"));
  c = survey_camera();
  c.width_px = 0;
  EXPECT_THAT(c.problem(), ::testing::HasSubstr("image size"));
}

// A camera 100 m above the origin looking north and down 45 degrees, image up towards +U: the image
// x axis is east, and the centre pixel sees the ground point 100 m north.
TEST(Pose, LookAtFollowsCameraAxes) {
  const Pose p = Pose::look_at({0, 0, 100}, {0, 100, 0}, {0, 0, 1});
  EXPECT_NEAR((p.world_from_cam.col(0) - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(p.world_from_cam.determinant(), 1.0, 1e-12);
  const Eigen::Vector3d in_cam = p.cam_from_world_point({0, 100, 0});
  EXPECT_NEAR(in_cam.x(), 0.0, 1e-9);
  EXPECT_NEAR(in_cam.y(), 0.0, 1e-9);
  EXPECT_NEAR(in_cam.z(), std::sqrt(2.0) * 100.0, 1e-9);
  // A point further north appears higher in the image (smaller y, image y points down).
  EXPECT_LT(p.cam_from_world_point({0, 150, 0}).y(), 0.0);
  EXPECT_NEAR((p.world_from_cam_point(in_cam) - Eigen::Vector3d(0, 100, 0)).norm(), 0.0, 1e-9);
}

TEST(Similarity3, InverseAndComposition) {
  const Similarity3 a{1.5, Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(), {10, -5, 2}};
  const Similarity3 b{0.8, Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {0, 1, 0}};
  const Eigen::Vector3d x(3, 4, 5);
  // Hand-computed: 90 degrees about +z takes (1,0,0) to (0,1,0); scale 2 and shift (1,0,0).
  const Similarity3 rz{2.0, Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {1, 0, 0}};
  EXPECT_NEAR((rz * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 2, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(((a * b) * x - a * (b * x)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((a.inverse() * (a * x) - x).norm(), 0.0, 1e-12);
  EXPECT_TRUE((a.matrix() * x.homogeneous()).head<3>().isApprox(a * x, 1e-14));
}

// A camera calibrated in pixels in each tool's convention, converted to pitlab's (OpenCV's: the
// first pixel's centre at (0, 0)). COLMAP puts (0, 0) at the first pixel's corner, so its cx is
// 0.5 larger for the same point (COLMAP's documentation, "Camera models"); Metashape states cx, cy
// as offsets from the image centre w / 2 in corner coordinates (Agisoft Metashape User Manual,
// appendix "Camera models": u = w / 2 + cx + x f), so pitlab's cx is (w - 1) / 2 + cx.
TEST(Camera, CalibratedInPixelsInEachConvention) {
  auto parse = [](const std::string& yaml) { return parse_calibrated_camera(ConfigNode::parse(yaml, "cam.yaml")); };
  const std::string size = "width_px: 4000\nheight_px: 3000\nfx_px: 3000\n";
  const Camera centred = parse(size);
  EXPECT_DOUBLE_EQ(centred.cx_px, 1999.5);
  EXPECT_DOUBLE_EQ(centred.cy_px, 1499.5);
  EXPECT_DOUBLE_EQ(centred.fy_px, 3000);
  const Camera opencv = parse(size + "fy_px: 3001\ncx_px: 2010.25\ncy_px: 1490\ndistortion: {k1: -0.1, p2: 0.001}\n");
  EXPECT_DOUBLE_EQ(opencv.cx_px, 2010.25);
  EXPECT_DOUBLE_EQ(opencv.fy_px, 3001);
  EXPECT_DOUBLE_EQ(opencv.distortion.k1, -0.1);
  EXPECT_DOUBLE_EQ(opencv.distortion.p2, 0.001);
  const Camera colmap = parse(size + "cx_px: 2010.75\ncy_px: 1490.5\npixel_origin: pixel_corner\n");
  EXPECT_DOUBLE_EQ(colmap.cx_px, 2010.25);
  EXPECT_DOUBLE_EQ(colmap.cy_px, 1490.0);
  EXPECT_DOUBLE_EQ(parse(size + "pixel_origin: pixel_corner\n").cx_px, 1999.5);  // W / 2 there is the centre
  const Camera metashape = parse(size + "cx_px: 10.75\ncy_px: -9.5\npixel_origin: image_centre\n");
  EXPECT_DOUBLE_EQ(metashape.cx_px, 2010.25);
  EXPECT_DOUBLE_EQ(metashape.cy_px, 1490.0);
  // Scaled to images of half the size: a centred point stays centred, the focal length halves.
  const Camera half = scaled_to(centred, 2000, 1500);
  EXPECT_DOUBLE_EQ(half.cx_px, 999.5);
  EXPECT_DOUBLE_EQ(half.fx_px, 1500);
  EXPECT_DOUBLE_EQ(scaled_to(opencv, 2000, 1500).cx_px, (2010.25 + 0.5) / 2 - 0.5);
  EXPECT_THROW(scaled_to(centred, 2000, 2000), InputError);  // another aspect ratio
  EXPECT_THROW(parse("width_px: 4000\nheight_px: 3000\n"), InputError);                        // no focal length
  EXPECT_THROW(parse(size + "pixel_origin: top_left\n"), InputError);
  EXPECT_THROW(parse(size + "cx_px: 5000\n"), InputError);                                      // outside the image
  EXPECT_THROW(parse(size + "skew: 0\n"), InputError);                                          // unknown key
  EXPECT_THROW(parse(size + "distortion: {k4: 0.1}\n"), InputError);
}

}  // namespace
}  // namespace pitlab

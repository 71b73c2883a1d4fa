// Camera projection against OpenCV's cv::projectPoints (an independent implementation of the same
// Brown-Conrady model), and pose conventions against hand-derived directions.
#include <opencv2/calib3d.hpp>

#include "pitlab/core/camera.hpp"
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

}  // namespace
}  // namespace pitlab

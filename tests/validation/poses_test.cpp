// Pose accuracy against known transforms: estimated poses that are the true ones moved by a known
// similarity (scale 0.1, 30 degrees, 100 m shift) must come back exactly after the alignment, and
// without alignment known added errors must be reported exactly.
#include <Eigen/Geometry>

#include "../core/test_util.hpp"
#include "pitlab/validation/poses.hpp"

namespace pitlab::validation {
namespace {

std::vector<NamedPose> grid(bool one_line) {
  std::vector<NamedPose> out;
  for (int i = 0; i < 12; ++i) {
    NamedPose p;
    p.name = "img" + std::to_string(i);
    p.pose.world_from_cam << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    p.pose.centre = one_line ? Eigen::Vector3d(i * 5.0, 0, 30) : Eigen::Vector3d((i % 4) * 5.0, (i / 4) * 8.0, 30);
    out.push_back(p);
  }
  return out;
}

TEST(PoseAccuracy, UndoesAKnownSimilarityExactly) {
  const auto truth = grid(false);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.5236, Eigen::Vector3d(0.2, 0.3, 1).normalized()).toRotationMatrix();
  const Similarity3 est_from_truth{0.1, r, Eigen::Vector3d(100, -50, 7)};
  std::vector<NamedPose> est;
  for (const auto& t : truth) {
    NamedPose p = t;
    p.pose.centre = est_from_truth * p.pose.centre;
    p.pose.world_from_cam = r * p.pose.world_from_cam;
    est.push_back(p);
  }
  est.pop_back();  // one image not registered
  const PoseAccuracy a = pose_accuracy(est, truth, PoseAlignment::Similarity);
  EXPECT_EQ(a.compared, 11);
  ASSERT_EQ(a.missing.size(), 1u);
  EXPECT_EQ(a.missing[0], "img11");
  EXPECT_NEAR(a.truth_from_estimate.scale, 10.0, 1e-9);
  EXPECT_LT(a.centre_rmse_m, 1e-9);
  EXPECT_LT(a.rotation_rmse_deg, 1e-6);
  EXPECT_TRUE(a.rotation_determined);
  // As it stands (no alignment), the estimate is 100 m and 30 degrees away.
  EXPECT_GT(pose_accuracy(est, truth, PoseAlignment::None).centre_rmse_m, 50);
}

TEST(PoseAccuracy, WithoutAlignmentReportsTheErrorsAsTheyAre) {
  const auto truth = grid(false);
  auto est = truth;
  double sum_h = 0.0, sum_v = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const Eigen::Vector3d e(0.01 * static_cast<double>(i % 3), -0.02, 0.005 * static_cast<double>(i));
    est[i].pose.centre += e;
    sum_h += e.head<2>().squaredNorm(), sum_v += e.z() * e.z();
  }
  est[3].pose.world_from_cam = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()).toRotationMatrix() * est[3].pose.world_from_cam;
  const PoseAccuracy a = pose_accuracy(est, truth, PoseAlignment::None);
  EXPECT_NEAR(a.centre_rmse_h_m, std::sqrt(sum_h / 12), 1e-12);
  EXPECT_NEAR(a.centre_rmse_v_m, std::sqrt(sum_v / 12), 1e-12);
  EXPECT_NEAR(a.errors[3].rotation_deg, 0.01 * 180 / 3.14159265358979, 1e-9);
  EXPECT_NEAR(a.errors[5].centre_m.z(), 0.025, 1e-12);
}

TEST(PoseAccuracy, CollinearCentresLeaveTheRotationUndetermined) {
  const auto truth = grid(true);
  const PoseAccuracy a = pose_accuracy(truth, truth, PoseAlignment::Similarity);
  EXPECT_LT(a.centre_rmse_m, 1e-9);
  EXPECT_FALSE(a.rotation_determined);
  EXPECT_TRUE(std::isnan(a.rotation_rmse_deg));
  EXPECT_THROW(pose_accuracy({truth[0], truth[1]}, truth, PoseAlignment::Similarity), InputError);
}

// A true similarity (large rotation, scale 0.1, far shift) and an estimate off it by a known
// 10-arcsecond turn about the vertical applied on the dst side, 20 ppm of scale and a
// (1, -2, 3) cm shift: the errors come back as constructed (angles to 1e-6 arcsec: the
// AngleAxis round trip of a 5e-5 rad angle is exact to that).
TEST(SimilarityError, RecoversAKnownRotationScaleAndShiftOffset) {
  Similarity3 truth{0.1, Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(), {300, -200, 50}};
  const double turn = 10.0 / 206264.80624709636;
  Similarity3 est = truth;
  est.rotation = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * truth.rotation;
  est.scale = truth.scale * std::exp(20e-6);
  est.translation += Eigen::Vector3d(0.01, -0.02, 0.03);
  const SimilarityError e = similarity_error(est, truth);
  EXPECT_NEAR(e.rotation_arcsec.x(), 0.0, 1e-6);
  EXPECT_NEAR(e.rotation_arcsec.y(), 0.0, 1e-6);
  EXPECT_NEAR(e.rotation_arcsec.z(), 10.0, 1e-6);
  EXPECT_NEAR(e.scale_ppm, 20.0, 1e-6);
  EXPECT_NEAR((e.translation_m - Eigen::Vector3d(0.01, -0.02, 0.03)).norm(), 0.0, 1e-12);
  const SimilarityError zero = similarity_error(truth, truth);
  EXPECT_NEAR(zero.rotation_arcsec.norm() + std::abs(zero.scale_ppm) + zero.translation_m.norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace pitlab::validation

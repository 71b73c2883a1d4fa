// Rigid ICP against known transforms: two epochs of a terraced pit (one with its floor excavated
// by 5 m over 11 % of the area) sampled independently with 3 cm noise and misregistered by a known
// 1.2 degree + 2.2 m error, and analytic surfaces for degenerate and non-overlapping cases.
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "epoch_clouds.hpp"
#include "pitlab/estimators/icp.hpp"

namespace pitlab::estimators {
namespace {

constexpr double kDeg = std::numbers::pi / 180;
// The bounds for trimmed ICP at 2-5 cm noise.
constexpr double kTranslationTol_m = 0.01;
constexpr double kRotationTol_deg = 0.002;

// How far the estimate is from undoing the error: the residual transform's rotation angle and
// its displacement at the centre of the sampled area (the origin) and at its farthest corner.
struct Residual {
  double rotation_deg, centre_m, corner_m;
};
Residual residual(const Similarity3& ref_from_mov, const Similarity3& mov_from_ref) {
  const Similarity3 e = ref_from_mov * mov_from_ref;
  const Eigen::Vector3d corner(test::kSampledHalfX_m, test::kSampledHalfY_m, 0);
  return {Eigen::AngleAxisd(e.rotation).angle() / kDeg, e.translation.norm(), (e * corner - corner).norm()};
}

// 4 points / m^2 over 400 m x 320 m: 512,000 points per epoch.
constexpr double kDensity = 4.0;
// Seed 000 estimates on 1 % of a 15-20 million point cloud, 150-200 thousand points; 20 % of
// these clouds is about the same sample (more points constrain the rotation better: its sigma is
// ~0.002 degrees at 20,000 points and ~0.0008 degrees at 100,000).
IcpOptions seed_sample() {
  IcpOptions o;
  o.sample_fraction = 0.2;
  return o;
}

class PitEpochs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    test::TempDir dir;
    scene_ = new scenes::BuiltScene(test::pit_two_epochs(dir));
    ref_ = new PointCloud(test::sample_surface(scene_->epochs[0].ground.mesh, scene_->frame, kDensity, 0.03, 11));
    mov_ = new PointCloud(test::sample_surface(scene_->epochs[1].ground.mesh, scene_->frame, kDensity, 0.03, 12));
    transform_cloud(test::epoch_misregistration(), *mov_);
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete ref_;
    delete mov_;
  }
  static scenes::BuiltScene* scene_;
  static PointCloud *ref_, *mov_;
};
scenes::BuiltScene* PitEpochs::scene_ = nullptr;
PointCloud* PitEpochs::ref_ = nullptr;
PointCloud* PitEpochs::mov_ = nullptr;

TEST_F(PitEpochs, TrimmedPointToPlaneRecoversTheMisregistration) {
  const IcpResult r = icp(*ref_, *mov_, seed_sample());
  ASSERT_TRUE(r.converged) << r.status;
  const Residual e = residual(r.ref_from_mov, test::epoch_misregistration());
  EXPECT_LT(e.rotation_deg, kRotationTol_deg);
  EXPECT_LT(e.centre_m, kTranslationTol_m);
  EXPECT_LT(e.corner_m, 2 * kTranslationTol_m);  // 0.002 degrees over 256 m is 9 mm
  // The excavated floor (11 % of the points) is trimmed away, the rest kept: the estimated
  // overlap lies between the unchanged share and 1, and the inliers fit at the noise level
  // (point-to-plane: the noise of both clouds, sqrt(2) x 3 cm, projected on the normal).
  EXPECT_GT(r.inlier_fraction, 0.6);
  EXPECT_LT(r.inlier_fraction, 0.89);
  EXPECT_LT(r.inlier_rmse_m, 0.05);
  EXPECT_GT(r.overlap, 0.85);
  // The reported precision is a lower bound (independent residuals) but of the right order: the
  // actual error is within a few of its sigmas and the sigmas are below a millimetre.
  EXPECT_LT(r.sigma_translation_m.maxCoeff(), 1e-3);
  EXPECT_GT(r.sigma_translation_m.minCoeff(), 0.0);
  // The log shows the descent: the first iteration's rmse is the misregistration's.
  ASSERT_GE(r.log.size(), 3u);
  EXPECT_GT(r.log.front().rmse_m, 10 * r.log.back().rmse_m);
  std::size_t in_histogram = 0;
  for (auto n : r.residuals.counts) in_histogram += n;
  EXPECT_EQ(in_histogram, r.moving_sample);
  const RigidParameters p = rigid_parameters(r.ref_from_mov);
  EXPECT_LT((rigid_transform(p).matrix() - r.ref_from_mov.matrix()).norm(), 1e-12);
}

// Without trimming the 5 m deep floor drags the fit down: the "visibly fails".
TEST_F(PitEpochs, UntrimmedIcpIsPulledByTheExcavation) {
  IcpOptions o = seed_sample();
  o.overlap = 1.0;
  const IcpResult r = icp(*ref_, *mov_, o);
  const Residual e = residual(r.ref_from_mov, test::epoch_misregistration());
  EXPECT_GT(e.centre_m, 0.1) << "untrimmed ICP should be biased by the 11 % of points 5 m lower";
}

TEST_F(PitEpochs, FixedOverlapAndDistanceScheduleAlsoRecoverIt) {
  IcpOptions o = seed_sample();
  o.overlap = 0.8;
  o.max_distance_m = {10.0, 1.0, 0.2};
  const IcpResult r = icp(*ref_, *mov_, o);
  ASSERT_TRUE(r.converged) << r.status;
  const Residual e = residual(r.ref_from_mov, test::epoch_misregistration());
  EXPECT_LT(e.rotation_deg, kRotationTol_deg);
  EXPECT_LT(e.centre_m, kTranslationTol_m);
  EXPECT_EQ(r.log.back().stage, 2);
}

TEST_F(PitEpochs, StableAreaOutsideTheCrestIsEnough) {
  IcpOptions o = seed_sample();
  o.stable_area = Polygon{scene_->frame, {{-200, -160}, {200, -160}, {200, 160}, {-200, 160}}, {scene_->mask.outer}};
  const IcpResult r = icp(*ref_, *mov_, o);
  ASSERT_TRUE(r.converged) << r.status;
  const Residual e = residual(r.ref_from_mov, test::epoch_misregistration());
  EXPECT_LT(e.rotation_deg, 5 * kRotationTol_deg);  // the gently undulating ground constrains less than the pit
  EXPECT_LT(e.centre_m, 2 * kTranslationTol_m);
}

// A wavy analytic surface z = 2 sin(x / 15) cos(y / 11) (no excavation) for the remaining cases.
PointCloud wavy(double shift_x, std::uint64_t seed, double sigma, double flat = 1.0, double wavelength = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-50, 50);
  std::normal_distribution<double> n(0, sigma);
  PointCloud c;
  for (int i = 0; i < 30000; ++i) {
    const double x = u(rng), y = u(rng);
    c.positions.emplace_back(x + shift_x, y, flat * 2 * std::sin(x / (15 * wavelength)) * std::cos(y / (11 * wavelength)) + n(rng));
  }
  return c;
}

// The reported sigmas against the scatter of estimates over noise realisations (independent
// noise is what the covariance assumes, so here the two should agree within sampling error:
// 20 realisations give the standard deviation to about +-16 %).
TEST(Icp, ReportedSigmaMatchesTheScatterOfEstimates) {
  const Similarity3 err = Similarity3::rigid(Eigen::AngleAxisd(0.5 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {0.7, -0.4, 0.2});
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero(), sigma = Eigen::Vector3d::Zero();
  const int runs = 20;
  for (int k = 0; k < runs; ++k) {
    PointCloud mov = wavy(0, 100 + k, 0.05);
    transform_cloud(err, mov);
    IcpOptions o;
    o.overlap = 1.0;  // all pairs: the covariance's assumption
    o.sample_fraction = 1.0;
    o.reference_ratio = 1.0;
    const IcpResult r = icp(wavy(0, 200 + k, 0.05), mov, o);
    ASSERT_TRUE(r.converged) << r.status;
    const Eigen::Vector3d t = (r.ref_from_mov * err).translation;
    sum += t, sum2 += t.cwiseProduct(t), sigma += r.sigma_translation_m;
  }
  const Eigen::Vector3d mean = sum / runs;
  const Eigen::Vector3d sd = (sum2 / runs - mean.cwiseProduct(mean)).cwiseSqrt();
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(sd(a) / (sigma(a) / runs), 0.5) << "axis " << a;
    EXPECT_LT(sd(a) / (sigma(a) / runs), 2.0) << "axis " << a;
  }
}

// Point-to-point pairs points, not surfaces, so its residuals include the sampling spacing and it
// slides slowly along smooth ground (on the pit it has not converged after 400 iterations, and on
// the wavy surface it stops 0.2 m off, each step a fraction of a millimetre; see
// docs/point_clouds.md). On a surface with features at 5 times the sample spacing it recovers a
// known transform.
TEST(Icp, PointToPointRecoversAKnownTransform) {
  const Similarity3 err = Similarity3::rigid(Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d(0.2, 0.1, 1).normalized()).toRotationMatrix(),
                                             {0.8, -0.5, 0.3});
  PointCloud mov = wavy(0, 7, 0.01, 1.0, 0.2);
  transform_cloud(err, mov);
  IcpOptions o;
  o.metric = IcpMetric::PointToPoint;
  o.sample_fraction = 0.2;
  o.reference_ratio = 5;  // all 30,000 reference points: 0.6 m spacing
  o.max_iterations = 300;
  const IcpResult r = icp(wavy(0, 8, 0.01, 1.0, 0.2), mov, o);
  ASSERT_TRUE(r.converged) << r.status;
  const Similarity3 e = r.ref_from_mov * err;
  EXPECT_LT(Eigen::AngleAxisd(e.rotation).angle() / kDeg, 0.05);
  EXPECT_LT(e.translation.norm(), 0.05);  // a tenth of the sample spacing
}

TEST(Icp, FlatGroundIsDegenerate) {
  const IcpResult r = icp(wavy(0, 1, 0.0, 0.0), wavy(0.5, 2, 0.0, 0.0), {});
  EXPECT_FALSE(r.converged);
  EXPECT_THAT(r.status, ::testing::HasSubstr("degenerate"));
}

TEST(Icp, CloudsThatDoNotOverlapAreNotAligned) {
  const IcpResult far = icp(wavy(0, 1, 0.01), wavy(500, 2, 0.01), {});
  EXPECT_FALSE(far.converged);
  EXPECT_THAT(far.status, ::testing::HasSubstr("no overlap"));
  // Side by side with 10 m in common out of 100 m: trimmed ICP could slide them together to
  // fit the minimum overlap; the final overlap check refuses that.
  const IcpResult side = icp(wavy(0, 1, 0.01), wavy(90, 2, 0.01), {});
  EXPECT_FALSE(side.converged) << side.status;
}

TEST(IcpBadInput, EachErrorNamesTheProblem) {
  PointCloud tiny;
  tiny.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  PITLAB_EXPECT_INPUT_ERROR(icp(wavy(0, 1, 0.01), tiny, {}), "moving cloud has 3 points", "at least 50");
  PointCloud nan = wavy(0, 1, 0.01);
  nan.positions[7].y() = std::nan("");
  PITLAB_EXPECT_INPUT_ERROR(icp(nan, wavy(0, 1, 0.01), {}), "reference cloud", "non-finite", "point 7");
  PointCloud utm = wavy(0, 1, 0.01);
  utm.frame = Frame::utm(35, true);
  PITLAB_EXPECT_INPUT_ERROR(icp(wavy(0, 1, 0.01), utm, {}), "different frames", "UTM");
  IcpOptions o;
  o.max_distance_m = {1.0, 2.0};
  PITLAB_EXPECT_INPUT_ERROR(icp(wavy(0, 1, 0.01), wavy(0, 2, 0.01), o), "max_distance_m must decrease");
  o = {};
  o.overlap = 1.5;
  PITLAB_EXPECT_INPUT_ERROR(icp(wavy(0, 1, 0.01), wavy(0, 2, 0.01), o), "overlap must be in [0, 1]");
}

}  // namespace
}  // namespace pitlab::estimators

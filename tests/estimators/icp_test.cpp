// Rigid ICP against known transforms on analytic surfaces: precision, point-to-point, degenerate
// and non-overlapping cases, bad input. The pit epoch pair is in pit_epochs_test.cpp.
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/estimators/icp.hpp"
#include "random_field.hpp"

namespace pitlab::estimators {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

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

// Correlated errors (issue 26): the moving epoch's surface carries a Gaussian random field of
// exactly spherical covariance (sill (3 cm)^2, range 12 m) plus 1 cm white noise; the reference is
// nearly exact. Over 40 realisations the errors of the six parameters (about the inliers'
// centre) are compared with the stated sigmas. The independent-residual sigmas are several
// times too small (30,000 points but only about (100 / 12)^2 = 70 independent patches of
// error); the correlated covariance must cover at the nominal rate.
TEST(Icp, CorrelatedErrorsAreCoveredByTheCorrelatedCovariance) {
  const Similarity3 err = Similarity3::rigid(Eigen::AngleAxisd(0.3 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {0.3, -0.2, 0.1});
  const int runs = 40;
  int covered = 0, covered_independent = 0;
  Eigen::Matrix<double, 6, 1> sum_z2 = Eigen::Matrix<double, 6, 1>::Zero(), sum_z2_independent = sum_z2;
  for (int k = 0; k < runs; ++k) {
    const Raster field = test::spherical_field(102, 102, 6, 500 + k);  // 1 m cells over [-51, 51]^2
    std::mt19937_64 rng(900 + k);
    std::uniform_real_distribution<double> u(-50, 50);
    std::normal_distribution<double> white(0, 0.01);
    PointCloud mov;
    for (int i = 0; i < 30000; ++i) {
      const double x = u(rng), y = u(rng);
      // Bilinear in the field's cell centres (cell (c, r) centred at (c - 50.5, 50.5 - r)).
      const double fc = x + 50.5, fr = 50.5 - y;
      const int c0 = static_cast<int>(fc), r0 = static_cast<int>(fr);
      const double ax = fc - c0, ay = fr - r0;
      const double g = (1 - ax) * (1 - ay) * field.at(c0, r0) + ax * (1 - ay) * field.at(c0 + 1, r0) + (1 - ax) * ay * field.at(c0, r0 + 1) +
                       ax * ay * field.at(c0 + 1, r0 + 1);
      mov.positions.emplace_back(x, y, 2 * std::sin(x / 15) * std::cos(y / 11) + 0.03 * g + white(rng));
    }
    transform_cloud(err, mov);
    const IcpResult r = icp(wavy(0, 300 + k, 0.002), mov, {});
    ASSERT_TRUE(r.converged) << r.status;
    ASSERT_TRUE(r.correlation.modelled) << k << ": " << r.correlation.note;
    // The estimate's error as a small correction about the centre: rotation vector, and the
    // centre's displacement.
    const Similarity3 e = r.ref_from_mov * err;
    Eigen::Matrix<double, 6, 1> d;
    const Eigen::AngleAxisd aa(e.rotation);
    d.head<3>() = aa.angle() * aa.axis();
    d.tail<3>() = e * r.centre - r.centre;
    const Eigen::Matrix<double, 6, 1> sigma = r.covariance.diagonal().cwiseSqrt(), sigma0 = r.covariance_independent.diagonal().cwiseSqrt();
    for (int a = 0; a < 6; ++a) {
      covered += std::abs(d(a)) <= 1.96 * sigma(a);
      covered_independent += std::abs(d(a)) <= 1.96 * sigma0(a);
      sum_z2(a) += std::pow(d(a) / sigma(a), 2);
      sum_z2_independent(a) += std::pow(d(a) / sigma0(a), 2);
    }
  }
  // Measured: 217 of 240 within 1.96 sigma (90 %), RMS(error / sigma) 0.99-1.18 per parameter;
  // independent sigmas: 32 of 240, RMS 15-18. Bounds: 85 % (the 240 are 40 runs of 6 correlated
  // parameters, so the rate is known to about +-4 points) and RMS in [0.75, 1.4] (40 runs give an
  // RMS to about +-11 %, and the variogram of residuals misses what the fit absorbed: a few
  // per cent low); the independent form must fail both.
  const Eigen::Matrix<double, 6, 1> rms = (sum_z2 / runs).cwiseSqrt(), rms0 = (sum_z2_independent / runs).cwiseSqrt();
  std::printf("covered %d of %d (independent sigmas: %d); RMS(error / sigma) %.2f %.2f %.2f %.2f %.2f %.2f (independent: %.1f to %.1f)\n",
              covered, 6 * runs, covered_independent, rms(0), rms(1), rms(2), rms(3), rms(4), rms(5), rms0.minCoeff(), rms0.maxCoeff());
  EXPECT_GE(covered, 204) << "of " << 6 * runs;
  EXPECT_LE(covered_independent, 96);
  for (int a = 0; a < 6; ++a) {
    EXPECT_GT(rms(a), 0.75) << "parameter " << a;
    EXPECT_LT(rms(a), 1.4) << "parameter " << a;
    EXPECT_GT(rms0(a), 5.0) << "parameter " << a;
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

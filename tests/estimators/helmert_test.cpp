// Helmert estimation against a published worked example (IOGP Guidance Note 7-2, 4.3.3), known
// transforms recovered from noisy pairs, a Monte Carlo check of the reported standard deviations,
// and Baarda data snooping finding a 30 cm GCP blunder.
#include <cmath>
#include <fmt/format.h>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/estimators/helmert.hpp"

namespace pitlab::estimators {
namespace {

constexpr double kArcsec = 206264.80624709636;

// IOGP Geomatics Guidance Note 7-2, section 4.3.3, WGS 72 -> WGS 84 by the position vector method
// (EPSG 1033): tZ = +4.5 m, rZ = +0.554", dS = +0.219 ppm; (3657660.66, 255768.55, 5201382.11) ->
// (3657660.78, 255778.43, 5201387.75), published to the centimetre. The coordinate frame method
// (EPSG 1032) gives the same result with the rotation's sign reversed.
TEST(Helmert, IogpWorkedExampleBothConventions) {
  const Eigen::Vector3d src(3657660.66, 255768.55, 5201382.11), expected(3657660.78, 255778.43, 5201387.75);
  HelmertParameters pv{{0, 0, 4.5}, {0, 0, 0.554}, 0.219, RotationConvention::PositionVector};
  // Input and output are rounded to the centimetre: agreement to 1 cm.
  EXPECT_LT((apply_small_angle(pv, src) - expected).cwiseAbs().maxCoeff(), 0.01);
  HelmertParameters cf{{0, 0, 4.5}, {0, 0, -0.554}, 0.219, RotationConvention::CoordinateFrame};
  EXPECT_LT((apply_small_angle(cf, src) - expected).cwiseAbs().maxCoeff(), 0.01);
  // The exact rotation differs from the small-angle one by O(angle^2): sub-millimetre here.
  EXPECT_LT((similarity_of(pv) * src - apply_small_angle(pv, src)).norm(), 1e-3);
  // Round trip through the parameters in both conventions.
  for (const auto c : {RotationConvention::PositionVector, RotationConvention::CoordinateFrame}) {
    const HelmertParameters p = parameters_of(similarity_of(pv), c);
    EXPECT_NEAR(p.rotation_arcsec.z(), c == RotationConvention::PositionVector ? 0.554 : -0.554, 1e-9);
    EXPECT_NEAR(p.scale_ppm, 0.219, 1e-6);
  }
  EXPECT_STREQ(to_string(RotationConvention::CoordinateFrame), "coordinate frame (EPSG 1032)");
}

// A model (SfM) frame to ENU: 10 GCPs over 400 m x 300 m x 30 m, model coordinates with 1 cm noise,
// surveyed coordinates with RTK noise (2.5 cm plan, 5 cm vertical).
Similarity3 truth_transform() {
  HelmertParameters p{{125.3, -48.2, 12.7}, {120.0, -75.0, 3600.0}, 2500.0, RotationConvention::PositionVector};
  return similarity_of(p);
}

std::vector<Eigen::Vector3d> gcp_positions(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> ux(-200, 200), uy(-150, 150), uz(-15, 15);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) out.push_back(test::draws(ux, uy, uz, rng));
  return out;
}

std::vector<PointPair> noisy_pairs(std::mt19937_64& rng, const Similarity3& t, const std::vector<Eigen::Vector3d>& enu) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<PointPair> out;
  const Similarity3 inv = t.inverse();
  for (std::size_t i = 0; i < enu.size(); ++i) {
    PointPair p;
    p.id = fmt::format("G{}", i + 1);
    p.src_sigma = Eigen::Vector3d::Constant(0.01);
    p.dst_sigma = Eigen::Vector3d(0.025, 0.025, 0.05);
    p.src = inv * enu[i] + 0.01 * test::draws(g, g, g, rng) / t.scale;
    p.dst = enu[i] + test::draws(g, g, g, rng).cwiseProduct(Eigen::Vector3d(0.025, 0.025, 0.05));
    out.push_back(p);
  }
  return out;
}

std::vector<PointPair> noisy_pairs(std::mt19937_64& rng, const Similarity3& t, int n) {
  return noisy_pairs(rng, t, gcp_positions(rng, n));
}

TEST(Helmert, RecoversAKnownTransformAndItsUncertainty) {
  const Similarity3 truth = truth_transform();
  const HelmertParameters tp = parameters_of(truth, RotationConvention::PositionVector);
  std::mt19937_64 rng(7);
  // Monte Carlo: 1000 trials of the same geometry with fresh noise; the empirical spread of each
  // parameter must match the reported standard deviation within 10 % (1000 trials: 2.2 % standard
  // error of a standard deviation).
  const std::vector<Eigen::Vector3d> positions = gcp_positions(rng, 10);
  constexpr int kTrials = 1000;
  Eigen::Matrix<double, 7, 1> sum = Eigen::Matrix<double, 7, 1>::Zero(), sum2 = sum, reported = sum;
  double sigma0 = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const std::vector<PointPair> fresh = noisy_pairs(rng, truth, positions);
    const HelmertResult r = estimate_helmert(fresh);
    Eigen::Matrix<double, 7, 1> x;
    x << r.parameters.translation_m, r.parameters.rotation_arcsec, r.parameters.scale_ppm;
    sum += x, sum2 += x.cwiseAbs2(), reported += r.sigmas, sigma0 += r.sigma0_squared;
    if (trial == 0) {
      Eigen::Matrix<double, 7, 1> t0;
      t0 << tp.translation_m, tp.rotation_arcsec, tp.scale_ppm;
      for (int k = 0; k < 7; ++k) EXPECT_NEAR(x(k), t0(k), 4 * r.sigmas(k)) << "parameter " << k;
      EXPECT_EQ(r.redundancy, 30 - 7);
    }
  }
  const Eigen::Matrix<double, 7, 1> mean = sum / kTrials;
  const Eigen::Matrix<double, 7, 1> spread = (sum2 / kTrials - mean.cwiseAbs2()).cwiseSqrt();
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(spread(k) / (reported(k) / kTrials), 1.0, 0.10) << "parameter " << k;
  EXPECT_NEAR(sigma0 / kTrials, 1.0, 0.05);  // the variance factor averages to 1 when the sigmas are right
}

TEST(Helmert, ReducedModelsRecoverTheirTransforms) {
  std::mt19937_64 rng(3);
  Similarity3 yaw{1.0, Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {10, -5, 2}};
  HelmertOptions o;
  o.model = HelmertModel::ShiftYaw4;
  const HelmertResult r = estimate_helmert(noisy_pairs(rng, yaw, 8), o);
  // A 17-degree turn is no small angle: compare rotations, not the small-angle parameter.
  EXPECT_LT((r.dst_from_src.rotation - yaw.rotation).norm(), 1e-3);
  EXPECT_LT((r.dst_from_src.translation - yaw.translation).norm(), 0.1);
  EXPECT_EQ(r.sigmas(6), 0.0);  // scale fixed
  EXPECT_EQ(r.dst_from_src.scale, 1.0);
  o.model = HelmertModel::Shift3;
  const HelmertResult s = estimate_helmert(noisy_pairs(rng, Similarity3{1.0, Eigen::Matrix3d::Identity(), {3, 4, 5}}, 8), o);
  EXPECT_LT((s.dst_from_src.translation - Eigen::Vector3d(3, 4, 5)).norm(), 0.06);
  EXPECT_EQ(s.redundancy, 24 - 3);
}

TEST(Helmert, DataSnoopingFindsA30cmBlunder) {
  const Similarity3 truth = truth_transform();
  for (int seed = 1; seed <= 20; ++seed) {
    std::mt19937_64 rng(seed);
    std::vector<PointPair> pairs = noisy_pairs(rng, truth, 10);
    pairs[4].dst += Eigen::Vector3d(0.3 / std::sqrt(2.0), 0.3 / std::sqrt(2.0), 0.0);  // G5 surveyed 30 cm off
    const SnoopingResult s = snoop_blunders(pairs);
    ASSERT_FALSE(s.rejected.empty()) << "seed " << seed;
    EXPECT_EQ(s.rejected.front(), "G5") << "seed " << seed;
    EXPECT_EQ(s.estimate.residuals.size(), 10u - s.rejected.size());
  }
}

TEST(HelmertBadInput, TooFewCollinearAndBadSigmas) {
  std::mt19937_64 rng(1);
  std::vector<PointPair> pairs = noisy_pairs(rng, truth_transform(), 3);
  PITLAB_EXPECT_INPUT_ERROR(estimate_helmert({pairs[0], pairs[1]}), "at least 3 point pairs, got 2");
  std::vector<PointPair> line;
  for (int i = 0; i < 5; ++i) line.push_back({fmt::format("L{}", i), {10.0 * i, 5.0 * i, 1.0 * i}, {10.0 * i, 5.0 * i, 1.0 * i}, Eigen::Vector3d::Zero(), {0.01, 0.01, 0.01}});
  PITLAB_EXPECT_INPUT_ERROR(estimate_helmert(line), "collinear", "condition number");
  pairs[1].dst_sigma.z() = 0.0;
  PITLAB_EXPECT_INPUT_ERROR(estimate_helmert(pairs), "G2", "sigmas must be > 0");
}

// Conditioning (issue 28). Five control points along a 100 m line (x = -50..50 m), offset from it
// by d times (1, -1, 0, -1, 1) in y and (1, -2, 0, 2, -1) in z (centred, no cross moments): the
// rotation about the line (rx) rests on the offsets alone. On the dimensionless scale of
// HelmertResult::condition_number the normal matrix is diagonal, 5 for the translations and the
// scale, 14 d^2 / spread^2 for rx (spread^2 = 1250 m^2 + 2.8 d^2, the points' mean square
// distance from their centroid): a condition number of 5 spread^2 / (14 d^2). d = 0.1 mm gives
// 4.46e10 (refused, above 1e10), d = 5 cm 1.79e5 (a warning naming rx), d = 5 m 18.9 (none).
std::vector<PointPair> line_pairs(double d, std::mt19937_64& rng) {
  const double py[] = {1, -1, 0, -1, 1}, pz[] = {1, -2, 0, 2, -1};
  std::normal_distribution<double> g(0.0, 0.01);
  std::vector<PointPair> out;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d x(-50.0 + 25.0 * i, d * py[i], d * pz[i]);
    out.push_back({fmt::format("L{}", i), x, x + test::draws(g, g, g, rng), Eigen::Vector3d::Zero(),
                   Eigen::Vector3d::Constant(0.01)});
  }
  return out;
}

TEST(HelmertConditioning, RefusesOrWarnsByTheDocumentedThresholds) {
  std::mt19937_64 rng(5);
  PITLAB_EXPECT_INPUT_ERROR(estimate_helmert(line_pairs(1e-4, rng)), "collinear", "condition number 4.46e+10");
  const HelmertResult weak = estimate_helmert(line_pairs(0.05, rng));
  EXPECT_NEAR(weak.condition_number / 1.7857e5, 1.0, 0.01);
  EXPECT_GT(std::abs(weak.weakest_direction(3)), 0.99);  // rx: the rotation about the line
  const std::string w = helmert_geometry_warning(weak);
  EXPECT_NE(w.find("condition number 1.79e+05"), std::string::npos) << w;
  EXPECT_NE(w.find("combination rx "), std::string::npos) << w;
  EXPECT_EQ(w.find("ry "), std::string::npos) << w;  // only rx dominates
  EXPECT_EQ(w.find("rz "), std::string::npos) << w;
  const HelmertResult fine = estimate_helmert(line_pairs(5.0, rng));
  EXPECT_NEAR(fine.condition_number / 18.86, 1.0, 0.01);
  EXPECT_EQ(helmert_geometry_warning(fine), "");
  EXPECT_EQ(helmert_geometry_warning(estimate_helmert(noisy_pairs(rng, truth_transform(), 10))), "");
}

// The global test: the truth holds a 2,500 ppm scale (50 cm over 200 m) and tilts that a
// 4-parameter model cannot take, against 2.5-5 cm sigmas: sigma0^2 of 63, far above the 95 % bound of
// chi-square(26) / 26 = 1.49; the 7-parameter fit of the same pairs passes (its sigma0^2 averages 1,
// RecoversAKnownTransformAndItsUncertainty).
TEST(HelmertConditioning, GlobalTestFlagsAModelWithoutItsScale) {
  std::mt19937_64 rng(9);
  const std::vector<PointPair> pairs = noisy_pairs(rng, truth_transform(), 10);
  HelmertOptions o;
  o.model = HelmertModel::ShiftYaw4;
  const HelmertResult four = estimate_helmert(pairs, o);
  EXPECT_NEAR(four.sigma0_squared_bound95, 38.885 / 26.0, 1e-3);  // chi-square table, 26 degrees of freedom
  EXPECT_GT(four.sigma0_squared, 20.0);
  EXPECT_NE(helmert_model_warning(four).find("does not fit"), std::string::npos);
  const HelmertResult seven = estimate_helmert(pairs);
  EXPECT_LT(seven.sigma0_squared, seven.sigma0_squared_bound95);
  EXPECT_EQ(helmert_model_warning(seven), "");
}

}  // namespace
}  // namespace pitlab::estimators

// Bundle adjustment on synthetic geometry: 10 nadir cameras in two lines at 50 m over 400 points of
// pit-like relief, 0.5 px pixel noise, initial poses perturbed by 0.5 m and 0.5 degrees and points
// by 1 m. Two true poses fix the gauge, but a short base lets scale and tilt drift along the strip,
// so the recovered camera centres are compared with the truth after a 7-parameter similarity
// (estimators/helmert.hpp): what remains is the block's shape error, a few centimetres for
// 0.5 px at 50 m (0.5 x 50 / 800 = 3 cm per ray), against the 0.5 m of the start.
#include <cstdio>
#include <random>

#include "../core/test_util.hpp"
#include "synthetic_block.hpp"
#include "pitlab/estimators/bundle.hpp"
#include "pitlab/estimators/helmert.hpp"

namespace pitlab::estimators {
namespace {

struct Scene {
  BundleProblem truth, start;
};

Scene make_scene(double outlier_share, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.5), jitter(0.0, 1.0);
  std::uniform_real_distribution<double> ux(-20, 30), uy(-20, 25), uz(-10, 10), upx(0, 640), u01(0, 1);
  Scene s;
  Camera& c = s.truth.camera;
  c = test::pinhole(640, 480, 800);
  s.truth.poses = test::nadir_lines(2, 5, 8.0, 12.0, 50.0);
  for (int i = 0; i < 400; ++i) s.truth.points.push_back(test::draws(ux, uy, uz, rng));
  for (int pt = 0; pt < 400; ++pt)
    for (int im = 0; im < 10; ++im) {
      const auto px = c.project(s.truth.poses[static_cast<std::size_t>(im)].cam_from_world_point(s.truth.points[static_cast<std::size_t>(pt)]));
      if (!px || !c.in_image(*px)) continue;
      Eigen::Vector2d m = *px + test::draws(noise, noise, rng);
      if (u01(rng) < outlier_share) m = {upx(rng), upx(rng) * 0.75};
      s.truth.observations.push_back({im, pt, m});
    }
  s.start = s.truth;
  for (std::size_t i = 2; i < s.start.poses.size(); ++i) {
    s.start.poses[i].centre += 0.5 * test::draws(jitter, jitter, jitter, rng).normalized();
    s.start.poses[i].world_from_cam =
        s.start.poses[i].world_from_cam * Eigen::AngleAxisd(0.5 * 3.14159265 / 180, test::draws(jitter, jitter, jitter, rng).normalized()).toRotationMatrix();
  }
  for (auto& p : s.start.points) p += test::draws(jitter, jitter, jitter, rng).normalized();
  return s;
}

// RMSE of the camera centres after the best similarity onto the true ones.
double aligned_centre_rmse(const Scene& s, const BundleProblem& result) {
  std::vector<PointPair> pairs;
  for (std::size_t i = 0; i < result.poses.size(); ++i)
    pairs.push_back({std::to_string(i), result.poses[i].centre, s.truth.poses[i].centre, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(1.0)});
  const HelmertResult h = estimate_helmert(pairs);
  double sum = 0.0;
  for (const auto& r : h.residuals) sum += r.residual_m.squaredNorm();
  return std::sqrt(sum / static_cast<double>(pairs.size()));
}

void expect_recovered(const Scene& s, const BundleProblem& result, double centre_tol_m) {
  EXPECT_LT(aligned_centre_rmse(s, result), centre_tol_m);
}

TEST(Bundle, RecoversPosesAndPointsFromNoisyObservations) {
  const Scene s = make_scene(0.0, 1);
  BundleProblem p = s.start;
  BundleOptions o;
  o.fixed_images = {0, 1};  // two true poses fix the frame and the scale
  o.loss = RobustLoss::None;  // pure Gaussian noise: least squares, whose residual RMSE is known
  const BundleReport r = bundle_adjust(p, o);
  EXPECT_GT(r.initial_rmse_px, 5.0);
  // A converged adjustment leaves the noise (0.5 px per axis: 0.707 px per observation) less the
  // share the parameters absorb: 0.707 sqrt(1 - parameters / (2 observations)), within 5 %.
  const double parameters = 8 * 6 + 400 * 3, obs = static_cast<double>(p.observations.size());
  EXPECT_NEAR(r.final_rmse_px / (std::sqrt(0.5) * std::sqrt(1 - parameters / (2 * obs))), 1.0, 0.05);
  expect_recovered(s, p, 0.05);
  EXPECT_GT(aligned_centre_rmse(s, s.start), 0.2);  // the start was far off
}

TEST(Bundle, CauchyLossSurvivesTwentyPercentOutliers) {
  const Scene s = make_scene(0.2, 2);
  BundleProblem robust = s.start, plain = s.start;
  BundleOptions o;
  o.fixed_images = {0, 1};
  bundle_adjust(robust, o);
  expect_recovered(s, robust, 0.1);
  o.loss = RobustLoss::None;
  bundle_adjust(plain, o);
  EXPECT_GT(aligned_centre_rmse(s, plain), 2 * aligned_centre_rmse(s, robust)) << "without a robust loss the outliers pull the poses";
}

// The 7-parameter gauge of a free network (BundleOptions::scale_image): the second pose of the
// pair that fixes the gauge starts 0.3 deg and 30 cm off, as a two-view relative pose may. Held
// whole, its error stays and bends the block; with only one translation coordinate held (the
// scale), it is adjusted with the rest and the block's shape comes out as good as from true gauge
// poses (< 5 cm, the first test's bound), at least twice better than with the locked pose.
TEST(Bundle, SevenParameterGaugeFreesTheSecondPoseOfThePair) {
  Scene s = make_scene(0.0, 5);
  Pose& second = s.start.poses[1];
  second.centre += Eigen::Vector3d(0.0, 0.2, 0.2);
  second.world_from_cam = second.world_from_cam * Eigen::AngleAxisd(0.3 * 3.14159265 / 180, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  BundleProblem locked = s.start, gauge = s.start;
  BundleOptions o;
  o.loss = RobustLoss::None;
  o.fixed_images = {0, 1};
  bundle_adjust(locked, o);
  o.fixed_images = {0};
  o.scale_image = 1;
  bundle_adjust(gauge, o);
  EXPECT_LT(aligned_centre_rmse(s, gauge), 0.05);
  EXPECT_GT(aligned_centre_rmse(s, locked), 2 * aligned_centre_rmse(s, gauge));
  // The held coordinate: the largest of the second camera's translation (camera from world).
  const Eigen::Vector3d t0 = -second.world_from_cam.transpose() * second.centre;
  const Eigen::Vector3d t1 = -gauge.poses[1].world_from_cam.transpose() * gauge.poses[1].centre;
  int largest = 0;
  t0.cwiseAbs().maxCoeff(&largest);
  EXPECT_NEAR(t1[largest], t0[largest], 1e-9);
  EXPECT_GT((t1 - t0).norm(), 0.01) << "the rest of the second pose is adjusted";
}

// GNSS-assisted adjustment: no pose is held; centre priors with 3 cm noise fix the frame, so the
// centres come out in the world frame itself (no similarity): each is the weighted mean of its
// prior and the bundle's shape (good to about 3 cm here, see above), so their 3D error must be
// below that of the priors themselves (3 sqrt(3) = 5.2 cm expected; measured 3.3 cm after, 4.9 cm
// before), and the datum from 9 good priors is good to 3 / sqrt(9) = 1 cm per axis. One prior 5 m off (a GNSS blunder) is down-weighted by the robust loss:
// its image stays within 20 cm of the truth instead of following the prior.
TEST(Bundle, CentrePriorsFixTheFrameAndSurviveABlunder) {
  const Scene s = make_scene(0.0, 4);
  BundleProblem p = s.start;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gnss(0.0, 0.03);
  for (int i = 0; i < 10; ++i)
    p.centre_priors.push_back({i, s.truth.poses[static_cast<std::size_t>(i)].centre + test::draws(gnss, gnss, gnss, rng),
                               Eigen::Vector3d::Constant(0.03)});
  p.centre_priors[6].centre.x() += 5.0;
  for (auto& pose : p.poses) pose.centre += Eigen::Vector3d(0.3, -0.2, 0.4);  // no pose starts at its truth
  BundleOptions o;
  o.fixed_images = {};
  bundle_adjust(p, o);
  double sum = 0.0, prior_sum = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < 10; ++i)
    if (i != 6) {
      sum += (p.poses[i].centre - s.truth.poses[i].centre).squaredNorm();
      prior_sum += (p.centre_priors[i].centre - s.truth.poses[i].centre).squaredNorm();
      mean += (p.poses[i].centre - s.truth.poses[i].centre) / 9;
    }
  EXPECT_LT(std::sqrt(sum / 9), std::sqrt(prior_sum / 9));
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 0.03);  // 3 sigma of the datum
  EXPECT_LT((p.poses[6].centre - s.truth.poses[6].centre).norm(), 0.2);
  p.centre_priors[0].sigma_m.z() = 0.0;
  EXPECT_THROW(bundle_adjust(p, o), std::invalid_argument);
}

// The datum's covariance needs a held gauge: a free network (no prior, no pose held) has none to
// state; with 10 GNSS centres at 3 cm it is positive definite and the a-posteriori image sigma is
// the 0.5 px the observations were drawn with. (Whether the covariance is the scatter of the datum
// is Georef.GcpBundleStatesItsDatumSigmaAsTheSurveysScatter's Monte Carlo.)
TEST(Bundle, DatumCovarianceNeedsAHeldGauge) {
  const Scene s = make_scene(0.0, 6);
  BundleProblem p = s.start;
  BundleOptions o;
  o.fixed_images = {};
  EXPECT_FALSE(datum_covariance(p, o, p.points.size())) << "a free gauge has no datum covariance";
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gnss(0.0, 0.03);
  for (int i = 0; i < 10; ++i)
    p.centre_priors.push_back({i, s.truth.poses[static_cast<std::size_t>(i)].centre + test::draws(gnss, gnss, gnss, rng),
                               Eigen::Vector3d::Constant(0.03)});
  bundle_adjust(p, o);
  o.image_sigma_px = 0.5;
  bundle_adjust(p, o);
  const auto d = datum_covariance(p, o, p.points.size());
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->image_sigma_px, 0.5, 0.05);
  const Eigen::LLT<Eigen::Matrix<double, 7, 7>> llt(d->covariance);
  EXPECT_EQ(llt.info(), Eigen::Success);
  EXPECT_GT(d->points, 300) << "the points seen in 2 or more images";
}

TEST(Bundle, RejectsObservationsOfMissingImagesOrPoints) {
  BundleProblem p = make_scene(0.0, 3).truth;
  p.observations.push_back({10, 0, {1, 1}});
  EXPECT_THROW(bundle_adjust(p), std::invalid_argument);
}

}  // namespace
}  // namespace pitlab::estimators

// M3C2 against analytic truth (parallel noisy planes: distance, LoD and the significance flag's
// false-positive rate), against a brute-force reference written here straight from Lague et al.
// 2013's definition (no k-d tree, no cylinder slicing: every point tested against every core
// point), and the external test of seed 002 (Eq. 5-6) against a published F table value.
#include <Eigen/Eigenvalues>
#include <boost/math/distributions/students_t.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/estimators/m3c2.hpp"

namespace pitlab::estimators {
namespace {

// Points uniformly over [0, size]^2 on z = f(x, y) + offset, with isotropic Gaussian noise.
template <class F>
PointCloud noisy_surface(F f, double size, double density, double sigma, std::uint64_t seed, double offset = 0.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, size);
  std::normal_distribution<double> noise(0.0, sigma);
  PointCloud c;
  const auto n = static_cast<std::size_t>(density * size * size);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng);
    c.positions.push_back(Eigen::Vector3d(x, y, f(x, y) + offset) + test::draws(noise, noise, noise, rng));
  }
  return c;
}

std::vector<Eigen::Vector3d> grid_cores(double from, double to, double step) {
  std::vector<Eigen::Vector3d> core;
  for (double x = from; x <= to; x += step)
    for (double y = from; y <= to; y += step) core.emplace_back(x, y, 0.0);
  return core;
}

// Lague et al. 2013 by the letter, in the slowest obvious way.
M3C2Point brute_force(const PointCloud& ref, const PointCloud& cmp, const Eigen::Vector3d& core, const M3C2Options& o) {
  M3C2Point r;
  double best = std::numeric_limits<double>::infinity();
  for (double D : o.normal_scales_m) {
    std::vector<Eigen::Vector3d> nb;
    for (const auto& p : ref.positions)
      if ((p - core).norm() < D / 2) nb.push_back(p);
    if (nb.size() < static_cast<std::size_t>(o.min_normal_points)) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : nb) mean += p;
    mean /= static_cast<double>(nb.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : nb) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const double variation = es.eigenvalues()(0) / es.eigenvalues().sum();
    if (variation < best) best = variation, r.normal = es.eigenvectors().col(0), r.normal_scale_m = D;
  }
  if (!r.normal.allFinite()) return r;
  if (r.normal.z() < 0) r.normal = -r.normal;
  auto along = [&](const PointCloud& c) {
    std::vector<double> t;
    for (const auto& p : c.positions) {
      const double a = (p - core).dot(r.normal);
      const double radial = ((p - core) - a * r.normal).norm();
      if (std::abs(a) <= o.max_depth_m && radial <= o.projection_scale_m / 2) t.push_back(a);
    }
    return t;
  };
  std::vector<double> t1 = along(ref), t2 = along(cmp);
  r.n1 = static_cast<std::uint32_t>(t1.size());
  r.n2 = static_cast<std::uint32_t>(t2.size());
  if (t1.size() < 5 || t2.size() < 5) {
    r.status = t1.size() < 5 ? M3C2Status::FewReference : M3C2Status::FewCompared;
    return r;
  }
  auto stats = [&](std::vector<double>& t, double& central, double& sigma) {
    const double n = static_cast<double>(t.size());
    if (o.central == CentralValue::Mean) {
      double s = 0;
      for (double v : t) s += v;
      central = s / n;
      double ss = 0;
      for (double v : t) ss += (v - central) * (v - central);
      sigma = std::sqrt(ss / (n - 1));
    } else {
      std::sort(t.begin(), t.end());
      auto q = [&](double p) {
        const double h = p * (n - 1);
        const auto lo = static_cast<std::size_t>(h);
        return lo + 1 < t.size() ? t[lo] + (h - static_cast<double>(lo)) * (t[lo + 1] - t[lo]) : t[lo];
      };
      central = q(0.5);
      sigma = (q(0.75) - q(0.25)) / 1.349;
    }
  };
  double c1 = 0, c2 = 0;
  stats(t1, c1, r.sigma1_m);
  stats(t2, c2, r.sigma2_m);
  r.status = M3C2Status::Ok;
  r.distance_m = c2 - c1;
  // Student's t at Welch-Satterthwaite's degrees of freedom (the default LoD quantile), or 1.96.
  const double v1 = r.sigma1_m * r.sigma1_m / r.n1, v2 = r.sigma2_m * r.sigma2_m / r.n2;
  const double nu = (v1 + v2) * (v1 + v2) / (v1 * v1 / (r.n1 - 1) + v2 * v2 / (r.n2 - 1));
  const double q = o.lod_quantile == LodQuantile::Normal ? 1.96 : boost::math::quantile(boost::math::students_t(nu), 0.975);
  r.lod95_m = q * (std::sqrt(v1 + v2) + o.registration_error_m);
  return r;
}

// A bumpy surface and a compared epoch that is raised and tilted, so that distances vary.
double bumps(double x, double y) { return 0.4 * std::sin(0.7 * x) * std::cos(0.5 * y) + 0.05 * x; }

void expect_agreement(const M3C2Options& o, const Eigen::Vector3d& shift, double density = 40.0) {
  PointCloud ref = noisy_surface(bumps, 12.0, density, 0.02, 1);
  PointCloud cmp = noisy_surface([](double x, double y) { return bumps(x, y) + 0.02 * y; }, 12.0, density, 0.02, 2, 0.15);
  std::vector<Eigen::Vector3d> core = core_points(ref, CoreLayout::Subsample, 0.9);
  ASSERT_GT(core.size(), 150u);
  core.emplace_back(30, 30, 0);  // far outside: no normal
  const auto fast = m3c2(ref, cmp, core, o);
  std::size_t ok = 0;
  for (std::size_t i = 0; i < core.size(); ++i) {
    const M3C2Point slow = brute_force(ref, cmp, core[i], o);
    ASSERT_EQ(fast[i].status, slow.status) << "core point " << i;
    if (slow.status == M3C2Status::NoNormal) continue;
    EXPECT_EQ(fast[i].n1, slow.n1) << i;
    EXPECT_EQ(fast[i].n2, slow.n2) << i;
    EXPECT_NEAR((fast[i].normal - slow.normal).norm(), 0.0, 1e-9) << i;
    EXPECT_EQ(fast[i].normal_scale_m, slow.normal_scale_m) << i;
    if (slow.status != M3C2Status::Ok) continue;
    ++ok;
    EXPECT_NEAR(fast[i].distance_m, slow.distance_m, 1e-9) << i;
    EXPECT_NEAR(fast[i].lod95_m, slow.lod95_m, 1e-9) << i;
    EXPECT_NEAR(fast[i].sigma1_m, slow.sigma1_m, 1e-9) << i;
    EXPECT_NEAR(fast[i].sigma2_m, slow.sigma2_m, 1e-9) << i;
  }
  EXPECT_GT(ok, core.size() * 8 / 10);

  // The same clouds at UTM-sized coordinates (the points themselves then carry ~1e-9 m rounding).
  for (auto* c : {&ref, &cmp})
    for (auto& p : c->positions) p += shift;
  for (auto& p : core) p += shift;
  const auto far = m3c2(ref, cmp, core, o);
  for (std::size_t i = 0; i < core.size(); ++i)
    if (fast[i].status == M3C2Status::Ok) {
      ASSERT_EQ(far[i].status, M3C2Status::Ok) << i;
      EXPECT_NEAR(far[i].distance_m, fast[i].distance_m, 1e-6) << i;
    }
}

TEST(M3C2, AgreesWithABruteForceReferenceOnEveryCorePoint) {
  M3C2Options o;
  o.normal_scales_m = {1.2};
  o.projection_scale_m = 0.8;
  o.max_depth_m = 1.5;  // several cylinder slices per side (half length / radius = 3.75)
  o.registration_error_m = 0.004;
  expect_agreement(o, {500000.0, 4300000.0, 300.0});
}

// Dense enough (~150 points per cylinder) for the cylinder search's shorter slices.
TEST(M3C2, DenseCloudsAgreeWithTheBruteForceReference) {
  M3C2Options o;
  o.normal_scales_m = {1.0};
  o.projection_scale_m = 0.8;
  o.max_depth_m = 1.0;
  expect_agreement(o, {500000.0, 4300000.0, 300.0}, 300.0);
}

TEST(M3C2, MultiScaleAndMedianAgreeWithTheBruteForceReference) {
  M3C2Options o;
  o.normal_scales_m = {0.6, 1.2, 2.4};
  o.projection_scale_m = 1.0;
  o.max_depth_m = 0.4;  // shorter than the radius: one slice
  o.central = CentralValue::Median;
  expect_agreement(o, {-600000.0, 5200000.0, 0.0});
}

// Two parallel planes 5 cm apart with 1 cm noise per axis. Per core point the mean position along
// the normal of n points has standard deviation sigma / sqrt(n), so the distance is 0.05 m with
// sd sqrt(sigma^2 / n1 + sigma^2 / n2), and LoD95 should be 1.96 times that.
TEST(M3C2, ParallelPlanesGiveTheOffsetAndTheAnalyticLevelOfDetection) {
  const double sigma = 0.01, offset = 0.05;
  const auto flat = [](double, double) { return 0.0; };
  const PointCloud ref = noisy_surface(flat, 40.0, 200.0, sigma, 3), cmp = noisy_surface(flat, 40.0, 200.0, sigma, 4, offset);
  M3C2Options o;
  o.normal_scales_m = {1.0};
  o.projection_scale_m = 1.0;
  o.max_depth_m = 0.5;
  const auto core = grid_cores(2.0, 38.0, 1.5);  // 1.5 m apart: no cylinder shares points
  const auto r = m3c2(ref, cmp, core, o);
  double sum = 0, lod_ratio_sum = 0;
  std::size_t covered = 0;
  for (const auto& p : r) {
    ASSERT_EQ(p.status, M3C2Status::Ok);
    sum += p.distance_m;
    const double analytic = 1.96 * std::sqrt(sigma * sigma / p.n1 + sigma * sigma / p.n2);
    lod_ratio_sum += p.lod95_m / analytic;
    covered += std::abs(p.distance_m - offset) <= p.lod95_m;
    EXPECT_TRUE(p.significant);  // 5 cm against a LoD of ~2 mm
    EXPECT_NEAR(p.normal.z(), 1.0, 1e-3);
    EXPECT_NEAR(p.c_ratio, 0.0, 0.05);  // vertical change on flat ground
  }
  const double n = static_cast<double>(r.size());
  // Mean of 625 distances of sd ~1 mm: within 0.2 mm (> 5 standard errors).
  EXPECT_NEAR(sum / n, offset, 2e-4);
  // Sample sigmas of ~150 points scatter by ~6 % each; their mean ratio to the truth within 3 %.
  EXPECT_NEAR(lod_ratio_sum / n, 1.0, 0.03);
  // LoD95 is a 95 % interval for the distance: coverage 95 % +- 3 binomial sd (0.9 % each).
  EXPECT_NEAR(static_cast<double>(covered) / n, 0.95, 0.027);
  std::cout << "mean distance " << sum / n << " m, LoD / analytic " << lod_ratio_sum / n << ", coverage " << covered / n << "\n";
}

// Few points per cylinder (about 7 at 8 points / m^2 in a 1 m cylinder, 1 cm noise, two planes
// 5 cm apart): a spread estimated from 7 points makes 1.96 too small (the sample sigma's own
// scatter), so Lague et al.'s LoD95 (LodQuantile::Normal) holds the known offset less often than
// 95 %, and the default, Student's t at Welch-Satterthwaite's degrees of freedom, about 95 % of
// the time (LoD95 and LoD95_EP alike: no registration error here). Tolerances: about 1,400 disjoint cylinders with 5 points or more, binomial sd
// 0.6 %; 2.3 sd.
TEST(M3C2, FewPointsPerCylinderNeedStudentsT) {
  const double sigma = 0.01, offset = 0.05;
  const auto flat = [](double, double) { return 0.0; };
  const PointCloud ref = noisy_surface(flat, 60.0, 8.0, sigma, 13), cmp = noisy_surface(flat, 60.0, 8.0, sigma, 14, offset);
  M3C2Options o;
  o.normal_scales_m = {3.0};
  o.projection_scale_m = 1.0;
  o.max_depth_m = 0.5;
  o.registration = RegistrationCovariance{};  // zero: LoD95_EP is LoD95
  const auto core = grid_cores(1.0, 59.0, 1.2);
  M3C2Options normal = o;
  normal.lod_quantile = LodQuantile::Normal;
  const auto rl = m3c2(ref, cmp, core, normal), rw = m3c2(ref, cmp, core, o);
  std::size_t n = 0, in_lague = 0, in_ep = 0, points = 0;
  for (std::size_t i = 0; i < rw.size(); ++i) {
    const M3C2Point &p = rw[i], &l = rl[i];
    if (p.status != M3C2Status::Ok) continue;
    ++n, points += p.n1 + p.n2;
    in_lague += std::abs(l.distance_m - offset) <= l.lod95_m;
    in_ep += std::abs(p.distance_m - offset) <= p.lod95_ep_m;
    EXPECT_NEAR(p.lod95_ep_m, p.lod95_m, 1e-12);
    EXPECT_GT(p.lod95_m, l.lod95_m);
    EXPECT_NEAR(l.lod95_ep_m, l.lod95_m, 1e-12);
  }
  ASSERT_GT(n, 1200u);  // cylinders with fewer than 5 points are skipped (min_cylinder_points)
  const double lague = static_cast<double>(in_lague) / static_cast<double>(n), ep = static_cast<double>(in_ep) / static_cast<double>(n);
  EXPECT_LT(lague, 0.935);
  EXPECT_NEAR(ep, 0.95, 0.014);
  std::printf("%.1f points per cylinder and epoch: LoD95 with 1.96 covers %.3f, with Welch's t %.3f of %zu\n",
              static_cast<double>(points) / (2.0 * static_cast<double>(n)), lague, ep, n);
}

// No change: the internal test should flag about alpha = 5 % of independent core points; the
// external test, whose sigmas are the georeferencing's (cm), almost none.
TEST(M3C2, NoChangeFlagsAboutAlphaOfTheCorePoints) {
  const double sigma = 0.01;
  const auto flat = [](double x, double y) { return 0.1 * x - 0.05 * y; };
  const PointCloud ref = noisy_surface(flat, 60.0, 100.0, sigma, 5), cmp = noisy_surface(flat, 60.0, 100.0, sigma, 6);
  M3C2Options o;
  o.normal_scales_m = {2.0};  // wider than d: a normal fitted to the cylinder's own points shrinks sigma1 (rate 5.35 % at D = d over 14,400 points)
  o.projection_scale_m = 1.0;
  o.max_depth_m = 0.5;
  ExternalAccuracy ext;
  ext.reference = {0.02, 0.02, 0.03, 5};
  ext.compared = {0.02, 0.025, 0.035, 5};
  auto core = grid_cores(1.0, 59.0, 1.2);  // 2401 core points, disjoint cylinders
  for (auto& c : core) c.z() = flat(c.x(), c.y());
  const auto r = m3c2(ref, cmp, core, o, &ext);
  const M3C2Summary s = summarise(r, &ext);
  ASSERT_EQ(s.computed, core.size());
  const double rate = static_cast<double>(s.significant) / static_cast<double>(s.computed);
  // Binomial sd of the rate over 2401 points: 0.44 %; 3 sd. (n ~ 80 per cylinder: the t quantile
  // 1.99 instead of 1.96 adds ~0.3 %.)
  EXPECT_NEAR(rate, 0.05, 0.015);
  std::cout << "false-positive rate " << rate << " internal, " << s.significant_external << " external of " << s.computed << "\n";
  EXPECT_EQ(s.significant_external, 0u);
  EXPECT_NEAR(s.median_distance_m, 0.0, 5e-4);
}

// F(3, 20; 0.95) = 3.098 (NIST/SEMATECH e-Handbook of Statistical Methods, table 1.3.6.7.2), and the
// test statistic of seed 002 Eq. 5-6 by hand for a core point with a vertical normal.
TEST(M3C2, ExternalTestUsesTheSeedsStatisticAndTheFQuantile) {
  ExternalAccuracy ext;
  ext.reference = {0.03, 0.04, 0.05, 12};
  ext.compared = {0.02, 0.02, 0.06, 8};
  ext.rtk_sigma_xy_m = 0.03;
  ext.rtk_sigma_z_m = 0.05;
  EXPECT_NEAR(ext.critical_value(), 3.098, 5e-4);
  const auto flat = [](double, double) { return 0.0; };
  const PointCloud ref = noisy_surface(flat, 10.0, 300.0, 0.001, 7);
  M3C2Options o;
  o.max_depth_m = 1.0;
  const std::vector<Eigen::Vector3d> core{{5, 5, 0}};
  // n = (0, 0, 1): sigma_c^2 = 0.05^2 + 0.06^2; sigma_cr^2 = sigma_c^2 + 0.03^2 + 0.05^2 = 0.0095.
  const double sigma_cr2 = 0.0095;
  // 0.2 m: T = 0.04 / 0.0285 = 1.40, not significant; 0.4 m: T = 5.61, significant (> 3.098).
  for (const auto& [offset, significant] : {std::pair{0.2, false}, std::pair{0.4, true}}) {
    const PointCloud cmp = noisy_surface(flat, 10.0, 300.0, 0.001, 8, offset);
    const auto r = m3c2(ref, cmp, core, o, &ext);
    ASSERT_EQ(r[0].status, M3C2Status::Ok);
    const double c = r[0].distance_m;
    EXPECT_NEAR(c, offset, 1e-3);
    EXPECT_NEAR(r[0].sigma_cr_m, std::sqrt(sigma_cr2), 1e-6);  // normal within ~1e-4 of vertical
    // sigma_cr from the estimated normal (a hair off vertical), T from it exactly.
    EXPECT_NEAR(r[0].t_external, c * c / (3 * r[0].sigma_cr_m * r[0].sigma_cr_m), 1e-12);
    EXPECT_NEAR(r[0].t_external / (c * c / (3 * sigma_cr2)), 1.0, 1e-6);
    EXPECT_EQ(r[0].significant_external, significant) << offset;
    EXPECT_TRUE(r[0].significant) << offset;  // the internal test: LoD ~0.2 mm
  }
}

// The registration term (M3C2-EP, issue 26): the compared epoch of a tilted plane (z = 0.1 x,
// 30 x 30 m, nothing changed) is displaced by a rigid correction drawn from a known covariance
// (0.02 degrees about each axis, 1 / 1 / 2 cm) about a centre off the core points. (1) At one
// core point the stated sigma_reg is sqrt(a^T C a), a = [(p - centre) x n, n], by hand with the
// true normal. (2) Over 100 draws the truth (0) lies within LoD95_EP for 95 % of the core points
// within sampling error (the draws are the independent trials: 100 give +-4 points; bound
// 0.90-0.99; measured 93.2 % of 2,700), where Lague's LoD95 without it covers far fewer
// (measured 10.5 %: the registration error is several times the spread terms).
TEST(M3C2, RegistrationCovarianceGivesAnIntervalThatHolds) {
  constexpr double kDeg = 3.14159265358979323846 / 180;
  auto plane = [](double x, double) { return 0.1 * x; };
  const PointCloud ref = noisy_surface(plane, 30, 16, 0.003, 21);
  const PointCloud cmp0 = noisy_surface(plane, 30, 16, 0.003, 22);
  const auto core = grid_cores(3, 27, 3);
  Eigen::Matrix<double, 6, 1> sd;
  sd << 0.02 * kDeg, 0.02 * kDeg, 0.02 * kDeg, 0.01, 0.01, 0.02;
  M3C2Options o;
  o.normal_scales_m = {2.0};
  o.projection_scale_m = 1.0;
  o.registration = RegistrationCovariance{sd.cwiseProduct(sd).asDiagonal(), Eigen::Vector3d(-10, 40, 5)};
  {
    const auto r = m3c2(ref, cmp0, core, o);
    const Eigen::Vector3d n = Eigen::Vector3d(-0.1, 0, 1).normalized(), p = core[12];
    Eigen::Matrix<double, 6, 1> a;
    a.head<3>() = (p - o.registration->centre).cross(n);
    a.tail<3>() = n;
    ASSERT_EQ(r[12].status, M3C2Status::Ok);
    EXPECT_NEAR(r[12].sigma_reg_m, std::sqrt(a.dot(o.registration->covariance * a)), 2e-4);  // the PCA normal within ~0.1 degree
  }
  std::mt19937_64 rng(5);
  std::normal_distribution<double> z;
  std::size_t in_ep = 0, in_lague = 0, total = 0;
  for (int k = 0; k < 100; ++k) {
    Eigen::Matrix<double, 6, 1> x;
    for (int i = 0; i < 6; ++i) x(i) = sd(i) * z(rng);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(x.head<3>().norm(), x.head<3>().normalized()).toRotationMatrix();
    PointCloud cmp = cmp0;
    for (auto& q : cmp.positions) q = o.registration->centre + R * (q - o.registration->centre) + x.tail<3>();
    for (const M3C2Point& r : m3c2(ref, cmp, core, o)) {
      if (r.status != M3C2Status::Ok) continue;
      ++total;
      in_ep += std::abs(r.distance_m) <= r.lod95_ep_m;
      in_lague += std::abs(r.distance_m) <= r.lod95_m;
    }
  }
  const double cov_ep = static_cast<double>(in_ep) / static_cast<double>(total), cov_lague = static_cast<double>(in_lague) / static_cast<double>(total);
  EXPECT_GT(cov_ep, 0.90);
  EXPECT_LT(cov_ep, 0.99);
  EXPECT_LT(cov_lague, 0.6);
  std::printf("coverage over %zu core-point draws: LoD95_EP %.3f, LoD95 %.3f\n", total, cov_ep, cov_lague);
  o.registration->covariance(0, 1) = 1.0;  // not symmetric
  PITLAB_EXPECT_INPUT_ERROR(m3c2(ref, cmp0, core, o), "registration covariance");
}

TEST(M3C2, NotEnoughPointsIsAResultAndBadInputIsAnError) {
  const auto flat = [](double, double) { return 0.0; };
  const PointCloud ref = noisy_surface(flat, 10.0, 50.0, 0.01, 9);
  PointCloud cmp = noisy_surface(flat, 5.0, 50.0, 0.01, 10, 0.1);  // covers only [0, 5]^2
  M3C2Options o;
  const std::vector<Eigen::Vector3d> core{{2.5, 2.5, 0}, {8, 8, 0}, {40, 40, 0}};
  const auto r = m3c2(ref, cmp, core, o);
  EXPECT_EQ(r[0].status, M3C2Status::Ok);
  EXPECT_EQ(r[1].status, M3C2Status::FewCompared);
  EXPECT_TRUE(std::isnan(r[1].distance_m));
  EXPECT_EQ(r[2].status, M3C2Status::NoNormal);
  const M3C2Summary s = summarise(r);
  EXPECT_EQ(s.computed, 1u);
  EXPECT_EQ(s.few_compared, 1u);
  EXPECT_EQ(s.no_normal, 1u);

  M3C2Options bad = o;
  bad.normal_scales_m = {0.0};
  PITLAB_EXPECT_INPUT_ERROR(m3c2(ref, cmp, core, bad), "normal scale D must be > 0");
  bad = o;
  bad.projection_scale_m = -1;
  PITLAB_EXPECT_INPUT_ERROR(m3c2(ref, cmp, core, bad), "projection scale d must be > 0");
  ExternalAccuracy ext;  // no check points
  PITLAB_EXPECT_INPUT_ERROR(m3c2(ref, cmp, core, o, &ext), "no check points");
  PointCloud other = cmp;
  other.frame = Frame::utm(35, true);
  PITLAB_EXPECT_INPUT_ERROR(m3c2(ref, other, core, o), "different frames");
  cmp.positions[3].x() = std::nan("");
  PITLAB_EXPECT_INPUT_ERROR(m3c2(ref, cmp, core, o), "compared point 3");
  bad = o;
  bad.orientation = NormalOrientation::Sensor;
  PITLAB_EXPECT_INPUT_ERROR(m3c2(ref, ref, core, bad), "sensor_x");
}

TEST(M3C2, NormalsFollowTheChosenOrientation) {
  // A vertical wall x = 0 facing +x; normals towards a point at x = 10, or at x = -10.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 4.0);
  PointCloud wall;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector2d yz = test::draws(u, u, rng);
    wall.positions.emplace_back(0.0, yz.x(), yz.y());
  }
  PointCloud moved = wall;
  for (auto& p : moved.positions) p.x() += 0.3;
  M3C2Options o;
  o.orientation = NormalOrientation::TowardsPoint;
  o.orientation_point = {10, 2, 2};
  const std::vector<Eigen::Vector3d> core{{0, 2, 2}};
  auto r = m3c2(wall, moved, core, o);
  EXPECT_NEAR(r[0].normal.x(), 1.0, 1e-9);
  EXPECT_NEAR(r[0].distance_m, 0.3, 1e-9);
  EXPECT_NEAR(r[0].c_ratio, 1.0, 1e-9);  // horizontal change along a horizontal normal
  o.orientation_point = {-10, 2, 2};
  r = m3c2(wall, moved, core, o);
  EXPECT_NEAR(r[0].distance_m, -0.3, 1e-9);
  EXPECT_NEAR(r[0].c_ratio, -1.0, 1e-9);
  // The sensor at x = 5 for every point.
  o.orientation = NormalOrientation::Sensor;
  for (const char* f : {"sensor_x", "sensor_y", "sensor_z"}) wall.add_field(f);
  for (std::size_t i = 0; i < wall.size(); ++i)
    wall.field("sensor_x")->values[i] = 5, wall.field("sensor_y")->values[i] = 2, wall.field("sensor_z")->values[i] = 1.5;
  r = m3c2(wall, moved, core, o);
  EXPECT_NEAR(r[0].distance_m, 0.3, 1e-9);
  // No sensor position: no orientation, so no normal (a per-point status, not a guess).
  for (auto& v : wall.field("sensor_x")->values) v = std::nan("");
  r = m3c2(wall, moved, core, o);
  EXPECT_EQ(r[0].status, M3C2Status::NoNormal);
}

TEST(M3C2, CorePointLayouts) {
  PointCloud c;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) c.positions.emplace_back(0.1 * i + 0.05, 0.1 * j + 0.05, 0.01 * i);
  EXPECT_EQ(core_points(c, CoreLayout::All).size(), 100u);
  // Cubes of 0.5 m from the first point: x, y in [0.05, 0.55), [0.55, 1.05): 2 x 2 cubes.
  const auto sub = core_points(c, CoreLayout::Subsample, 0.5);
  EXPECT_EQ(sub.size(), 4u);
  const auto grid = core_points(c, CoreLayout::Grid, 0.5);
  ASSERT_EQ(grid.size(), 4u);
  // The first cell holds i, j in 0..4: centre (0.3, 0.3), mean z = 0.01 * 2 = 0.02.
  EXPECT_NEAR(grid[0].x(), 0.3, 1e-12);
  EXPECT_NEAR(grid[0].y(), 0.3, 1e-12);
  EXPECT_NEAR(grid[0].z(), 0.02, 1e-12);
  PITLAB_EXPECT_INPUT_ERROR(core_points(c, CoreLayout::Grid, 0.0), "spacing must be > 0");
}

}  // namespace
}  // namespace pitlab::estimators

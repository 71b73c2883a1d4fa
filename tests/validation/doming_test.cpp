// The doming detector against synthetic errors with a known dome, tilt and noise.
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/validation/doming.hpp"

namespace pitlab::validation {
namespace {

// Errors on a 15 x 15 grid over 140 x 140 m (survey coordinates far from the origin): offset,
// tilt, curvature d and Gaussian noise sigma.
std::vector<DomeSample> samples(double d, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<DomeSample> s;
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j) {
      const Eigen::Vector2d xy(650000.0 + 10.0 * i, 5200000.0 + 10.0 * j), c(650070.0, 5200070.0);
      s.push_back({xy, 0.02 + 1e-3 * (xy.x() - c.x()) - 5e-4 * (xy.y() - c.y()) + d * (xy - c).squaredNorm() + sigma * noise(rng)});
    }
  return s;
}

// A dome of 5 cm at R (d = -0.05 / 98.99^2) under 1 cm noise: height within 3 of its standard
// errors and significant; the tilt recovered to 1e-4.
TEST(DomeFit, RecoversAKnownDomeBesideATilt) {
  std::mt19937_64 rng(1);
  const double r = std::hypot(70.0, 70.0), d = -0.05 / (r * r);
  const DomeFit f = fit_dome(samples(d, 0.01, rng));
  EXPECT_NEAR(f.radius_m, r, 1e-9);
  EXPECT_NEAR(f.dome_height_m, 0.05, 3 * f.dome_height_sigma_m);
  EXPECT_LT(f.dome_height_sigma_m, 0.005);
  EXPECT_TRUE(f.significant);
  EXPECT_NEAR(f.tilt_x, 1e-3, 1e-4);
  EXPECT_NEAR(f.tilt_y, -5e-4, 1e-4);
  EXPECT_NEAR(f.rms_dome_m, 0.01, 0.002);
}

// Without a dome the test's false alarm rate is its alpha: over 400 draws at alpha = 0.05,
// between 2.5 % and 8 % alarms (the binomial 99.9 % range for p = 0.05 is about 2.3-8.3 %); and
// an exact dome (no noise) is certain.
TEST(DomeFit, FalseAlarmRateIsAlphaWithoutADome) {
  std::mt19937_64 rng(2);
  int alarms = 0;
  for (int k = 0; k < 400; ++k) alarms += fit_dome(samples(0.0, 0.01, rng), 0.05).significant;
  EXPECT_GE(alarms, 10);
  EXPECT_LE(alarms, 32);
  const DomeFit exact = fit_dome(samples(-1e-5, 0.0, rng));
  EXPECT_TRUE(exact.significant);
  EXPECT_NEAR(exact.dome_height_m, 1e-5 * 2 * 70.0 * 70.0, 1e-9);
}

TEST(DomeFit, RefusesTooFewOrCollinearOrNonFiniteSamples) {
  std::vector<DomeSample> line;
  for (int i = 0; i < 10; ++i) line.push_back({{i * 1.0, 2.0 * i}, 0.01 * i});
  EXPECT_THROW(fit_dome(line), InputError);
  line.resize(5);
  EXPECT_THROW(fit_dome(line), InputError);
  std::mt19937_64 rng(3);
  auto s = samples(0.0, 0.01, rng);
  s[7].error_m = std::nan("");
  EXPECT_THROW(fit_dome(s), InputError);
}

}  // namespace
}  // namespace pitlab::validation

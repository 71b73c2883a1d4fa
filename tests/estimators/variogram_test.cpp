#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "pitlab/core/error.hpp"
#include "pitlab/estimators/variogram.hpp"
#include "random_field.hpp"

namespace pitlab::estimators {
namespace {

const Frame kEnu = Frame::enu({47.5, 19.04, 110});

// Nugget 0.25 m^2 (independent per cell) plus a spherical component of sill 1 m^2 and range
// 12 m (rho 6), on 250 x 250 cells: the fit recovers them. Tolerances: one field of 250 m holds
// about (250 / 12)^2 = 430 independent patches, so its sill is known to about 1.4 / sqrt(430) =
// 7 % (1 sigma); 20 % on the sill and the range, 0.05 m^2 on the nugget (3 sigma and more).
TEST(Variogram, RecoversAKnownSphericalRangeSillAndNugget) {
  Raster z = test::spherical_field(250, 250, 6, 7, kEnu);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nugget(0.0, 0.5);
  for (double& v : z.values) v += nugget(rng);
  const EmpiricalVariogram e = empirical_variogram(z, nullptr);
  EXPECT_EQ(e.cells, 250u * 250u);
  EXPECT_NEAR(e.variance_m2, 1.25, 0.25);
  const VariogramModel m = fit_variogram(e, 1);
  ASSERT_EQ(m.components.size(), 1u);
  EXPECT_NEAR(m.nugget_m2, 0.25, 0.05);
  EXPECT_NEAR(m.components[0].sill_m2, 1.0, 0.2);
  EXPECT_NEAR(m.components[0].range_m, 12.0, 2.4);
  // The empirical semivariance itself at about half the range: 0.25 + Sph(0.5) = 0.9375.
  for (std::size_t b = 0; b < e.lag_m.size(); ++b)
    if (std::abs(e.lag_m[b] - 6.0) < 0.5) {
      EXPECT_NEAR(e.gamma_m2[b], 0.9375, 0.15) << e.lag_m[b];
    }
}

// Two ranges: 2 rho = 4 m (sill 0.5) and 20 m (sill 1), no nugget. The two-range fit finds both
// (20 % on each), where one range alone cannot fit the short lags as well.
TEST(Variogram, TwoRangesAreSeparated) {
  Raster a = test::spherical_field(300, 300, 2, 3, kEnu), b = test::spherical_field(300, 300, 10, 5, kEnu);
  Raster z = a;
  for (std::size_t i = 0; i < z.values.size(); ++i) z.values[i] = std::sqrt(0.5) * a.values[i] + b.values[i];
  const EmpiricalVariogram e = empirical_variogram(z, nullptr);
  const VariogramModel two = fit_variogram(e, 2), one = fit_variogram(e, 1);
  ASSERT_EQ(two.components.size(), 2u);
  EXPECT_NEAR(two.components[0].range_m, 4.0, 0.8);
  EXPECT_NEAR(two.components[0].sill_m2, 0.5, 0.1);
  EXPECT_NEAR(two.components[1].range_m, 20.0, 4.0);
  EXPECT_NEAR(two.components[1].sill_m2, 1.0, 0.2);
  EXPECT_LT(two.nugget_m2, 0.05);
  EXPECT_LT(two.rms_misfit_m2, 0.5 * one.rms_misfit_m2);
}

// Only the stable cells enter: a field of pure nugget (sd 0.1 m) on the stable half and a 5 m
// step on the other (the change): the variogram of the stable half is flat at 0.01 m^2.
TEST(Variogram, OnlyStableCellsEnter) {
  Raster z = Raster::filled(100, 100, {0, 100, 1, -1}, kEnu, 0.0), stable = z;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int r = 0; r < 100; ++r)
    for (int c = 0; c < 100; ++c) {
      z.at(c, r) = noise(rng) + (c >= 50 ? -5.0 : 0.0);
      stable.at(c, r) = c < 50 ? 1.0 : 0.0;
    }
  z.at(3, 3) = std::nan("");
  const EmpiricalVariogram e = empirical_variogram(z, &stable);
  EXPECT_EQ(e.cells, 4999u);
  for (double g : e.gamma_m2) EXPECT_NEAR(g, 0.01, 0.003);
  const VariogramModel m = fit_variogram(e, 1);
  EXPECT_NEAR(m.sill_m2(), 0.01, 0.002);
}

// Rolstad et al. 2009's disc approximation by hand: sill 1 m^2, range 100 m. Over a disc of
// radius L = 200 m (A = pi 40,000): a^2 / (5 L^2) = 0.05; of radius 50 m: 1 - 0.5 + 0.125 / 5 =
// 0.525; a nugget of 0.04 m^2 over 10,000 cells adds 4e-6.
TEST(Variogram, MeanErrorVarianceOverADisc) {
  VariogramModel m;
  m.components = {{1.0, 100.0}};
  EXPECT_NEAR(mean_error_variance(m, std::numbers::pi * 200 * 200, 1e6), 0.05, 1e-12);
  EXPECT_NEAR(mean_error_variance(m, std::numbers::pi * 50 * 50, 1e6), 0.525, 1e-12);
  m.nugget_m2 = 0.04;
  EXPECT_NEAR(mean_error_variance(m, std::numbers::pi * 200 * 200, 1e4), 0.05 + 4e-6, 1e-12);
  EXPECT_DOUBLE_EQ(m.gamma(0.0), 0.0);
  EXPECT_DOUBLE_EQ(m.gamma(100.0), 1.04);
  EXPECT_NEAR(m.gamma(50.0), 0.04 + 0.6875, 1e-12);
}

// The variance of mean_A - mean_B (a volume's area A after the mean of its stable part B was
// subtracted) against its closed form for independent cells, nugget (1 / n_B - 1 / n_A) for
// nested sets, and against the spread of that difference over 400 Gaussian random fields of an
// exactly spherical covariance (sill 1, range 2 rho), both for a range summed over blocks and for
// one under four blocks (the local form). Tolerance 20 %: 400 draws know a variance to 7 % (1 sigma).
TEST(Variogram, DifferenceOfMeansMatchesClosedFormAndRandomFields) {
  {
    Raster grid = Raster::filled(50, 40, {0, 40, 1, -1}, kEnu, 0.0);
    std::vector<double> a(grid.values.size(), 1.0), b(grid.values.size(), 0.0);
    for (int r = 0; r < 40; ++r)
      for (int c = 0; c < 10; ++c) b[static_cast<std::size_t>(r) * 50 + c] = 1.0;
    VariogramModel m;
    m.nugget_m2 = 0.09;
    const MeanDifferenceVariance v = difference_of_means_variance(m, grid, a, b);
    EXPECT_NEAR(v.nugget_m2, 0.09 * (1.0 / 400 - 1.0 / 2000), 1e-15);
    EXPECT_EQ(v.correlated_m2, 0.0);
    EXPECT_EQ(difference_of_means_variance(m, grid, a, a).nugget_m2, 0.0);  // A = B: nothing left
    EXPECT_THROW(difference_of_means_variance(m, grid, a, std::vector<double>(grid.values.size(), 0.0)), InputError);
    EXPECT_THROW(difference_of_means_variance(m, grid, a, std::vector<double>(3, 1.0)), InputError);
  }
  struct Case {
    int w, h, rho;
  };
  for (const Case& k : {Case{60, 60, 5}, Case{160, 160, 2}}) {
    // A: the whole grid; B: the cells outside a central square holding a quarter of it (the
    // works), as a pit's stable ground surrounds its change.
    std::vector<double> a(static_cast<std::size_t>(k.w) * k.h, 1.0), b(a.size(), 1.0);
    for (int r = k.h / 4; r < 3 * k.h / 4; ++r)
      for (int c = k.w / 4; c < 3 * k.w / 4; ++c) b[static_cast<std::size_t>(r) * k.w + c] = 0.0;
    double sum = 0, sum2 = 0;
    const int draws = 400;
    Raster grid;
    for (int i = 0; i < draws; ++i) {
      grid = test::spherical_field(k.w, k.h, k.rho, 1000 + i, kEnu);
      double ma = 0, mb = 0, nb = 0;
      for (std::size_t j = 0; j < a.size(); ++j) ma += grid.values[j], mb += b[j] * grid.values[j], nb += b[j];
      const double d = ma / static_cast<double>(a.size()) - mb / nb;
      sum += d, sum2 += d * d;
    }
    const double mc = sum2 / draws - (sum / draws) * (sum / draws);
    VariogramModel m;
    m.components = {{1.0, 2.0 * k.rho}};
    const MeanDifferenceVariance v = difference_of_means_variance(m, grid, a, b);
    EXPECT_NEAR(v.correlated_m2 / mc, 1.0, 0.2) << "rho " << k.rho << ": stated " << v.correlated_m2 << ", random fields " << mc;
    // Treated as independent areas (the two disc variances added) it would be several times larger.
    const double disc = mean_error_variance(m, static_cast<double>(a.size()), 1e9) +
                        mean_error_variance(m, 0.75 * static_cast<double>(a.size()), 1e9);
    EXPECT_GT(disc, 1.5 * mc) << "rho " << k.rho;
    std::printf("rho %d: stated %.3g, random fields %.3g, as two independent discs %.3g\n", k.rho, v.correlated_m2, mc, disc);
  }
}

TEST(VariogramBadInput, TooFewCellsOrBadOptions) {
  Raster z = Raster::filled(9, 9, {0, 9, 1, -1}, kEnu, 0.0);
  EXPECT_THROW(empirical_variogram(z, nullptr), InputError);  // 81 cells
  VariogramOptions o;
  o.ranges = 3;
  Raster big = Raster::filled(50, 50, {0, 50, 1, -1}, kEnu, 0.0);
  EXPECT_THROW(empirical_variogram(big, nullptr, o), InputError);
  Raster other = Raster::filled(40, 50, {0, 50, 1, -1}, kEnu, 1.0);
  EXPECT_THROW(empirical_variogram(big, &other), InputError);
}

}  // namespace
}  // namespace pitlab::estimators

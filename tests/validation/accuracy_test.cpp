// Accuracy statistics against hand computation, the NSSDA and ASPRS Edition 2 formulas, and
// Student's t critical value from tables (t(0.975; 3) = 3.182446).
#include <cmath>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/validation/accuracy.hpp"

namespace pitlab::validation {
namespace {

TEST(Accuracy, HandComputedExample) {
  const std::vector<Eigen::Vector3d> e{{0.03, -0.01, 0.05}, {-0.01, 0.02, -0.02}, {0.02, 0.00, 0.04}, {-0.02, -0.03, 0.01}};
  AccuracyOptions o;
  o.survey_rmse_h_m = 0.02, o.survey_rmse_v_m = 0.03, o.gsd_m = 0.02;
  const AccuracyReport r = accuracy_of(e, o);
  EXPECT_EQ(r.n, 4);
  EXPECT_NEAR(r.x.mean, 0.005, 1e-15);
  EXPECT_NEAR(r.y.mean, -0.005, 1e-15);
  EXPECT_NEAR(r.z.mean, 0.02, 1e-15);
  EXPECT_NEAR(r.x.rmse, std::sqrt(4.5e-4), 1e-15);
  EXPECT_NEAR(r.y.rmse, std::sqrt(3.5e-4), 1e-15);
  EXPECT_NEAR(r.z.rmse, std::sqrt(11.5e-4), 1e-15);
  EXPECT_NEAR(r.z.sd, std::sqrt(30e-4 / 3), 1e-15);
  EXPECT_NEAR(r.rmse_h, std::sqrt(8e-4), 1e-15);
  EXPECT_NEAR(r.rmse_3d, std::sqrt(19.5e-4), 1e-15);
  EXPECT_TRUE(r.nssda_h_circular);  // 0.0187 / 0.0212 = 0.88 >= 0.6
  EXPECT_NEAR(r.nssda_h95, 1.7308 * std::sqrt(8e-4), 1e-15);
  EXPECT_NEAR(r.nssda_v95, 1.96 * std::sqrt(11.5e-4), 1e-15);
  EXPECT_NEAR(r.asprs_rmse_h, std::sqrt(12e-4), 1e-15);     // sqrt(8e-4 + 0.02^2)
  EXPECT_NEAR(r.asprs_rmse_v, std::sqrt(20.5e-4), 1e-15);   // sqrt(11.5e-4 + 0.03^2)
  EXPECT_NEAR(*r.rmse_h_per_gsd, std::sqrt(8e-4) / 0.02, 1e-12);
  EXPECT_THAT(r.asprs_statement, ::testing::HasSubstr("for a 4 cm RMSE_H horizontal"));
  EXPECT_THAT(r.asprs_statement, ::testing::HasSubstr("a 5 cm RMSE_V vertical"));
  EXPECT_THAT(r.asprs_statement, ::testing::HasSubstr("fewer than the 30"));
}

TEST(Accuracy, NonCircularHorizontalErrorUsesTheOtherNssdaFormula) {
  const std::vector<Eigen::Vector3d> e{{0.10, 0.01, 0}, {-0.10, -0.01, 0}, {0.10, -0.01, 0}, {-0.10, 0.01, 0}};
  const AccuracyReport r = accuracy_of(e);
  EXPECT_FALSE(r.nssda_h_circular);
  EXPECT_NEAR(r.nssda_h95, 2.4477 * 0.5 * (0.10 + 0.01), 1e-12);
}

TEST(Accuracy, BiasTestAtTheTabulatedCriticalValue) {
  // z = k (c +- 1): mean c k, sd k sqrt(4/3), t = c sqrt(3) (n = 4). With c sqrt(3) = 3.182446 the
  // two-sided p-value is 0.05 (Student's t table, 3 degrees of freedom).
  const double c = 3.182446305 / std::sqrt(3.0);
  const std::vector<Eigen::Vector3d> e{{0, 0, c + 1}, {0, 0, c - 1}, {0, 0, c + 1}, {0, 0, c - 1}};
  const AccuracyReport r = accuracy_of(e);
  EXPECT_NEAR(r.z.bias_t, 3.182446305, 1e-9);
  EXPECT_NEAR(r.z.bias_p, 0.05, 1e-6);
}

TEST(Accuracy, NormalityTestSeparatesNormalFromSkewed) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.03);
  std::exponential_distribution<double> x(20.0);
  std::vector<Eigen::Vector3d> e;
  for (int i = 0; i < 5000; ++i) e.push_back(test::draws(g, g, x, rng));
  const AccuracyReport r = accuracy_of(e);
  EXPECT_GT(r.x.normal_p, 0.001);
  EXPECT_LT(r.z.normal_p, 1e-9);
  EXPECT_THAT(r.asprs_statement, ::testing::Not(::testing::HasSubstr("fewer than")));
  EXPECT_THROW(accuracy_of({}), std::invalid_argument);
}

TEST(DemErrorStats, HandComputedSampleWithAnOutlier) {
  // dz = 0.01 x (-2, -1, 0, 1, 2, 3, 4, 5, 6) + one 1 m outlier (a wall cell): n = 10,
  // mean = (0.18 + 1) / 10 = 0.118; RMSE = sqrt((0.0096 + 1) / 10); median = rank 5 = 0.02;
  // |dz - 0.02| sorted: 0, .01, .01, .02, .02, .03, .03, .04, .04, .98 -> median (rank 5) 0.02,
  // NMAD 1.4826 x 0.02; |dz| sorted .00 .01 .01 .02 .02 .03 .04 .05 .06 1 -> q68.3 at rank 7 = 0.04,
  // q95 at rank 10 = 1. The robust measures ignore the outlier, the RMSE does not.
  std::vector<double> dz;
  for (int k = -2; k <= 6; ++k) dz.push_back(0.01 * k);
  dz.push_back(1.0);
  const DemErrorStats r = dem_error_stats(dz);
  EXPECT_EQ(r.n, 10u);
  EXPECT_NEAR(r.mean, 0.118, 1e-12);
  EXPECT_NEAR(r.rmse, std::sqrt(1.0096 / 10), 1e-12);
  EXPECT_NEAR(r.median, 0.02, 1e-12);
  EXPECT_NEAR(r.nmad, 1.4826 * 0.02, 1e-12);
  EXPECT_NEAR(r.abs_q683, 0.04, 1e-12);
  EXPECT_NEAR(r.abs_q95, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.min, -0.02);
  EXPECT_DOUBLE_EQ(r.max, 1.0);
  EXPECT_THROW(dem_error_stats({}), std::invalid_argument);
  EXPECT_THROW(dem_error_stats({0.0, std::nan("")}), std::invalid_argument);
}

}  // namespace
}  // namespace pitlab::validation

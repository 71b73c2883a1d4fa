// Noise models reproduce their configured sigmas. With n = 20000 draws the sample standard
// deviation has a relative standard error of 1/sqrt(2n) = 0.5 %, so a 3 % bound is six standard
// errors (fails by chance with probability ~1e-9); means are bounded at 5 standard errors.
#include <cmath>
#include <fmt/format.h>

#include "../core/test_util.hpp"
#include "pitlab/sim/noise.hpp"

namespace pitlab::sim {
namespace {

constexpr int kN = 20000;

struct Moments {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sd = Eigen::Vector3d::Zero();
};
Moments moments(const std::vector<Eigen::Vector3d>& v) {
  Moments m;
  for (const auto& x : v) m.mean += x / static_cast<double>(v.size());
  for (const auto& x : v) m.sd += (x - m.mean).cwiseAbs2() / static_cast<double>(v.size() - 1);
  m.sd = m.sd.cwiseSqrt();
  return m;
}

FlightPlan still_plan(double dt) {
  FlightPlan p;
  for (int i = 0; i < kN; ++i) {
    Shot s;
    s.time_s = i * dt;
    s.pose.centre = {10.0 * i, 5.0, 40.0};
    s.yaw_deg = 90.0;
    p.shots.push_back(s);
  }
  return p;
}

void expect_sigmas(const Moments& m, const Eigen::Vector3d& sigma) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(m.sd[k] / sigma[k], 1.0, 0.03) << "axis " << k;
    EXPECT_NEAR(m.mean[k], 0.0, 5 * sigma[k] / std::sqrt(double(kN))) << "axis " << k;
  }
}

TEST(Noise, GnssPresetsReproduceTheirSigmas) {
  const FlightPlan plan = still_plan(1.0);
  for (const std::string mode : {"rtk", "dgps", "autonomous"}) {
    SCOPED_TRACE(mode);
    const GnssNoise g = gnss_preset(mode);
    const auto t = simulate_telemetry(plan, g, 0.0, 42);
    std::vector<Eigen::Vector3d> err;
    for (std::size_t i = 0; i < t.size(); ++i) err.push_back(t[i].position - plan.shots[i].pose.centre);
    expect_sigmas(moments(err), {g.sigma_h_m, g.sigma_h_m, g.sigma_v_m});
  }
  EXPECT_EQ(gnss_preset("rtk").sigma_h_m, 0.025);  // seed 001: 2-3 cm plan
  EXPECT_EQ(gnss_preset("rtk").sigma_v_m, 0.05);   // and 5 cm vertical
  const auto none = simulate_telemetry(plan, gnss_preset("none"), 0.0, 42);
  EXPECT_EQ(none[7].position, plan.shots[7].pose.centre);
}

TEST(Noise, BiasWalkGrowsWithTheSquareRootOfTime) {
  // Increments of a random walk over dt have sigma q sqrt(dt) (vertical 2 q sqrt(dt)).
  const FlightPlan plan = still_plan(4.0);
  GnssNoise g{"rtk", 0.0, 0.0, 0.01};
  const auto t = simulate_telemetry(plan, g, 0.0, 7);
  std::vector<Eigen::Vector3d> steps;
  for (std::size_t i = 1; i < t.size(); ++i)
    steps.push_back((t[i].position - plan.shots[i].pose.centre) - (t[i - 1].position - plan.shots[i - 1].pose.centre));
  expect_sigmas(moments(steps), {0.02, 0.02, 0.04});
}

TEST(Noise, AttitudeAndSurveyNoiseAndBlunders) {
  const FlightPlan plan = still_plan(1.0);
  const auto t = simulate_telemetry(plan, gnss_preset("none"), 0.5, 3);
  std::vector<Eigen::Vector3d> att;
  for (std::size_t i = 0; i < t.size(); ++i) att.push_back({t[i].yaw_deg - 90.0, t[i].pitch_deg, t[i].roll_deg});
  expect_sigmas(moments(att), {0.5, 0.5, 0.5});

  GcpSet truth;
  for (int i = 0; i < kN; ++i) {
    Gcp g;
    g.id = fmt::format("G{}", i + 1);
    g.position = {1.0 * i, 2.0, 3.0};
    truth.points.push_back(g);
  }
  const SurveyNoise noise;  // defaults: 2.5 cm plan, 5 cm vertical
  const GcpSet surveyed = survey_targets(truth, noise, 5);
  std::vector<Eigen::Vector3d> err;
  for (std::size_t i = 0; i < truth.points.size(); ++i) err.push_back(surveyed.points[i].position - truth.points[i].position);
  expect_sigmas(moments(err), {0.025, 0.025, 0.05});
  EXPECT_EQ(surveyed.points[3].sigma_m, Eigen::Vector3d(0.025, 0.025, 0.05));
  // Same seed, same survey; a blunder adds exactly its offset.
  SurveyNoise blunder = noise;
  blunder.blunders.push_back({"G4", {0.5, -0.2, 1.0}});
  const GcpSet b = survey_targets(truth, blunder, 5);
  EXPECT_TRUE((b.points[3].position - surveyed.points[3].position).isApprox(Eigen::Vector3d(0.5, -0.2, 1.0), 1e-12));
  EXPECT_EQ(b.points[4].position, surveyed.points[4].position);
  blunder.blunders.push_back({"G0", {1, 0, 0}});
  EXPECT_THROW(survey_targets(truth, blunder, 5), std::invalid_argument);
}

}  // namespace
}  // namespace pitlab::sim

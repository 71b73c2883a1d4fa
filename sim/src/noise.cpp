#include "pitlab/sim/noise.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <random>
#include <stdexcept>

namespace pitlab::sim {

GnssNoise gnss_preset(const std::string& mode) {
  if (mode == "none") return {mode, 0.0, 0.0, 0.0};
  if (mode == "autonomous") return {mode, 3.0, 6.0, 0.0};
  if (mode == "dgps") return {mode, 0.5, 1.0, 0.0};
  if (mode == "rtk") return {mode, 0.025, 0.05, 0.0};
  throw std::invalid_argument(fmt::format("unknown GNSS mode '{}' (known: none, autonomous, dgps, rtk)", mode));
}

GnssNoise parse_gnss(const ConfigNode& n) {
  GnssNoise g;
  try {
    g = gnss_preset(n.get<std::string>("mode", "rtk"));
  } catch (const std::invalid_argument& e) {
    throw n.error_at("mode", e.what());
  }
  g.sigma_h_m = n.get("sigma_h_m", g.sigma_h_m, Range::non_negative());
  g.sigma_v_m = n.get("sigma_v_m", g.sigma_v_m, Range::non_negative());
  g.bias_walk_m_per_sqrt_s = n.get("bias_walk_m_per_sqrt_s", g.bias_walk_m_per_sqrt_s, Range::non_negative());
  n.finish();
  return g;
}

SurveyNoise parse_survey(const ConfigNode& n) {
  SurveyNoise s;
  s.sigma_h_m = n.get("sigma_h_m", s.sigma_h_m, Range::non_negative());
  s.sigma_v_m = n.get("sigma_v_m", s.sigma_v_m, Range::non_negative());
  if (n.has("blunders"))
    for (const ConfigNode& b : n.children("blunders")) {
      Blunder x;
      x.id = b.require<std::string>("id");
      const auto off = b.list<double>("offset_m");
      if (off.size() != 3) throw b.error_at("offset_m", "offset_m must be [east, north, up]");
      x.offset_m = {off[0], off[1], off[2]};
      b.finish();
      s.blunders.push_back(x);
    }
  n.finish();
  return s;
}

std::vector<Telemetry> simulate_telemetry(const FlightPlan& plan, const GnssNoise& g, double attitude_sigma_deg,
                                          std::uint64_t seed) {
  Rng rng = make_rng(seed, "gnss");
  Rng imu = make_rng(seed, "imu");
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<Telemetry> out;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  double t_prev = 0.0;
  for (const Shot& s : plan.shots) {
    const double dt = s.time_s - t_prev;
    t_prev = s.time_s;
    if (g.bias_walk_m_per_sqrt_s > 0) {
      const double q = g.bias_walk_m_per_sqrt_s * std::sqrt(std::max(dt, 0.0));
      const double bz = unit(rng), by = unit(rng), bx = unit(rng);  // in this order: core/rng.hpp
      bias += Eigen::Vector3d(q * bx, q * by, 2 * q * bz);
    }
    Telemetry t;
    const double ez = unit(rng), ey = unit(rng), ex = unit(rng);
    t.position = s.pose.centre + bias + Eigen::Vector3d(g.sigma_h_m * ex, g.sigma_h_m * ey, g.sigma_v_m * ez);
    t.yaw_deg = s.yaw_deg + attitude_sigma_deg * unit(imu);
    t.pitch_deg = s.pitch_deg + attitude_sigma_deg * unit(imu);
    t.roll_deg = s.roll_deg + attitude_sigma_deg * unit(imu);
    out.push_back(t);
  }
  return out;
}

GcpSet survey_targets(const GcpSet& truth, const SurveyNoise& noise, std::uint64_t seed) {
  Rng rng = make_rng(seed, "gcp_survey");
  std::normal_distribution<double> unit(0.0, 1.0);
  GcpSet out = truth;
  for (Gcp& g : out.points) {
    const double ez = unit(rng), ey = unit(rng), ex = unit(rng);  // in this order: core/rng.hpp
    g.position += Eigen::Vector3d(noise.sigma_h_m * ex, noise.sigma_h_m * ey, noise.sigma_v_m * ez);
    g.sigma_m = {noise.sigma_h_m, noise.sigma_h_m, noise.sigma_v_m};
  }
  for (const Blunder& b : noise.blunders) {
    auto it = std::find_if(out.points.begin(), out.points.end(), [&](const Gcp& g) { return g.id == b.id; });
    if (it == out.points.end()) throw std::invalid_argument(fmt::format("blunder for unknown target '{}'", b.id));
    it->position += b.offset_m;
  }
  return out;
}

}  // namespace pitlab::sim

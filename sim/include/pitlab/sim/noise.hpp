// Measurement noise of a simulated survey, each model seeded (core/rng.hpp streams):
//   camera positions from GNSS: none; autonomous GPS (3 m plan / 6 m vertical, 1 sigma per axis,
//   so errors of 5-10 m are common); DGPS (0.5 m / 1 m: "< 1 m"); RTK (0.025 m / 0.05 m: seed 001's
//   2-3 cm plan and 5 cm vertical; seed 002's network RTK 3 cm / 5 cm), optionally with a slowly
//   varying bias: a random walk per axis, sigma growing as walk x sqrt(t);
//   attitude from the IMU: yaw, pitch and roll each with sigma_deg;
//   GCP and check-point survey: RTK per-axis sigmas (default 2.5 cm plan / 5 cm vertical) and
//   optional blunders (a mis-surveyed or mis-identified target moved by a known offset);
//   marking: pixel observations of targets with sigma_px per axis.
// All noise is Gaussian, independent per axis and per sample unless stated.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pitlab/core/config.hpp"
#include "pitlab/core/gcp.hpp"
#include "pitlab/core/rng.hpp"
#include "pitlab/sim/flight.hpp"

namespace pitlab::sim {

struct GnssNoise {
  std::string mode = "rtk";  // none, autonomous, dgps, rtk
  double sigma_h_m = 0.025, sigma_v_m = 0.05;
  double bias_walk_m_per_sqrt_s = 0.0;  // per axis (vertical x 2)
};
GnssNoise gnss_preset(const std::string& mode);  // throws std::invalid_argument
GnssNoise parse_gnss(const ConfigNode& node);    // {mode, sigma_h_m, sigma_v_m, bias_walk_m_per_sqrt_s}

struct Blunder {
  std::string id;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
};
struct SurveyNoise {
  double sigma_h_m = 0.025, sigma_v_m = 0.05;
  std::vector<Blunder> blunders;
};
SurveyNoise parse_survey(const ConfigNode& node);  // {sigma_h_m, sigma_v_m, blunders: [{id, offset_m}]}

// What the drone logs: per shot its GNSS position and IMU attitude, in ENU.
struct Telemetry {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;
};
std::vector<Telemetry> simulate_telemetry(const FlightPlan& plan, const GnssNoise& gnss, double attitude_sigma_deg,
                                          std::uint64_t seed);

// The surveyed coordinates of the targets: truth + noise (+ blunders), with the sigmas recorded.
// Throws std::invalid_argument when a blunder names no target.
GcpSet survey_targets(const GcpSet& truth, const SurveyNoise& noise, std::uint64_t seed);

}  // namespace pitlab::sim

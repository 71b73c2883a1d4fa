// A simulated survey end to end: the flight file, and the dataset written for photogrammetry
// packages (images with EXIF, telemetry, GCP files with pixel observations, the truth apart).
//
// Flight YAML (unknown keys are errors):
//   name: pool_rtk
//   seed: 11                                # seeds telemetry, survey and marking noise, image noise
//   camera: {preset: dji_fc6310s, scale: 0.2}   # camera_model.hpp
//   plan: {altitude_agl_m: 30, forward_overlap: 0.8, side_overlap: 0.7}   # flight.hpp
//   gnss: {mode: rtk}                       # noise.hpp
//   attitude_sigma_deg: 0.05                # IMU noise on the logged attitude
//   gcp_survey: {sigma_h_m: 0.025, sigma_v_m: 0.05, blunders: []}
//   marking_sigma_px: 0.5                   # noise of the targets' pixel observations
//   render: {antialias: 0.1, jobs: 0}       # render.hpp
//   effects: {distortion: false, exposure_s: 0.001, vignetting: 0, noise_sigma: 0, jpeg_quality: 95}
//   start_utc: "2024-09-15T08:00:00Z"       # EXIF time of the first image
//   raycast: {spacing_px: 2, matching_sigma_px: 0.3, min_views: 2}   # raycast.hpp, for --raycast
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "pitlab/core/gcp.hpp"
#include "pitlab/sim/camera_model.hpp"
#include "pitlab/sim/flight.hpp"
#include "pitlab/sim/images.hpp"
#include "pitlab/sim/noise.hpp"
#include "pitlab/sim/raycast.hpp"
#include "pitlab/sim/render.hpp"

namespace pitlab::sim {

struct FlightSpec {
  std::string file, name;
  std::uint64_t seed = 1;
  CameraChoice camera;
  PlanOptions plan;
  GnssNoise gnss;
  double attitude_sigma_deg = 0.05;
  SurveyNoise survey;
  double marking_sigma_px = 0.5;
  RenderOptions render;
  EffectSettings effects;
  std::string start_utc = "2024-09-15T08:00:00Z";
  RaycastOptions raycast;
  YAML::Node yaml;
};
FlightSpec load_flight(const std::filesystem::path& path);  // InputError naming file:line:column

// A target seen in an image: its true centre projected through the true pose and the camera
// (distorted when the distortion effect is on), plus marking noise.
struct Observation {
  std::string target, image;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};
// With `rolling_shutter_px` (images.hpp's s), the observation is where the rolling shutter moved the target.
std::vector<Observation> observe_targets(const FlightPlan& plan, const GcpSet& truth, const RayCaster& ground, bool distorted,
                                         double marking_sigma_px, std::uint64_t seed, double rolling_shutter_px = 0.0);

// images.csv: name, time, logged GNSS position (WGS84 and ENU) and attitude per image.
void write_images_csv(const std::filesystem::path& path, const FlightPlan& plan, const std::vector<Telemetry>& telemetry,
                      const Frame& enu);
// truth/poses.json: the true camera (as rendered, distortion included) and every true pose.
void write_true_poses(const std::filesystem::path& path, const FlightPlan& plan, const Frame& enu);
// OpenDroneMap's gcp_list.txt: a projection line (EPSG code of the UTM zone) and one line per
// observation "easting northing height px py image id", coordinates as surveyed. Only the points
// whose role is `role` (ODM takes control points in gcp_list.txt; check points go to a second
// file of the same format).
void write_odm_gcp_list(const std::filesystem::path& path, const GcpSet& surveyed, GcpRole role,
                        const std::vector<Observation>& observations, const Frame& enu);

// What a flight needs from the world, as plain data (the cli fills it from a built scene).
struct SurveyInputs {
  Frame frame;                        // local ENU of the scene
  const Mesh* ground = nullptr;       // true surface (closed solid), ENU metres
  GcpSet targets;                     // true target centres
  Ring extent, mask;                  // the scene's area and volume mask
  std::filesystem::path pov_include;  // the scene for POV-Ray
  double target_size_m = 1.0;         // target disc diameter (check points picked in ray-cast clouds)
  bool time_varying = false;          // the include has movers: each render declares its PitlabTime
  // The sun's direction (ENU unit vector towards it) at `t_s` after `start_utc` at the scene's
  // anchor, for effects.sun_motion; the cli fills it from scenes/sun.hpp.
  std::function<Eigen::Vector3d(const std::string& start_utc, double t_s)> sun_at{};
};

struct FlightResult {
  FlightPlan plan;
  Coverage coverage;
  double estimated_render_s = 0.0;    // at 10 us per pixel per core (measured, docs/simulation.md)
  RenderStats render;
  std::size_t observations = 0;
  std::size_t raycast_points = 0;
  std::vector<std::filesystem::path> files;
};

enum class FlightMode { PlanOnly, Render, Raycast };

// Plans the flight (writing DIR/plan.json), then in Raycast mode writes DIR/raycast.ply (the
// ray-cast point cloud of raycast.hpp, georeferencing error drawn for the scene's control
// points), or in Render mode renders the images, applies the effects and writes the dataset into DIR: images/*.jpg (EXIF), images.csv, gcps.csv (surveyed,
// with sigmas), gcp_list.txt and checkpoints.txt (OpenDroneMap), truth/poses.json,
// truth/targets.csv, flight.json (summary, seeds, versions, the flight file as read). Renders
// are cached by content hash in `render_cache` (empty: DIR/cache/render); flights that differ
// only in their noise draws share their renders through one cache (a sweep's repetitions).
FlightResult run_flight(const SurveyInputs& inputs, const FlightSpec& spec, const std::filesystem::path& dir, FlightMode mode,
                        const std::filesystem::path& render_cache = {});

}  // namespace pitlab::sim

// Flight plans: lawnmower (single grid or cross-hatch) photo flights from altitude and overlap, and
// the images' ground sampling, footprints and coverage.
//
// Frames and conventions: local ENU metres (the scene's frame); azimuths clockwise from north in
// degrees. A nadir camera looks straight down with the image top pointing along the flight line, so
// the image width (the sensor's long side for the presets) lies across track:
//   swath (across track)       W = h x sensor_width / focal
//   footprint (along track)    L = h x sensor_height / focal
//   line spacing               s = W (1 - side_overlap)
//   trigger distance           b = L (1 - forward_overlap), or b = speed / trigger_rate
// with h the height above the ground (the standard photogrammetric block relations, e.g. Kraus,
// Photogrammetry vol. 1, ch. 4; seed 000 flies 150 m AGL with 50 m line spacing at 60 % overlap).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/config.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/pose.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/sim/camera_model.hpp"

namespace pitlab::sim {

enum class Platform { Multirotor, FixedWing };
enum class Pattern { Grid, DoubleGrid };

// Video: frames at `fps` along a polyline path at `speed_mps`, each looking along a fixed
// direction (azimuth, elevation above the horizon) or at a fixed point. Seed 003 films a rock face
// at 12 fps from 25-30 m with a 640 x 480 camera (preset video_640).
struct VideoOptions {
  bool enabled = false;
  double fps = 12.0;
  std::vector<Eigen::Vector3d> path_m;   // ENU waypoints
  std::optional<Eigen::Vector3d> look_at_m;
  double look_azimuth_deg = 0.0, look_elevation_deg = 0.0;
};

struct PlanOptions {
  std::string area = "extent";        // "extent" or "mask" of the scene, or explicit vertices below
  Ring area_vertices;                 // when given
  double altitude_agl_m = 40.0;       // height above the datum or, terrain-following, the ground
  bool terrain_following = false;
  std::optional<double> datum_m;      // default: the mean ground height over the area
  double forward_overlap = 0.8, side_overlap = 0.7;
  std::optional<double> trigger_rate_hz;  // instead of forward_overlap: b = speed / rate
  double speed_mps = 5.0;
  double direction_deg = 0.0;         // azimuth of the flight lines
  Pattern pattern = Pattern::Grid;
  double oblique_pitch_deg = 0.0;     // camera tilted forward off nadir
  Platform platform = Platform::Multirotor;
  double fixed_wing_pitch_deg = 3.0;  // nose-up cruise attitude: the body-fixed camera looks aft
  VideoOptions video;                 // `video:` instead of the lawnmower keys
  Location where;                     // the node, for errors found while planning
};

// Reads the `plan` node: the lawnmower keys, or `video: {fps, speed_mps, path_m, look_at_m |
// look_azimuth_deg + look_elevation_deg}`. Throws InputError naming the field (overlap outside [0, 0.95), ...).
PlanOptions parse_plan(const ConfigNode& node);

// One exposure: its true pose and the attitude angles that describe it.
struct Shot {
  std::string name;   // IMG_0001.jpg, ...
  int line = 0;       // flight line index (cross-hatch lines continue the count)
  double time_s = 0.0;
  Pose pose;          // true camera pose in ENU
  double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;  // camera attitude (see attitude_of)
};

struct FlightPlan {
  Camera camera;                      // intrinsics at the render scale
  SensorModel sensor;
  double scale = 1.0;
  std::vector<Shot> shots;
  Ring area;                          // ENU
  double datum_m = 0.0;               // ground reference of the altitude
  double gsd_m = 0.0;                 // nadir GSD at altitude_agl_m above flat ground (full resolution)
  double rendered_gsd_m = 0.0;        // the same at the render scale
  double swath_m = 0.0, footprint_along_m = 0.0, line_spacing_m = 0.0, trigger_distance_m = 0.0;
  double forward_overlap = 0.0, side_overlap = 0.0;  // as flown (forward from the trigger rate if given)
  double length_m = 0.0, duration_s = 0.0;
  int lines = 0;
  double video_range_m = 0.0;         // video: mean distance to the surface along the central rays
};

// Camera attitude as yaw (heading of the image top, clockwise from north), pitch (tilt of the
// viewing direction from nadir towards the image top, degrees) and roll (about the viewing axis),
// the Tait-Bryan z-y-x sequence applied to a nadir camera whose image top points north.
Eigen::Matrix3d world_from_camera(double yaw_deg, double pitch_deg, double roll_deg);

// The plan over `area` (ENU ring) with the ground from `ground`. Throws InputError at
// options.where when the flight cannot work (altitude below the highest terrain, ...).
FlightPlan plan_flight(const PlanOptions& options, const CameraChoice& camera, const Ring& area, const RayCaster& ground);

// Where a shot's image corners meet the ground (ray cast; the datum plane where a ray misses).
Ring footprint(const Shot& shot, const Camera& camera, const RayCaster& ground, double datum_m);

// Fractions of the area's ground seen by at least 1, 2 and 3 images, on a grid of about `samples`
// points (projection into each image; occlusion ignored).
struct Coverage {
  double at_least_1 = 0.0, at_least_2 = 0.0, at_least_3 = 0.0;
  int samples = 0;
};
Coverage coverage(const FlightPlan& plan, const RayCaster& ground, int samples = 10000);

}  // namespace pitlab::sim

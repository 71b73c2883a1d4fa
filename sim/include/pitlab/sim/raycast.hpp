// The fast path for large sweeps: point clouds sampled from the true surface by ray casting (core
// RayCaster, a CGAL AABB tree), with no rendering and no reconstruction, perturbed by a stated
// error model; and terrestrial laser scans from a ground station.
//
// Photogrammetric error model (the normal case of stereo photogrammetry, e.g. Kraus,
// Photogrammetry vol. 1, sec. 4.3; the same relation the seeds' 0.25-0.5 x GSD plan and 0.5-1 x GSD
// height accuracies reflect):
//   - each image samples the surface along its pixel rays every `spacing_px` pixels, and keeps
//     the points it is the nearest camera to (horizontally) among the cameras that see them (the
//     reference view of dense matching), so the ground is sampled once at about
//     (spacing_px x GSD)^-2 points per m^2, vertical walls included where oblique rays reach them;
//   - a point is kept when at least `min_views` images see it (in the image and unoccluded);
//   - its error along the reference camera's ray is sigma_d = D^2 / (B f) x sigma_px, with D the
//     distance from that camera, f the focal length in pixels and B the longest baseline to another
//     camera that sees it (the depth error of a stereo pair: it grows with the square of the
//     distance and shrinks with the base); across the ray sigma_c = D / f x sigma_px per axis;
//   - a georeferencing error common to the whole cloud: a translation drawn from the GCP survey
//     noise averaged over the n control points, (sigma_h, sigma_h, sigma_v) / sqrt(n) (a 7-parameter
//     fit to n points determines its translation to about that; rotation and scale errors are
//     neglected).
// Assumptions: matching succeeds everywhere (texture is ignored), errors are Gaussian and
// independent between points (real dense matching correlates neighbours), no blunders. Validating
// the model against the full render-and-reconstruct pipeline is a later issue's work.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pitlab/core/gcp.hpp"
#include "pitlab/core/point_cloud.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/sim/flight.hpp"
#include "pitlab/sim/noise.hpp"

namespace pitlab::sim {

struct RaycastOptions {
  double spacing_px = 2.0;        // sample every spacing_px pixels (dense matching at half resolution: 2)
  double matching_sigma_px = 0.3; // image measurement precision
  int min_views = 2;
  int control_points = 0;         // n for the georeferencing error; 0 = no georeferencing error
  SurveyNoise survey;             // the GCP sigmas it is drawn from
  std::uint64_t seed = 1;
};

// The cloud in the plan's frame (ENU metres), with fields "sigma_depth_m", "views" and
// "true_x/y/z" (the sampled surface point before noise) so that errors can be checked point by
// point. The georeferencing translation is returned in `georef_offset_m`.
PointCloud raycast_cloud(const FlightPlan& plan, const RayCaster& ground, const RaycastOptions& options, const Frame& frame,
                         Eigen::Vector3d* georef_offset_m = nullptr);

// Check points as a survey measures them in a ray-cast cloud: each check target's position in the
// cloud is taken as the mean error (position - true position) of the cloud's points within
// radius_m of it horizontally (where an operator picks the target's centre, so the cloud's
// georeferencing offset and its averaged noise), against the target's surveyed position
// (survey_targets, noise.hpp). error = in cloud - surveyed, ENU metres. Targets with no point
// within radius_m are left out.
struct CloudCheckPoint {
  std::string id;
  Eigen::Vector3d error = Eigen::Vector3d::Zero();
  std::size_t points = 0;
};
std::vector<CloudCheckPoint> cloud_check_points(const PointCloud& cloud, const GcpSet& truth, const GcpSet& surveyed, double radius_m);

// A terrestrial laser scan: rays from `station` over an azimuth/elevation grid, the first surface
// hit within [min_range_m, max_range_m], range noise sigma_range_m (a Riegl VZ-4000, seed 001's
// reference scanner, is specified at 15 mm accuracy) and angular noise. Occlusion comes from the
// ray casting itself.
struct ScanOptions {
  Eigen::Vector3d station = Eigen::Vector3d::Zero();  // ENU metres (scanner origin)
  double azimuth_from_deg = 0.0, azimuth_to_deg = 360.0;
  double elevation_from_deg = -60.0, elevation_to_deg = 30.0;
  double step_deg = 0.1;
  double min_range_m = 1.0, max_range_m = 1000.0;
  double sigma_range_m = 0.015, sigma_angle_deg = 0.0005;
  std::uint64_t seed = 1;
};
// Fields: "range_m" (measured), "sensor_x/y/z" (the station) and "true_x/y/z".
PointCloud laser_scan(const RayCaster& ground, const ScanOptions& options, const Frame& frame);

}  // namespace pitlab::sim

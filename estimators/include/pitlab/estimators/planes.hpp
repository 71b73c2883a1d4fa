// Local plane fits of a point cloud and the rock-mass orientation measures derived from them:
// dip / dip direction / strike per point, the hue-saturation colouring of seed 003
// (003_a8feef27fab69d1b.txt: McLeod, Samson, Labrie et al., hue = strike, saturation = dip), and
// joint sets found as clusters of plane poles with Fisher (1953) statistics.
//
// Plane fit (seed 003, after Mah et al. 2012): the least-squares plane through the points within
// `radius_m` of a centre, by PCA of their covariance about their mean; the normal is the eigenvector
// of the smallest eigenvalue l3 (l1 >= l2 >= l3), the fit's RMS is sqrt(l3 / n) (the RMS distance
// of the points from the plane); with s_i = sqrt(l_i), planarity (s2 - s3) / s1 and linearity
// (s1 - s2) / s1 (Demantke et al. 2011's dimensionality features) tell a plane from an edge. Orientation
// conventions: core/orientation.hpp. Frame: the cloud's (ENU metres; a projected frame works too,
// with azimuths then relative to grid north).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "pitlab/core/orientation.hpp"
#include "pitlab/core/point_cloud.hpp"

namespace pitlab::estimators {

struct PlaneFitOptions {
  double radius_m = 0.225;  // seed 003's dense sites used 22.5 cm, its sparse ones 75 cm
  int min_points = 10;
  std::string problem() const;
};

struct PlaneFit {
  std::uint32_t count = 0;  // points in the neighbourhood
  Eigen::Vector3d normal = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());  // unit, upward (n_z >= 0)
  Eigen::Vector3d centroid = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double rms_m = std::numeric_limits<double>::quiet_NaN();
  double planarity = std::numeric_limits<double>::quiet_NaN(), linearity = std::numeric_limits<double>::quiet_NaN();
  PlaneOrientation orientation{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  bool ok() const { return normal.allFinite(); }
};

// One fit per centre (NaN fields where fewer than min_points lie within the radius, or they lie on
// a line). InputError for bad options or non-finite cloud coordinates. Parallel (TBB).
std::vector<PlaneFit> fit_planes(const PointCloud& cloud, std::span<const Eigen::Vector3d> centres, const PlaneFitOptions& options);

// Seed 003's colouring: hue = strike (degrees), saturation = dip / 90, lightness 0.5 (HSL), as RGB.
Rgb8 orientation_colour(const PlaneOrientation& o);

// Joint sets as modes of the plane poles on the sphere (axial data: n and -n are one pole).
//   1. Seeds: the pole density is counted within `cone_deg` of each pole (of at most
//      `max_seed_poles` of them, evenly strided); the densest pole seeds a set, whose mean is
//      refined by mean shift (the Fisher mean of the poles within cone_deg, iterated), and the poles
//      within 2 cone_deg of it are removed before the next seed. Seeding stops at `max_sets` or when
//      the densest remaining pole has fewer than `min_fraction` of all poles in its cone.
//   2. Statistics: each pole joins the nearest set mean within cone_deg; per set the Fisher mean
//      direction, resultant length R of N unit poles, kappa = (N - 1) / (N - R) and the 95 % cone of
//      confidence alpha95 from cos(alpha95) = 1 - (N - R) / R ((1 / 0.05)^(1 / (N - 1)) - 1) (Fisher
//      1953; Fisher, Lewis & Embleton 1987, Statistical Analysis of Spherical Data, eq. 5.35), and the
//      RMS angle of the poles from the mean.
struct JointSetOptions {
  double cone_deg = 12.0;
  double min_fraction = 0.05;
  int max_sets = 8;
  std::size_t max_seed_poles = 4000;
  std::string problem() const;
};

struct JointSetEstimate {
  PlaneOrientation orientation;
  Eigen::Vector3d mean_normal = Eigen::Vector3d::Zero();  // unit, upward
  std::size_t count = 0;
  double fraction = 0.0;  // of all poles
  double kappa = 0.0, alpha95_deg = 0.0, rms_angle_deg = 0.0;
};

struct JointSetResult {
  std::vector<JointSetEstimate> sets;  // by decreasing count
  std::vector<int> membership;         // per pole: set index, -1 for none
};

JointSetResult joint_sets(std::span<const Eigen::Vector3d> poles, const JointSetOptions& options = {});

}  // namespace pitlab::estimators

// M3C2: signed distances between two point clouds along local surface normals, with a level of
// detection per point (Lague, Brodu & Leroux 2013, ISPRS J. Photogramm. Remote Sens. 82, "Accurate
// 3D comparison of complex topography with terrestrial laser scanner"), and the external-accuracy
// significance test and horizontal-change ratio of Kocak, Ozdas & Kirtiloglu 2025 (seed
// 002_3ed566cfbf11e0e8.txt, Eq. 5, 6 and 8).
//
// Per core point i (in the reference cloud's frame, metres):
//   1. normal n: PCA of the reference points within D/2 of i (the eigenvector of the smallest
//      eigenvalue of their covariance about their mean); with several scales D, the scale at which
//      the neighbourhood is most planar (smallest lambda_min / sum(lambda), Pauly et al. 2002's
//      surface variation; Lague et al. 2013 sec. 3.2 choose the "most planar" scale). n is oriented
//      by a rule the user picks: +Z, towards a point, or towards the sensor that measured the point.
//   2. in each cloud, the points inside the cylinder of diameter d along n through i, at most
//      max_depth along the axis on either side; their positions along the axis give a central value
//      (mean, or median), a spread sigma (sample standard deviation, or IQR / 1.349 with the median)
//      and a count n.
//   3. distance = central(compare) - central(reference): positive where the compared surface lies on
//      the normal's side (with +Z normals: above, i.e. deposition). The change vector is distance * n.
//   4. LoD95 = t (sqrt(sigma1^2 / n1 + sigma2^2 / n2) + reg), reg the registration error (Lague et
//      al. 2013 Eq. 1); significant when |distance| > LoD95 (the internal test, seed 002 Eq. 1).
//      t: by default the 97.5 % quantile of Student's t at Welch-Satterthwaite's degrees of freedom
//      (the spreads are estimated from n1 and n2 points; a 3 m cylinder at 1 m spacing holds 5-10,
//      where Lague et al.'s 1.96 held the truth at 92.7 % of 2.6 million core points of the ray-cast
//      pit and Welch's t at 95.0 %, docs/change_detection.md); `lod_quantile = Normal` gives 1.96,
//      as Lague et al., CloudCompare and py4dgeo compute it (for comparisons with them).
//   5. external test (seed 002 Eq. 5-6): sigma_c^2 = nx^2 (sx1^2 + sx2^2) + ny^2 (sy1^2 + sy2^2) +
//      nz^2 (sz1^2 + sz2^2) from the check-point RMSE per axis of each epoch, sigma_cr^2 = sigma_c^2 +
//      sigma_xy^2 + sigma_z^2 with the RTK sigmas of the check points, T = c^2 / (3 sigma_cr^2),
//      significant when T > F(3, f1 + f2; 1 - alpha) with f1, f2 the numbers of check points.
//   6. c_xy = |distance| |n_xy| (the horizontal norm of the change vector) and c_ratio = c_xy /
//      distance (seed 002 Eq. 8). The ratio carries the distance's sign: in [0, 1] where the compared
//      surface moved out along the normal, in [-1, 0] where it moved back; |c_ratio| = 1 for change
//      along a horizontal normal (the front or back of a block sliding horizontally), 0 for vertical
//      change on flat ground (excavation, deposition). Seed 002's profile bb' shows the opposite sign
//      on its spoil heap (negative ratios where the DoD is positive), which its normals' orientation
//      (not stated there) would explain; pitlab keeps one rule, ratio and distance of one sign.
// "Not enough points" is a result (NaN distance with a status), not a failure. All arithmetic is
// float64 about a local origin, so that UTM-sized coordinates lose no precision.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pitlab/core/point_cloud.hpp"

namespace pitlab::estimators {

enum class NormalOrientation : std::uint8_t {
  Up,            // n_z >= 0
  TowardsPoint,  // (point - core) . n >= 0
  Sensor,        // towards the sensor position of the nearest reference point (fields sensor_x/y/z)
};

enum class CentralValue : std::uint8_t { Mean, Median };
enum class LodQuantile : std::uint8_t { Welch, Normal };

// The registration's uncertainty as M3C2-EP propagates it (Winiwarter, Anders, Schroeder & Hoefle
// 2021, ISPRS J. Photogramm. Remote Sens. 178, "M3C2-EP: Pushing the limits of 3D topographic
// point cloud change detection by error propagation"): the covariance of a small rigid
// correction [omega (rad), t (m)] of the compared cloud about `centre` (icp.hpp's convention; a
// georeferencing's datum sigma is its translation block alone), the two epochs' added when each
// has its own. At a core point p with normal n the distance moves by a . x for a correction x,
// a = [(p - centre) x n, n], so its registration variance is a^T C a; the interval is then
//   LoD95_EP = t sqrt(sigma1^2 / n1 + sigma2^2 / n2 + a^T C a),
// the variances in quadrature (Lague et al.'s reg adds linearly), t the 97.5 % quantile of
// Student's t at Welch-Satterthwaite's degrees of freedom (the spreads are estimated from n1, n2
// points, a^T C a is stated): 1.96 for many points, 2.2-2.6 for the 5-10 points a cylinder holds
// at 1 m spacing, where 1.96 covered 93 % (docs/sweeps.md); with lod_quantile Normal, 1.96. Not propagated here: the
// points' own measurement covariances (M3C2-EP's other half); the spread terms stand for them.
struct RegistrationCovariance {
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};

struct M3C2Options {
  std::vector<double> normal_scales_m = {1.0};  // D, neighbourhood diameters; several: the most planar is used
  double projection_scale_m = 1.0;              // d, the cylinder's diameter
  double max_depth_m = 10.0;                    // the cylinder's half length along the normal
  CentralValue central = CentralValue::Mean;
  NormalOrientation orientation = NormalOrientation::Up;
  Eigen::Vector3d orientation_point = Eigen::Vector3d::Zero();  // for TowardsPoint
  int min_normal_points = 3;                    // fewer within D/2: no normal
  int min_cylinder_points = 5;                  // fewer in a cylinder: no distance (sigma is then unreliable)
  double registration_error_m = 0.0;            // reg in the LoD
  LodQuantile lod_quantile = LodQuantile::Welch;  // the LoD's multiplier: Student's t (Welch) or 1.96
  std::optional<RegistrationCovariance> registration;  // gives LoD95_EP beside LoD95
  std::string problem() const;                  // empty when usable
};

// Check-point accuracy of one epoch's georeferencing: RMSE per axis and the number of check points
// (pitlab georef writes them as check_accuracy in georef.json).
struct CheckPointAccuracy {
  double rmse_x_m = 0.0, rmse_y_m = 0.0, rmse_z_m = 0.0;
  int count = 0;
};

struct ExternalAccuracy {
  CheckPointAccuracy reference, compared;
  double rtk_sigma_xy_m = 0.03, rtk_sigma_z_m = 0.05;  // seed 002: network RTK (TUSAGA-Aktif), Bakici 2017
  double alpha = 0.05;
  std::string problem() const;
  // F(3, f1 + f2; 1 - alpha), the test's critical value (Boost.Math).
  double critical_value() const;
};

enum class M3C2Status : std::uint8_t {
  Ok = 0,
  NoNormal = 1,        // fewer than min_normal_points reference points within D/2, a degenerate neighbourhood,
                       // or (sensor orientation) no finite sensor position
  FewReference = 2,    // fewer than min_cylinder_points reference points in the cylinder
  FewCompared = 3,     // fewer than min_cylinder_points compared points in the cylinder
};
const char* to_string(M3C2Status s);

// One core point's result. Values that could not be computed are NaN (counts 0).
struct M3C2Point {
  M3C2Status status = M3C2Status::NoNormal;
  Eigen::Vector3d normal = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double normal_scale_m = std::numeric_limits<double>::quiet_NaN();
  double distance_m = std::numeric_limits<double>::quiet_NaN();
  double lod95_m = std::numeric_limits<double>::quiet_NaN();
  double sigma1_m = std::numeric_limits<double>::quiet_NaN(), sigma2_m = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t n1 = 0, n2 = 0;
  bool significant = false;
  // With M3C2Options::registration (NaN / false without).
  double sigma_reg_m = std::numeric_limits<double>::quiet_NaN();
  double lod95_ep_m = std::numeric_limits<double>::quiet_NaN();
  bool significant_ep = false;
  // The external test (NaN / false when it was not requested).
  double t_external = std::numeric_limits<double>::quiet_NaN();
  double sigma_cr_m = std::numeric_limits<double>::quiet_NaN();
  bool significant_external = false;
  double c_xy_m = std::numeric_limits<double>::quiet_NaN();
  double c_ratio = std::numeric_limits<double>::quiet_NaN();  // NaN where the distance is 0
};

struct M3C2Summary {
  std::size_t core_points = 0, computed = 0;
  std::size_t no_normal = 0, few_reference = 0, few_compared = 0;
  std::size_t significant = 0, significant_external = 0;
  double median_distance_m = std::numeric_limits<double>::quiet_NaN();
  double median_lod95_m = std::numeric_limits<double>::quiet_NaN();
  double f_critical = std::numeric_limits<double>::quiet_NaN();  // of the external test, if run
};

// M3C2 at every core point. Clouds in different frames, non-finite coordinates or bad options
// throw InputError; `external` may be null (no external test). Parallel over core points (TBB).
std::vector<M3C2Point> m3c2(const PointCloud& reference, const PointCloud& compared, std::span<const Eigen::Vector3d> core_points,
                            const M3C2Options& options, const ExternalAccuracy* external = nullptr);
M3C2Summary summarise(std::span<const M3C2Point> results, const ExternalAccuracy* external = nullptr);

// Core points from the reference cloud: every point; a subsample keeping at most one point per cube
// of `spacing_m` (the one nearest the cube's centre, so the choice does not depend on point order);
// or a horizontal grid of `spacing_m` cells, one core point per occupied cell at the cell centre
// with the mean height of the cell's points (a DEM-like layout for maps).
enum class CoreLayout : std::uint8_t { All, Subsample, Grid };
std::vector<Eigen::Vector3d> core_points(const PointCloud& reference, CoreLayout layout, double spacing_m = 0.0);

// The results as a cloud CloudCompare opens: positions = core points, normals, and scalar fields
// distance_m, lod95_m, sigma1_m, sigma2_m, n1, n2, significant (0/1), normal_scale_m, status, c_xy_m,
// c_ratio; with the external test t_external, sigma_cr_m, significant_external; with a
// registration covariance sigma_reg_m, lod95_ep_m, significant_ep.
PointCloud m3c2_cloud(std::span<const Eigen::Vector3d> core_points, std::span<const M3C2Point> results, const Frame& frame,
                      bool with_external, bool with_registration = false);

}  // namespace pitlab::estimators

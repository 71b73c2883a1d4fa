// Rigid ICP between two survey epochs: the transform ref_from_mov that puts the moving cloud onto
// the reference, estimated on the unchanged ("rigid") part only, as the mine-volume method of seed
// 000 requires (its epochs differ by a georeferencing offset; the excavation must be rejected, not
// aligned: a non-rigid alignment would hide the change that is to be measured).
//
// Method (Besl & McKay 1992 point-to-point; Chen & Medioni 1992 point-to-plane):
//   1. Both clouds are subsampled (random, or one point per voxel) and shifted to a local origin
//      (the reference sample's centroid) so that UTM-sized coordinates keep full float64 precision.
//      The moving sample is `sample_fraction` of the moving cloud (seed 000 uses 1 %); the
//      reference sample is `reference_ratio` times larger, so that nearest neighbours lie close.
//   2. Reference normals by PCA of the k nearest neighbours (nanoflann k-d tree).
//   3. Each iteration pairs every moving sample point with its nearest reference point, drops pairs
//      beyond the current maximum correspondence distance, sorts the residuals (point-to-plane
//      distance, or Euclidean distance for point-to-point) and keeps the best fraction: a fixed
//      `overlap`, or the overlap xi estimated by trimmed ICP (Chetverikov, Stepanov & Krsek 2005,
//      "Robust Euclidean alignment of 3D point sets: the trimmed iterative closest point
//      algorithm"), which minimises e(xi) / xi^(1 + lambda), lambda = 2, e the trimmed mean
//      squared residual, over xi in [min_overlap, 1]. That estimate errs low with noisy points
//      (74 % kept of a pair whose unchanged share is 89 %), so with the overlap estimated and no
//      distance schedule, a last point-to-plane stage keeps every pair within 3 robust sigmas
//      (1.4826 x the median absolute residual of all pairs) instead.
//   4. The update is the closed-form Umeyama similarity (point-to-point; Eigen::umeyama) or the
//      linearised point-to-plane least squares for a small rotation about the local origin and a
//      translation (and a scale, if enabled), solved through Eigen's LDLT.
//   5. An iteration whose update is below both tolerances ends the current stage of the distance
//      schedule; the last stage's end is convergence. The first convergence is reached on a
//      random 10,000 of the sample points (coarse phase), the rest on the whole sample.
//
// Outcomes are data (IcpResult::converged and status): too little overlap, a degenerate geometry
// (a plane constrains only 3 of the 6 parameters) or no convergence in max_iterations never look
// like success. Bad input (too few points, non-finite coordinates, different frames, invalid
// options) throws pitlab::InputError.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/point_cloud.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/raster.hpp"
#include "pitlab/core/transform.hpp"
#include "pitlab/estimators/variogram.hpp"

namespace pitlab::estimators {

enum class IcpMetric { PointToPoint, PointToPlane };
const char* to_string(IcpMetric m);  // "point-to-point", "point-to-plane"

struct IcpOptions {
  IcpMetric metric = IcpMetric::PointToPlane;
  // Fraction of pairs kept each iteration (the best ones). 0: estimated per iteration by trimmed
  // ICP's objective; 1: untrimmed (every pair within the distance cap counts).
  double overlap = 0.0;
  double min_overlap = 0.4;  // lower bound of the estimated overlap, and of the accepted final overlap
  // Maximum correspondence distance per stage (metres, decreasing); empty: no cap (trimming alone).
  // It caps the residual: the Euclidean distance for point-to-point, the plane distance for
  // point-to-plane (whose nearest neighbour may then lie up to cap + 3 reference sample spacings
  // away along the plane).
  std::vector<double> max_distance_m;
  int max_iterations = 100;  // over all stages
  // A stage ends when an update moves the inliers' centroid less than this and rotates less than
  // this (1e-4 degrees is 0.35 mm at 200 m), or (point-to-plane) less than half the estimate's own
  // sigma: noisy points re-paired each iteration make the estimate jitter by about its precision.
  double tolerance_translation_m = 1e-4;
  double tolerance_rotation_deg = 1e-4;
  bool estimate_scale = false;  // a 7th parameter; off for epochs of one survey (a scale would absorb change)
  // Moving points used only inside this polygon (the stable area outside a mine's contour, say)
  // and, with stable_mask, only on its cells > 0 (a map of the ground left unchanged, in the clouds'
  // frame; a point off the raster is not stable). Change the ICP pairs with pulls the alignment
  // by a bias that no residual-based sigma states, so epochs of a worked site align on stable ground.
  std::optional<Polygon> stable_area;
  std::optional<Raster> stable_mask;
  // Subsampling. Random unless voxel_m > 0 (then one point per voxel, the first in input order).
  double sample_fraction = 0.01;
  std::size_t min_sample = 100000;  // moving sample at least this (or the whole cloud)
  std::size_t max_sample = 500000;  // and at most this
  double reference_ratio = 3.0;     // reference sample size / moving sample size
  // Coarse phase: iterate on this many of the sample points until converged, then on all
  // (0: off). Cuts the cost of a large sample to that of its last few iterations.
  std::size_t coarse_sample = 10000;
  double voxel_m = 0.0;
  int normal_neighbours = 12;
  // With the overlap estimated and no distance schedule: a gross phase first, untrimmed pairs
  // within a cap halved at each convergence down to the noise, then trimming (icp.cpp). Trimming
  // while the clouds are metres apart keeps the pairs that already agree and loses the motion.
  bool gross_phase = true;
  // Anderson acceleration over the last this many steps (0: plain ICP). A terraced pit seen from
  // one station turns about its vertical almost freely, and plain ICP then converges linearly,
  // in hundreds of iterations (icp.cpp; Pavlov et al. 2018). Not with estimate_scale.
  int anderson_memory = 5;
  // Covariance allowing for spatially correlated residuals (point-to-plane; see IcpResult::
  // covariance): the inliers' residuals averaged on about this many grid cells over their
  // horizontal extent give the variogram, with this many spherical ranges (1 or 2). Off: the
  // covariance of independent residuals only.
  bool correlated_covariance = true;
  int correlation_cells = 2500;
  int correlation_ranges = 2;
  std::uint64_t seed = 1;  // subsampling
  Similarity3 initial;     // ref_from_mov to start from
  int histogram_bins = 40;

  // Empty if usable, else the first broken rule naming the option.
  std::string problem() const;
};

// The six parameters of a rigid transform ref = R mov + t, R = Rz(kappa) Ry(phi) Rx(omega)
// (rotations about the frame's x, y, z axes, degrees), t in metres.
struct RigidParameters {
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();  // omega, phi, kappa
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
};
RigidParameters rigid_parameters(const Similarity3& t);
Similarity3 rigid_transform(const RigidParameters& p);

struct IcpIteration {
  int iteration = 0;
  int stage = 0;
  double max_distance_m = 0.0;  // infinity when uncapped
  std::size_t points = 0;       // moving sample points paired (the coarse phase uses a subset)
  std::size_t pairs = 0;        // within the distance cap
  std::size_t inliers = 0;      // kept after trimming
  double overlap = 0.0;         // inliers / moving sample
  double rmse_m = 0.0;          // of the inliers before this iteration's update
  double step_translation_m = 0.0;
  double step_rotation_deg = 0.0;
  bool accelerated = false;     // paired at an Anderson-accelerated pose (IcpOptions::anderson_memory)
};

struct Histogram {
  double lower = 0.0, bin_width = 0.0;  // bin i covers [lower + i w, lower + (i + 1) w)
  std::vector<std::size_t> counts;
};

struct IcpResult {
  bool converged = false;
  std::string status = "not run";  // "converged", or why not
  Similarity3 ref_from_mov;
  int iterations = 0;
  int accelerations_rejected = 0;   // accelerated poses that were worse and replaced by the plain step
  std::size_t moving_sample = 0, reference_sample = 0;
  std::size_t stable_points = 0;    // moving points on the stable ground (all of them without one)
  double inlier_rmse_m = 0.0;       // point-to-plane or Euclidean residuals of the final inliers
  double inlier_fraction = 0.0;     // final inliers / moving sample
  double overlap = 0.0;             // moving sample points with a reference point within the support distance
  // Covariance of a small correction [omega_x, omega_y, omega_z (rad), t_x, t_y, t_z (m)] of the
  // result, the rotation about `centre` (the final inliers' centroid, reference frame).
  //
  // `covariance_independent` is sigma0^2 (J^T J)^-1, sigma0 from the inlier residuals: right for
  // independent residuals, too small for a photogrammetric cloud, whose errors are correlated
  // over metres to tens of metres (a pit's ray-cast DoD held its +-1.96 sigma in 9 of 15 runs).
  // `covariance` allows for that correlation by the sandwich form of least squares,
  //   C = (J^T J)^-1 J^T Sigma J (J^T J)^-1,
  // with Sigma the residuals' covariance: a nugget (independent per point) plus the spherical
  // components of the inlier residuals' variogram (variogram.hpp; measured on their means over a
  // grid of about `correlation_cells` cells, so ranges shorter than a cell count as nugget),
  // J^T Sigma J summed over pairs of cells with each cell's rows of J added up. It reduces to
  // the independent form when no correlation is found: a permutation test (block means' ANOVA F
  // at 2, 4 and 8 cells and 1 - Geary's c, against 99 shuffles of the cells' means, p < 0.05)
  // decides, since a weak long range fitted to independent scatter would inflate an offset's
  // variance many times (docs/point_clouds.md). Not modelled: error correlated over more
  // than the overlap (the fit absorbs it: a tilt or offset of the whole cloud is the transform
  // itself) and point-to-point residuals (three per pair; there `covariance` is the independent
  // one). `correlation` says what was found.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> covariance_independent = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_rotation_deg = Eigen::Vector3d::Zero();  // from `covariance`
  Eigen::Vector3d sigma_translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_rotation_independent_deg = Eigen::Vector3d::Zero();  // from `covariance_independent`
  Eigen::Vector3d sigma_translation_independent_m = Eigen::Vector3d::Zero();
  struct Correlation {
    bool modelled = false;
    std::string note;                   // what was done, or why not
    double cell_m = 0.0;                // grid cell of the residual means
    std::size_t cells = 0;              // cells with inliers
    double residual_variance_m2 = 0.0;  // sigma0^2
    double nugget_m2 = 0.0;             // its independent part per point
    std::vector<SphericalComponent> components;  // its correlated part (ranges beyond a cell)
    // Independent residuals that would give t_z's variance: inliers x var_independent / var.
    double effective_residuals = 0.0;
  } correlation;
  Histogram residuals;  // signed residuals of every pair at the result, metres; the end bins hold the tails
  std::vector<IcpIteration> log;
  double seconds = 0.0;  // wall time of icp(), subsampling included
};

IcpResult icp(const PointCloud& reference, const PointCloud& moving, const IcpOptions& options = {});

// ref_from_mov applied to every point (and normal) of `cloud`, which keeps its frame.
void transform_cloud(const Similarity3& t, PointCloud& cloud);

}  // namespace pitlab::estimators

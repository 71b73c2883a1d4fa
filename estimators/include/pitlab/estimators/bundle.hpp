// Bundle adjustment: camera poses, 3D points and (optionally) the camera's intrinsics refined
// together by minimising the reprojection error with Ceres (Triggs et al., "Bundle adjustment: a
// modern synthesis", 2000). One camera model shared by all images (a survey flies one camera).
//
// Residual per observation: measured pixel - project(camera, cam_from_world * X), the Brown-Conrady
// model of core/camera.hpp (k1, k2, k3, p1, p2). Robust loss with scale `loss_px` (pixels): Cauchy
// by default (wrong matches lose their influence as they grow: it survives 20 % outliers in the
// tests), Huber (linear growth) or none. Solver: Ceres' Schur
// complement solvers (DENSE_SCHUR up to 50 images, SPARSE_SCHUR up to 1000, ITERATIVE_SCHUR with
// the SCHUR_JACOBI preconditioner above).
// Point priors (surveyed GCPs) enter the same way and can hold the gauge too (>= 3, not collinear).
// Gauge: the poses listed in `fixed_images` are held (two fix the frame and the scale), or camera
// centre priors (GNSS positions with their standard deviations, in the world frame) fix it: a
// residual (centre - prior) / sigma per axis, with the same robust loss type at 3 sigma, so that a
// GNSS blunder cannot drag the block (the "GNSS-assisted" adjustment of Forstner & Wrobel,
// Photogrammetric Computer Vision, 2016, sec. 15.4). Without either the problem is singular.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <set>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/pose.hpp"

namespace pitlab::estimators {

struct Observation2D {
  int image = 0, point = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

// A measured camera centre (e.g. GNSS antenna position corrected to the camera), world frame, m.
struct CentrePrior {
  int image = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Ones();  // standard deviation per axis
};

// A surveyed 3D point (a GCP whose image observations are among the observations of `point`):
// the GCP-constrained adjustment of Metashape or OpenMVG, (X - surveyed) / sigma per axis.
struct PointPrior {
  int point = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Ones();
};

struct BundleProblem {
  Camera camera;
  std::vector<Pose> poses;
  std::vector<Eigen::Vector3d> points;
  std::vector<Observation2D> observations;
  std::vector<CentrePrior> centre_priors;
  std::vector<PointPrior> point_priors;
};

enum class RobustLoss { None, Huber, Cauchy };

struct BundleOptions {
  RobustLoss loss = RobustLoss::Cauchy;
  double loss_px = 1.0;             // scale of the robust loss
  // The image coordinates' sigma, px: the observations' weight against the priors' (whose sigmas
  // are their own). 1 px (the default, Metashape's default tie-point accuracy) weighs them below
  // their typical 0.1-0.3 px residuals; GCP-BA can set a first adjustment's a-posteriori sigma
  // (georef.hpp reweight_images).
  double image_sigma_px = 1.0;
  bool refine_focal = false, refine_principal_point = false, refine_radial = false;  // radial: k1, k2
  // Gauge. A free network has 7 degrees of freedom: `fixed_images` hold their whole pose (frame),
  // and `scale_image`, when >= 0, holds only the largest component of its translation (scale), the
  // rest of its pose being adjusted. Holding two whole poses would over-constrain the gauge by 5
  // and lock in the error of their initial relative pose (COLMAP fixes the same 7: the first pose
  // and one translation coordinate of the second).
  std::set<int> fixed_images{0};
  int scale_image = -1;
  int max_iterations = 100;
  int threads = 0;                  // 0 = all cores
};

struct BundleReport {
  double initial_rmse_px = 0.0, final_rmse_px = 0.0;  // over all observations
  int iterations = 0;
  bool converged = false;
};

// Refines `problem` in place. Throws std::invalid_argument on an observation or prior of a missing
// image or point.
BundleReport bundle_adjust(BundleProblem& problem, const BundleOptions& options = {});

// The datum of an adjusted block and its uncertainty: the covariance of the 7-parameter
// similarity that best moves the true points onto the adjusted ones (the block's common error:
// where a surface made from these cameras sits, how it is tilted and scaled), from the
// adjustment's own covariance at its solution, (J^T W J)^-1 (Forstner & Wrobel 2016, sec. 4.2 and
// 15.4; the inverse is applied to 7 columns by a sparse LDL^T, never formed). The first
// `point_count` points of `problem` are the block's (e.g. its tie points, not the GCPs appended
// for the adjustment); `problem` must be at the solution of `bundle_adjust` with the same
// `options`. Weights: the priors' stated sigmas (centre and point priors are independent, as
// bundle.hpp's residuals assume: a GNSS bias common to a flight is not in them), and the image
// coordinates' a-posteriori sigma from the observations' residuals (observations beyond 3 loss
// scales left out). Where options.image_sigma_px (the weight the adjustment used) is not that
// a-posteriori sigma, the estimate is not the best-weighted one and its covariance is the
// sandwich H^-1 J^T D J H^-1 (H = J^T J with the adjustment's weights, D the whitened residuals'
// true variances): honest for the adjustment as run, not for a better-weighted one. Parameters [omega_x, omega_y, omega_z (rad, small rotation), t_x, t_y, t_z
// (m), ln s], the rotation about `centre_m`, position-vector sign (dX = omega x (X - centre) + t +
// s (X - centre)), in the problem's world frame. nullopt when the gauge is not held (no priors,
// no fixed poses: a singular system) or fewer than 3 points.
struct DatumCovariance {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  // the points' centroid, world frame
  Eigen::Matrix<double, 7, 7> covariance = Eigen::Matrix<double, 7, 7>::Zero();
  double image_sigma_px = 0.0;  // a-posteriori sigma of one image coordinate
  int points = 0, observations = 0;
};
std::optional<DatumCovariance> datum_covariance(const BundleProblem& problem, const BundleOptions& options, std::size_t point_count);

// Reprojection RMSE of the problem as it stands (pixels); observations behind the camera count
// as missing.
double reprojection_rmse(const BundleProblem& problem);

}  // namespace pitlab::estimators

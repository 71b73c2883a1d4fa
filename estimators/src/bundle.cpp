#include "pitlab/estimators/bundle.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>
#include <stdexcept>
#include <thread>

namespace pitlab::estimators {
namespace {

// Intrinsics block: fx, fy, cx, cy, k1, k2, k3, p1, p2.
struct Reprojection {
  Eigen::Vector2d measured;
  template <class T>
  bool operator()(const T* pose, const T* point, const T* k, T* residual) const {
    // pose: angle-axis (cam_from_world rotation) then translation: X_cam = R X + t.
    T p[3];
    ceres::AngleAxisRotatePoint(pose, point, p);
    p[0] += pose[3], p[1] += pose[4], p[2] += pose[5];
    if (p[2] <= T(0)) {
      residual[0] = residual[1] = T(0);
      return true;
    }
    const T x = p[0] / p[2], y = p[1] / p[2];
    const T r2 = x * x + y * y;
    const T radial = T(1) + k[4] * r2 + k[5] * r2 * r2 + k[6] * r2 * r2 * r2;
    const T xd = x * radial + T(2) * k[7] * x * y + k[8] * (r2 + T(2) * x * x);
    const T yd = y * radial + k[7] * (r2 + T(2) * y * y) + T(2) * k[8] * x * y;
    residual[0] = k[0] * xd + k[2] - T(measured.x());
    residual[1] = k[1] * yd + k[3] - T(measured.y());
    return true;
  }
};

// (centre - prior) / sigma, the centre of a pose block being -R^T t.
struct CentreResidual {
  Eigen::Vector3d prior, sigma;
  template <class T>
  bool operator()(const T* pose, T* residual) const {
    const T minus_aa[3] = {-pose[0], -pose[1], -pose[2]};
    T c[3];
    ceres::AngleAxisRotatePoint(minus_aa, pose + 3, c);
    for (int i = 0; i < 3; ++i) residual[i] = (-c[i] - T(prior[i])) / T(sigma[i]);
    return true;
  }
};

// (X - surveyed) / sigma.
struct PointResidual {
  Eigen::Vector3d prior, sigma;
  template <class T>
  bool operator()(const T* x, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = (x[i] - T(prior[i])) / T(sigma[i]);
    return true;
  }
};

std::array<double, 6> to_block(const Pose& p) {
  const Eigen::Matrix3d r = p.world_from_cam.transpose();  // cam_from_world
  const Eigen::Vector3d t = -r * p.centre;
  std::array<double, 6> b{};
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(r.data()), b.data());
  b[3] = t.x(), b[4] = t.y(), b[5] = t.z();
  return b;
}

Pose from_block(const std::array<double, 6>& b) {
  Eigen::Matrix3d r;
  ceres::AngleAxisToRotationMatrix(b.data(), ceres::ColumnMajorAdapter3x3(r.data()));
  Pose p;
  p.world_from_cam = r.transpose();
  p.centre = -r.transpose() * Eigen::Vector3d(b[3], b[4], b[5]);
  return p;
}

}  // namespace

double reprojection_rmse(const BundleProblem& pr) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& o : pr.observations) {
    const auto px = pr.camera.project(pr.poses[static_cast<std::size_t>(o.image)].cam_from_world_point(pr.points[static_cast<std::size_t>(o.point)]));
    if (!px) continue;
    sum += (*px - o.pixel).squaredNorm(), ++n;
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

BundleReport bundle_adjust(BundleProblem& pr, const BundleOptions& o) {
  for (const auto& ob : pr.observations)
    if (ob.image < 0 || ob.image >= static_cast<int>(pr.poses.size()) || ob.point < 0 || ob.point >= static_cast<int>(pr.points.size()))
      throw std::invalid_argument("bundle_adjust: an observation refers to a missing image or point");
  for (const auto& p : pr.centre_priors)
    if (p.image < 0 || p.image >= static_cast<int>(pr.poses.size()) || !(p.sigma_m.array() > 0).all())
      throw std::invalid_argument("bundle_adjust: a centre prior refers to a missing image or has a sigma <= 0");
  for (const auto& p : pr.point_priors)
    if (p.point < 0 || p.point >= static_cast<int>(pr.points.size()) || !(p.sigma_m.array() > 0).all())
      throw std::invalid_argument("bundle_adjust: a point prior refers to a missing point or has a sigma <= 0");
  BundleReport report;
  report.initial_rmse_px = reprojection_rmse(pr);
  std::vector<std::array<double, 6>> poses;
  for (const auto& p : pr.poses) poses.push_back(to_block(p));
  const Camera& c = pr.camera;
  std::array<double, 9> k{c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.distortion.k1, c.distortion.k2, c.distortion.k3, c.distortion.p1, c.distortion.p2};
  ceres::Problem problem;
  ceres::LossFunction* loss = o.loss == RobustLoss::Huber    ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(o.loss_px))
                              : o.loss == RobustLoss::Cauchy ? static_cast<ceres::LossFunction*>(new ceres::CauchyLoss(o.loss_px))
                                                             : nullptr;
  for (const auto& ob : pr.observations) {
    auto* cost = new ceres::AutoDiffCostFunction<Reprojection, 2, 6, 3, 9>(new Reprojection{ob.pixel});
    problem.AddResidualBlock(cost, loss, poses[static_cast<std::size_t>(ob.image)].data(), pr.points[static_cast<std::size_t>(ob.point)].data(), k.data());
  }
  // Priors are in units of sigma: the robust loss starts at 3 sigma.
  ceres::LossFunction* prior_loss = (pr.centre_priors.empty() && pr.point_priors.empty()) || o.loss == RobustLoss::None ? nullptr
                                    : o.loss == RobustLoss::Huber ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(3.0))
                                                                  : static_cast<ceres::LossFunction*>(new ceres::CauchyLoss(3.0));
  for (const auto& p : pr.centre_priors) {
    auto* cost = new ceres::AutoDiffCostFunction<CentreResidual, 3, 6>(new CentreResidual{p.centre, p.sigma_m});
    problem.AddResidualBlock(cost, prior_loss, poses[static_cast<std::size_t>(p.image)].data());
  }
  for (const auto& p : pr.point_priors) {
    auto* cost = new ceres::AutoDiffCostFunction<PointResidual, 3, 3>(new PointResidual{p.position, p.sigma_m});
    problem.AddResidualBlock(cost, prior_loss, pr.points[static_cast<std::size_t>(p.point)].data());
  }
  for (int i : o.fixed_images)
    if (i >= 0 && i < static_cast<int>(poses.size()) && problem.HasParameterBlock(poses[static_cast<std::size_t>(i)].data()))
      problem.SetParameterBlockConstant(poses[static_cast<std::size_t>(i)].data());
  if (o.scale_image >= 0 && o.scale_image < static_cast<int>(poses.size()) && !o.fixed_images.count(o.scale_image) &&
      problem.HasParameterBlock(poses[static_cast<std::size_t>(o.scale_image)].data())) {
    auto& b = poses[static_cast<std::size_t>(o.scale_image)];
    int largest = 3;
    for (int a = 4; a < 6; ++a)
      if (std::abs(b[static_cast<std::size_t>(a)]) > std::abs(b[static_cast<std::size_t>(largest)])) largest = a;
    problem.SetManifold(b.data(), new ceres::SubsetManifold(6, {largest}));
  }
  // Intrinsics: only the chosen ones vary (fx = fy for a square-pixel focal refinement).
  std::vector<int> fixed_k;
  for (int i = 0; i < 9; ++i) {
    const bool varies = (i < 2 && o.refine_focal) || (i >= 2 && i < 4 && o.refine_principal_point) || (i >= 4 && i < 6 && o.refine_radial);
    if (!varies) fixed_k.push_back(i);
  }
  if (problem.HasParameterBlock(k.data())) {
    if (fixed_k.size() == 9) problem.SetParameterBlockConstant(k.data());
    else problem.SetManifold(k.data(), new ceres::SubsetManifold(9, fixed_k));
  }
  ceres::Solver::Options so;
  // Schur complement solvers by size: the reduced camera system is dense and small up to ~50
  // images, sparse (banded by the flight lines) up to a thousand or so, and beyond that its
  // factorisation costs more than preconditioned conjugate gradients (Agarwal et al., "Bundle
  // adjustment in the large", ECCV 2010).
  so.linear_solver_type = pr.poses.size() > 1000 ? ceres::ITERATIVE_SCHUR
                          : pr.poses.size() > 50 ? ceres::SPARSE_SCHUR
                                                 : ceres::DENSE_SCHUR;
  if (so.linear_solver_type == ceres::ITERATIVE_SCHUR) so.preconditioner_type = ceres::SCHUR_JACOBI;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  for (std::size_t i = 0; i < poses.size(); ++i) pr.poses[i] = from_block(poses[i]);
  pr.camera.fx_px = k[0], pr.camera.fy_px = k[1], pr.camera.cx_px = k[2], pr.camera.cy_px = k[3];
  pr.camera.distortion = {k[4], k[5], k[6], k[7], k[8]};
  report.iterations = static_cast<int>(summary.iterations.size());
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.final_rmse_px = reprojection_rmse(pr);
  return report;
}

}  // namespace pitlab::estimators

#include "pitlab/estimators/bundle.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

namespace pitlab::estimators {
namespace {

// Intrinsics block: fx, fy, cx, cy, k1, k2, k3, p1, p2.
// In units of the image coordinates' sigma: (projected - measured) / sigma.
struct Reprojection {
  Eigen::Vector2d measured;
  double inverse_sigma = 1.0;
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
    residual[0] = (k[0] * xd + k[2] - T(measured.x())) * T(inverse_sigma);
    residual[1] = (k[1] * yd + k[3] - T(measured.y())) * T(inverse_sigma);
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

namespace {

void check_problem(const BundleProblem& pr) {
  for (const auto& ob : pr.observations)
    if (ob.image < 0 || ob.image >= static_cast<int>(pr.poses.size()) || ob.point < 0 || ob.point >= static_cast<int>(pr.points.size()))
      throw std::invalid_argument("bundle_adjust: an observation refers to a missing image or point");
  for (const auto& p : pr.centre_priors)
    if (p.image < 0 || p.image >= static_cast<int>(pr.poses.size()) || !(p.sigma_m.array() > 0).all())
      throw std::invalid_argument("bundle_adjust: a centre prior refers to a missing image or has a sigma <= 0");
  for (const auto& p : pr.point_priors)
    if (p.point < 0 || p.point >= static_cast<int>(pr.points.size()) || !(p.sigma_m.array() > 0).all())
      throw std::invalid_argument("bundle_adjust: a point prior refers to a missing point or has a sigma <= 0");
}

// The Ceres problem of a bundle adjustment over parameter blocks it owns (poses as angle-axis +
// translation, the problem's points, the intrinsics k), with the gauge and the intrinsics held as
// `o` says; the residual blocks' ids, observations in order, then the priors.
struct CeresBundle {
  std::vector<std::array<double, 6>> poses;
  std::vector<Eigen::Vector3d> points;
  std::array<double, 9> k{};
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> observation_blocks, prior_blocks;

  CeresBundle(const BundleProblem& pr, const BundleOptions& o) : points(pr.points) {
    for (const auto& p : pr.poses) poses.push_back(to_block(p));
    const Camera& c = pr.camera;
    k = {c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.distortion.k1, c.distortion.k2, c.distortion.k3, c.distortion.p1, c.distortion.p2};
    if (!(o.image_sigma_px > 0)) throw std::invalid_argument("bundle_adjust: image_sigma_px must be > 0");
    const double scale = o.loss_px / o.image_sigma_px;  // the loss's scale in the residuals' units
    ceres::LossFunction* loss = o.loss == RobustLoss::Huber    ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(scale))
                                : o.loss == RobustLoss::Cauchy ? static_cast<ceres::LossFunction*>(new ceres::CauchyLoss(scale))
                                                               : nullptr;
    for (const auto& ob : pr.observations) {
      auto* cost = new ceres::AutoDiffCostFunction<Reprojection, 2, 6, 3, 9>(new Reprojection{ob.pixel, 1.0 / o.image_sigma_px});
      observation_blocks.push_back(
          problem.AddResidualBlock(cost, loss, poses[static_cast<std::size_t>(ob.image)].data(), points[static_cast<std::size_t>(ob.point)].data(), k.data()));
    }
    // Priors are in units of sigma: the robust loss starts at 3 sigma.
    ceres::LossFunction* prior_loss = (pr.centre_priors.empty() && pr.point_priors.empty()) || o.loss == RobustLoss::None ? nullptr
                                      : o.loss == RobustLoss::Huber ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(3.0))
                                                                    : static_cast<ceres::LossFunction*>(new ceres::CauchyLoss(3.0));
    for (const auto& p : pr.centre_priors) {
      auto* cost = new ceres::AutoDiffCostFunction<CentreResidual, 3, 6>(new CentreResidual{p.centre, p.sigma_m});
      prior_blocks.push_back(problem.AddResidualBlock(cost, prior_loss, poses[static_cast<std::size_t>(p.image)].data()));
    }
    for (const auto& p : pr.point_priors) {
      auto* cost = new ceres::AutoDiffCostFunction<PointResidual, 3, 3>(new PointResidual{p.position, p.sigma_m});
      prior_blocks.push_back(problem.AddResidualBlock(cost, prior_loss, points[static_cast<std::size_t>(p.point)].data()));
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
  }
};

}  // namespace

BundleReport bundle_adjust(BundleProblem& pr, const BundleOptions& o) {
  check_problem(pr);
  BundleReport report;
  report.initial_rmse_px = reprojection_rmse(pr);
  CeresBundle cb(pr, o);
  ceres::Problem& problem = cb.problem;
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
  const auto& k = cb.k;
  for (std::size_t i = 0; i < cb.poses.size(); ++i) pr.poses[i] = from_block(cb.poses[i]);
  pr.points = cb.points;
  pr.camera.fx_px = k[0], pr.camera.fy_px = k[1], pr.camera.cx_px = k[2], pr.camera.cy_px = k[3];
  pr.camera.distortion = {k[4], k[5], k[6], k[7], k[8]};
  report.iterations = static_cast<int>(summary.iterations.size());
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.final_rmse_px = reprojection_rmse(pr);
  return report;
}


std::optional<DatumCovariance> datum_covariance(const BundleProblem& pr, const BundleOptions& o, std::size_t point_count) {
  check_problem(pr);
  point_count = std::min(point_count, pr.points.size());
  CeresBundle cb(pr, o);
  ceres::Problem& problem = cb.problem;

  // The image coordinates' a-posteriori sigma from the observations' residuals (the priors are in
  // units of their stated sigmas already): the adjustment weighs every observation alike, so what
  // one image coordinate is worth is the residuals' scatter. Observations beyond 3 robust-loss
  // scales (wrong matches the loss set aside) are left out, and so are points left with fewer than
  // 2 observations (a single ray does not fix a depth: a singular system).
  ceres::Problem::EvaluateOptions eo;
  eo.apply_loss_function = false;
  eo.residual_blocks = cb.observation_blocks;
  std::vector<double> residuals;
  problem.Evaluate(eo, nullptr, &residuals, nullptr, nullptr);
  for (double& r : residuals) r *= o.image_sigma_px;  // pixels
  const double gate = o.loss == RobustLoss::None ? std::numeric_limits<double>::infinity() : 3.0 * o.loss_px;
  std::vector<char> inlier(pr.observations.size(), 0);
  std::vector<int> views(pr.points.size(), 0);
  for (std::size_t i = 0; i < pr.observations.size(); ++i)
    if (std::hypot(residuals[2 * i], residuals[2 * i + 1]) <= gate) inlier[i] = 1, ++views[static_cast<std::size_t>(pr.observations[i].point)];
  std::vector<char> prior_point(pr.points.size(), 0);
  for (const auto& p : pr.point_priors) prior_point[static_cast<std::size_t>(p.point)] = 1;

  // The free parameters, in the order of the Jacobian's columns (blocks left out are held).
  std::vector<double*> blocks;
  int columns = 0;
  for (auto& b : cb.poses)
    if (problem.HasParameterBlock(b.data()) && !problem.IsParameterBlockConstant(b.data()))
      blocks.push_back(b.data()), columns += problem.ParameterBlockTangentSize(b.data());
  std::vector<int> point_column(pr.points.size(), -1);
  for (std::size_t i = 0; i < cb.points.size(); ++i)
    if (problem.HasParameterBlock(cb.points[i].data()) && (views[i] >= 2 || prior_point[i]))
      blocks.push_back(cb.points[i].data()), point_column[i] = columns, columns += 3;
  if (problem.HasParameterBlock(cb.k.data()) && !problem.IsParameterBlockConstant(cb.k.data()))
    blocks.push_back(cb.k.data()), columns += problem.ParameterBlockTangentSize(cb.k.data());
  std::vector<ceres::ResidualBlockId> kept;
  double sum = 0.0;
  for (std::size_t i = 0; i < pr.observations.size(); ++i)
    if (inlier[i] && point_column[static_cast<std::size_t>(pr.observations[i].point)] >= 0)
      kept.push_back(cb.observation_blocks[i]), sum += residuals[2 * i] * residuals[2 * i] + residuals[2 * i + 1] * residuals[2 * i + 1];
  if (kept.empty()) return std::nullopt;
  DatumCovariance out;
  // Degrees of freedom: the kept coordinates less the unknowns (the priors' rows are few and
  // mostly fix the gauge).
  out.image_sigma_px = std::sqrt(sum / std::max(1.0, 2.0 * static_cast<double>(kept.size()) - static_cast<double>(columns)));
  out.observations = static_cast<int>(kept.size());

  eo.parameter_blocks = blocks;
  eo.residual_blocks = kept;
  eo.residual_blocks.insert(eo.residual_blocks.end(), cb.prior_blocks.begin(), cb.prior_blocks.end());
  ceres::CRSMatrix jac;
  if (!problem.Evaluate(eo, nullptr, nullptr, nullptr, &jac) || jac.num_cols != columns) return std::nullopt;
  // J's rows are whitened by the adjustment's own weights (the observations by 1 / its image sigma,
  // the priors by their sigmas). Where that image sigma is not the a-posteriori one, the estimate
  // is not the best-weighted one, and its covariance is the sandwich H^-1 J^T D J H^-1 (H = J^T J,
  // D the whitened residuals' true variances: k^2 = (a-posteriori / adjustment's sigma)^2 for the
  // observations, 1 for the priors); with k = 1 it is H^-1.
  const double k2 = std::pow(out.image_sigma_px / o.image_sigma_px, 2);
  const std::size_t observation_rows = 2 * kept.size();
  const Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor, int>> J(jac.num_rows, jac.num_cols, static_cast<Eigen::Index>(jac.values.size()),
                                                                             jac.rows.data(), jac.cols.data(), jac.values.data());
  const Eigen::SparseMatrix<double> normal = Eigen::SparseMatrix<double>(J.transpose()) * J;
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(normal);
  // A free gauge (no priors, no fixed poses) shows as a vanishing or negative pivot.
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff())) return std::nullopt;

  // The similarity of the points' errors: dX_i = omega x d_i + t + s d_i about their centroid
  // (d_i = X_i - centroid), fitted by least squares, theta = N^-1 sum A_i^T dX_i: a linear map G of
  // the points' corrections, whose covariance is G H^-1 J^T D J H^-1 G^T.
  std::vector<std::size_t> used;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < point_count; ++i)
    if (point_column[i] >= 0) used.push_back(i), centroid += cb.points[i];
  if (used.size() < 3) return std::nullopt;
  centroid /= static_cast<double>(used.size());
  auto design = [&](std::size_t i) {
    const Eigen::Vector3d d = cb.points[i] - centroid;
    Eigen::Matrix<double, 3, 7> a;
    a << 0, d.z(), -d.y(), 1, 0, 0, d.x(),  //
        -d.z(), 0, d.x(), 0, 1, 0, d.y(),   //
        d.y(), -d.x(), 0, 0, 0, 1, d.z();
    return a;
  };
  Eigen::Matrix<double, 7, 7> n = Eigen::Matrix<double, 7, 7>::Zero();
  for (std::size_t i : used) n += design(i).transpose() * design(i);
  const Eigen::FullPivLU<Eigen::Matrix<double, 7, 7>> lu(n);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Matrix<double, 7, 7> n_inv = lu.inverse();
  Eigen::MatrixXd gt = Eigen::MatrixXd::Zero(columns, 7);
  for (std::size_t i : used) gt.middleRows(point_column[i], 3) = (n_inv * design(i).transpose()).transpose();
  const Eigen::MatrixXd u = ldlt.solve(gt);
  if (ldlt.info() != Eigen::Success || !u.allFinite()) return std::nullopt;
  Eigen::MatrixXd v = J * u;  // the 7 functionals' sensitivities to each whitened residual
  v.topRows(static_cast<Eigen::Index>(observation_rows)) *= std::sqrt(k2);
  const Eigen::Matrix<double, 7, 7> c = v.transpose() * v;
  out.covariance = 0.5 * (c + c.transpose());
  out.centre_m = centroid;
  out.points = static_cast<int>(used.size());
  return out;
}

}  // namespace pitlab::estimators

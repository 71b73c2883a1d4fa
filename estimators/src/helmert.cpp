#include "pitlab/estimators/helmert.hpp"

#include <boost/math/distributions/chi_squared.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "pitlab/core/error.hpp"

namespace pitlab::estimators {
namespace {

constexpr double kArcsec = 206264.80624709636;  // arc seconds per radian

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a < 1e-300 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// Which of (tx, ty, tz, wx, wy, wz, ln s) a model estimates.
std::vector<int> free_parameters(HelmertModel m) {
  switch (m) {
    case HelmertModel::Shift3: return {0, 1, 2};
    case HelmertModel::ShiftYaw4: return {0, 1, 2, 5};
    case HelmertModel::Similarity7: break;
  }
  return {0, 1, 2, 3, 4, 5, 6};
}

}  // namespace

const char* to_string(RotationConvention c) {
  return c == RotationConvention::PositionVector ? "position vector (EPSG 1033)" : "coordinate frame (EPSG 1032)";
}

HelmertParameters parameters_of(const Similarity3& t, RotationConvention c) {
  const Eigen::Matrix3d& r = t.rotation;
  const Eigen::Vector3d w((r(2, 1) - r(1, 2)) / 2, (r(0, 2) - r(2, 0)) / 2, (r(1, 0) - r(0, 1)) / 2);
  const double sign = c == RotationConvention::PositionVector ? 1.0 : -1.0;
  return {t.translation, sign * kArcsec * w, (t.scale - 1.0) * 1e6, c};
}

Eigen::Vector3d apply_small_angle(const HelmertParameters& p, const Eigen::Vector3d& x) {
  const double sign = p.convention == RotationConvention::PositionVector ? 1.0 : -1.0;
  const Eigen::Matrix3d r = Eigen::Matrix3d::Identity() + skew(sign * p.rotation_arcsec / kArcsec);
  return (1.0 + p.scale_ppm * 1e-6) * (r * x) + p.translation_m;
}

Similarity3 similarity_of(const HelmertParameters& p) {
  const double sign = p.convention == RotationConvention::PositionVector ? 1.0 : -1.0;
  return {1.0 + p.scale_ppm * 1e-6, exp_so3(sign * p.rotation_arcsec / kArcsec), p.translation_m};
}

HelmertResult estimate_helmert(const std::vector<PointPair>& pairs, const HelmertOptions& o) {
  if (pairs.size() < 3)
    throw InputError({"", 0, 0, ""}, fmt::format("a Helmert transformation needs at least 3 point pairs, got {}", pairs.size()));
  for (const auto& p : pairs) {
    if (!p.src.allFinite() || !p.dst.allFinite()) throw InputError({"", 0, 0, ""}, fmt::format("point {} has a non-finite coordinate", p.id));
    if ((p.dst_sigma.array() <= 0).any() || (p.src_sigma.array() < 0).any() || !p.dst_sigma.allFinite() || !p.src_sigma.allFinite())
      throw InputError({"", 0, 0, ""}, fmt::format("point {}: sigmas must be > 0 (target) and >= 0 (source)", p.id));
  }
  const std::vector<int> free = free_parameters(o.model);
  const int k = static_cast<int>(free.size());
  // Work about the centroids: it decouples translation from rotation and scale numerically.
  Eigen::Vector3d cs = Eigen::Vector3d::Zero(), cd = Eigen::Vector3d::Zero();
  for (const auto& p : pairs) cs += p.src, cd += p.dst;
  cs /= static_cast<double>(pairs.size()), cd /= static_cast<double>(pairs.size());
  const int n = static_cast<int>(pairs.size());
  Eigen::Matrix3Xd xs(3, n), xd(3, n);
  double spread = 0.0;
  for (int i = 0; i < n; ++i) {
    xs.col(i) = pairs[static_cast<std::size_t>(i)].src - cs;
    xd.col(i) = pairs[static_cast<std::size_t>(i)].dst - cd;
    spread += xs.col(i).squaredNorm() / n;
  }
  spread = std::sqrt(spread);
  if (spread <= 0) throw InputError({"", 0, 0, ""}, "the points are coincident: a transformation is undetermined");

  double s = 1.0;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  if (o.model == HelmertModel::Similarity7) {
    const Eigen::Matrix4d u = Eigen::umeyama(xs, xd, true);
    s = u.topLeftCorner<3, 3>().col(0).norm();
    r = u.topLeftCorner<3, 3>() / s;
    t = u.topRightCorner<3, 1>();
  }

  HelmertResult res;
  res.model = o.model;
  Eigen::MatrixXd N(k, k), N_scaled(k, k);
  std::vector<Eigen::Matrix3d> weights(static_cast<std::size_t>(n));
  auto jacobian = [&](int i) {
    Eigen::Matrix<double, 3, 7> j;
    const Eigen::Vector3d rx = r * xs.col(i);
    j.leftCols<3>().setIdentity();
    j.middleCols<3>(3) = -s * skew(rx);
    j.col(6) = s * rx;
    Eigen::MatrixXd jf(3, k);
    for (int c = 0; c < k; ++c) jf.col(c) = j.col(free[static_cast<std::size_t>(c)]);
    return jf;
  };
  for (res.iterations = 0; res.iterations < o.max_iterations; ++res.iterations) {
    N.setZero();
    Eigen::VectorXd b = Eigen::VectorXd::Zero(k);
    for (int i = 0; i < n; ++i) {
      const auto& p = pairs[static_cast<std::size_t>(i)];
      const Eigen::Matrix3d cov = p.dst_sigma.cwiseAbs2().asDiagonal().toDenseMatrix() +
                                  s * s * r * p.src_sigma.cwiseAbs2().asDiagonal() * r.transpose();
      weights[static_cast<std::size_t>(i)] = cov.inverse();
      const Eigen::MatrixXd j = jacobian(i);
      const Eigen::Vector3d v = xd.col(i) - (s * r * xs.col(i) + t);
      N += j.transpose() * weights[static_cast<std::size_t>(i)] * j;
      b += j.transpose() * weights[static_cast<std::size_t>(i)] * v;
    }
    // Conditioning on a dimensionless scale: angles and ln s times the points' spread are lengths.
    Eigen::VectorXd unit(k);
    for (int c = 0; c < k; ++c) unit(c) = free[static_cast<std::size_t>(c)] < 3 ? 1.0 : spread;
    N_scaled = unit.asDiagonal().inverse() * N * unit.asDiagonal().inverse();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(N_scaled);
    res.condition_number = eig.eigenvalues().maxCoeff() / std::max(eig.eigenvalues().minCoeff(), 1e-300);
    if (!(res.condition_number < kHelmertRefuseCondition))
      throw InputError({"", 0, 0, ""}, fmt::format("the points are collinear or too close together for a {}-parameter "
                                                   "transformation (condition number {:.3g})",
                                                   k, res.condition_number));
    res.weakest_direction.setZero();
    for (int c = 0; c < k; ++c) res.weakest_direction(free[static_cast<std::size_t>(c)]) = eig.eigenvectors()(c, 0);
    const Eigen::VectorXd d = N.ldlt().solve(b);
    Eigen::Matrix<double, 7, 1> step = Eigen::Matrix<double, 7, 1>::Zero();
    for (int c = 0; c < k; ++c) step(free[static_cast<std::size_t>(c)]) = d(c);
    t += step.head<3>();
    r = exp_so3(step.segment<3>(3)) * r;
    s *= std::exp(step(6));
    if (step.head<3>().norm() < 1e-12 * (1 + t.norm()) && step.tail<4>().norm() * spread < 1e-12 * (1 + spread)) break;
  }
  // Residuals, their cofactors (Q_vv = Sigma - J N^-1 J^T) and Baarda's w.
  const Eigen::MatrixXd Ninv = N.inverse();
  double vpv = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto& p = pairs[static_cast<std::size_t>(i)];
    const Eigen::MatrixXd j = jacobian(i);
    const Eigen::Vector3d v = xd.col(i) - (s * r * xs.col(i) + t);
    const Eigen::Matrix3d w = weights[static_cast<std::size_t>(i)];
    const Eigen::Matrix3d qvv = w.inverse() - j * Ninv * j.transpose();
    vpv += v.dot(w * v);
    PairResidual pr;
    pr.id = p.id;
    pr.residual_m = v;
    for (int a = 0; a < 3; ++a) pr.normalised(a) = qvv(a, a) > 1e-30 ? v(a) / std::sqrt(qvv(a, a)) : 0.0;
    pr.redundancy = (qvv * w).trace();
    res.residuals.push_back(pr);
  }
  res.redundancy = 3 * n - k;
  res.sigma0_squared = res.redundancy > 0 ? vpv / res.redundancy : 0.0;
  if (res.redundancy > 0)
    res.sigma0_squared_bound95 =
        boost::math::quantile(boost::math::chi_squared(res.redundancy), 0.95) / res.redundancy;
  // Back to the original coordinates: dst = s R src + (t + cd - s R cs).
  res.dst_from_src = {s, r, t + cd - s * r * cs};
  res.parameters = parameters_of(res.dst_from_src, o.convention);
  // Covariance of (t_full, w, ln s): t_full = t + cd - s R cs, so dt_full/dw = s [R cs]x and
  // dt_full/d ln s = -s R cs.
  Eigen::Matrix<double, 7, 7> c_local = Eigen::Matrix<double, 7, 7>::Zero();
  for (int a = 0; a < k; ++a)
    for (int b2 = 0; b2 < k; ++b2) c_local(free[static_cast<std::size_t>(a)], free[static_cast<std::size_t>(b2)]) = Ninv(a, b2);
  Eigen::Matrix<double, 7, 7> A = Eigen::Matrix<double, 7, 7>::Identity();
  A.block<3, 3>(0, 3) = s * skew(r * cs);
  A.block<3, 1>(0, 6) = -s * r * cs;
  const Eigen::Matrix<double, 7, 7> c_full = A * c_local * A.transpose();
  // Report units: m, arc seconds, ppm.
  Eigen::Matrix<double, 7, 1> unit;
  unit << 1, 1, 1, kArcsec, kArcsec, kArcsec, 1e6;
  res.covariance = unit.asDiagonal() * c_full * unit.asDiagonal();
  res.sigmas = res.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  return res;
}

std::string helmert_geometry_warning(const HelmertResult& r) {
  if (!(r.condition_number > kHelmertWarnCondition)) return {};
  {
    static const char* names[] = {"tx", "ty", "tz", "rx", "ry", "rz", "dS"};
    std::string dominant;
    for (int c = 0; c < 7; ++c)
      if (std::abs(r.weakest_direction(c)) >= 0.3)
        dominant += fmt::format("{}{} {:+.2f}", dominant.empty() ? "" : ", ", names[c], r.weakest_direction(c));
    return fmt::format("ill-conditioned geometry: condition number {:.3g} (warning above {:.0e}): the "
                       "combination {} is determined {:.0f} times worse than the best; the points are "
                       "nearly collinear or too close together for these parameters",
                       r.condition_number, kHelmertWarnCondition, dominant, std::sqrt(r.condition_number));
  }
}

std::string helmert_model_warning(const HelmertResult& r) {
  if (!(r.redundancy > 0 && r.sigma0_squared > r.sigma0_squared_bound95)) return {};
  return fmt::format("the model does not fit the data: sigma0^2 = {:.4g} exceeds its 95 % bound {:.3g} "
                     "(redundancy {}): the input sigmas are too small, a pair is a blunder, or the model "
                     "lacks parameters (a scale, rotations)",
                     r.sigma0_squared, r.sigma0_squared_bound95, r.redundancy);
}

SnoopingResult snoop_blunders(std::vector<PointPair> pairs, const HelmertOptions& o, double critical_w, std::size_t min_pairs) {
  SnoopingResult out;
  for (;;) {
    out.estimate = estimate_helmert(pairs, o);
    if (pairs.size() <= min_pairs) break;
    std::size_t worst = 0;
    double w = 0.0;
    for (std::size_t i = 0; i < out.estimate.residuals.size(); ++i) {
      const double wi = out.estimate.residuals[i].normalised.cwiseAbs().maxCoeff();
      if (wi > w) w = wi, worst = i;
    }
    if (w <= critical_w) break;
    out.rejected.push_back(pairs[worst].id);
    out.rejected_w.push_back(w);
    pairs.erase(pairs.begin() + static_cast<long>(worst));
  }
  return out;
}

}  // namespace pitlab::estimators

#include "pitlab/validation/doming.hpp"

#include <Eigen/Dense>
#include <boost/math/distributions/fisher_f.hpp>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "pitlab/core/error.hpp"

namespace pitlab::validation {

DomeFit fit_dome(const std::vector<DomeSample>& s, double alpha) {
  const std::size_t n = s.size();
  if (n < 6) throw InputError({}, fmt::format("doming: {} samples; the dome test needs at least 6", n));
  DomeFit f;
  f.n = n;
  for (const auto& p : s) {
    if (!p.xy.allFinite() || !std::isfinite(p.error_m)) throw InputError({}, "doming: a sample has a non-finite position or error");
    f.centre_xy += p.xy;
  }
  f.centre_xy /= static_cast<double>(n);
  // Centred coordinates keep the normal equations well conditioned (survey coordinates are large).
  Eigen::MatrixXd A(n, 4);
  Eigen::VectorXd e(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = s[i].xy - f.centre_xy;
    A.row(static_cast<Eigen::Index>(i)) << 1.0, d.x(), d.y(), d.squaredNorm();
    e(static_cast<Eigen::Index>(i)) = s[i].error_m;
    f.radius_m = std::max(f.radius_m, d.norm());
  }
  // Two-dimensional spread: the smaller eigenvalue of the positions' scatter.
  const Eigen::Matrix2d scatter = A.middleCols<2>(1).transpose() * A.middleCols<2>(1) / static_cast<double>(n);
  const double spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter).eigenvalues()(0);
  if (!(spread > 1e-6 * f.radius_m * f.radius_m))
    throw InputError({}, "doming: the samples are collinear; a dome cannot be told from a tilt");

  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> plane(A.leftCols<3>()), dome(A);
  const Eigen::VectorXd xp = plane.solve(e), xd = dome.solve(e);
  const double ssr_plane = (e - A.leftCols<3>() * xp).squaredNorm(), ssr_dome = (e - A * xd).squaredNorm();
  const double dof = static_cast<double>(n) - 4.0;
  f.offset_m = xd(0), f.tilt_x = xd(1), f.tilt_y = xd(2), f.curvature_per_m = xd(3);
  f.rms_plane_m = std::sqrt(ssr_plane / static_cast<double>(n));
  f.rms_dome_m = std::sqrt(ssr_dome / static_cast<double>(n));
  const double s2 = ssr_dome / dof;
  const Eigen::Matrix4d cov = s2 * (A.transpose() * A).inverse();
  f.curvature_sigma = std::sqrt(cov(3, 3));
  const double r2 = f.radius_m * f.radius_m;
  f.dome_height_m = -f.curvature_per_m * r2;
  f.dome_height_sigma_m = f.curvature_sigma * r2;
  if (s2 > 0) {
    f.f_statistic = (ssr_plane - ssr_dome) / s2;
    const boost::math::fisher_f_distribution<double> fd(1.0, dof);
    f.p_value = boost::math::cdf(boost::math::complement(fd, std::max(0.0, f.f_statistic)));
  } else {
    // An exact fit: any curvature at all is certain.
    f.f_statistic = std::abs(f.curvature_per_m) > 0 ? std::numeric_limits<double>::infinity() : 0.0;
    f.p_value = std::abs(f.curvature_per_m) > 0 ? 0.0 : 1.0;
  }
  f.significant = f.p_value < alpha;
  return f;
}

}  // namespace pitlab::validation

#include "pitlab/core/camera.hpp"

#include <cmath>
#include <fmt/format.h>

namespace pitlab {

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& xn) const {
  const auto& d = distortion;
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
          y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y};
}

std::optional<Eigen::Vector2d> Camera::undistort(const Eigen::Vector2d& xd) const {
  if (distortion.is_zero()) return xd;
  Eigen::Vector2d x = xd;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d step = xd - distort(x);
    x += step;
    if (step.norm() < 1e-14) return x;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& p) const {
  if (!(p.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d xd = distort({p.x() / p.z(), p.y() / p.z()});
  return Eigen::Vector2d(fx_px * xd.x() + cx_px, fy_px * xd.y() + cy_px);
}

std::optional<Eigen::Vector3d> Camera::ray(const Eigen::Vector2d& px) const {
  const auto xn = undistort({(px.x() - cx_px) / fx_px, (px.y() - cy_px) / fy_px});
  if (!xn) return std::nullopt;
  return Eigen::Vector3d(xn->x(), xn->y(), 1.0).normalized();
}

std::string Camera::problem() const {
  if (width_px <= 0 || height_px <= 0) return fmt::format("image size {}x{} must be positive", width_px, height_px);
  if (!(fx_px > 0.0) || !std::isfinite(fx_px)) return fmt::format("fx_px must be > 0 (got {})", fx_px);
  if (!(fy_px > 0.0) || !std::isfinite(fy_px)) return fmt::format("fy_px must be > 0 (got {})", fy_px);
  if (!std::isfinite(cx_px) || !std::isfinite(cy_px)) return "principal point is not finite";
  return {};
}

}  // namespace pitlab

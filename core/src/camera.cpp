#include "pitlab/core/camera.hpp"

#include <cmath>
#include <fmt/format.h>

#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"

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

Camera parse_calibrated_camera(const ConfigNode& n) {
  Camera c;
  c.model = n.get<std::string>("model", "calibrated camera");
  c.width_px = n.require<int>("width_px", Range::closed(16, 100000));
  c.height_px = n.require<int>("height_px", Range::closed(16, 100000));
  c.fx_px = n.require<double>("fx_px", Range::positive());
  c.fy_px = n.get("fy_px", c.fx_px, Range::positive());
  const std::string origin = n.get<std::string>("pixel_origin", "pixel_centre");
  if (origin != "pixel_centre" && origin != "pixel_corner" && origin != "image_centre")
    throw n.error_at("pixel_origin", fmt::format("expected pixel_centre, pixel_corner or image_centre (got '{}')", origin));
  // Defaults: the image's centre in the file's own convention.
  const double centre_x = origin == "pixel_centre" ? (c.width_px - 1) / 2.0 : origin == "pixel_corner" ? c.width_px / 2.0 : 0.0;
  const double centre_y = origin == "pixel_centre" ? (c.height_px - 1) / 2.0 : origin == "pixel_corner" ? c.height_px / 2.0 : 0.0;
  const double cx = n.get("cx_px", centre_x), cy = n.get("cy_px", centre_y);
  // To pitlab's convention: the first pixel's centre is (0, 0).
  c.cx_px = origin == "pixel_centre" ? cx : origin == "pixel_corner" ? cx - 0.5 : cx + (c.width_px - 1) / 2.0;
  c.cy_px = origin == "pixel_centre" ? cy : origin == "pixel_corner" ? cy - 0.5 : cy + (c.height_px - 1) / 2.0;
  if (!(c.cx_px > -0.5 && c.cx_px < c.width_px - 0.5)) throw n.error_at("cx_px", fmt::format("principal point x {} outside the image", cx));
  if (!(c.cy_px > -0.5 && c.cy_px < c.height_px - 0.5)) throw n.error_at("cy_px", fmt::format("principal point y {} outside the image", cy));
  if (auto d = n.child("distortion")) {
    c.distortion.k1 = d->get("k1", 0.0), c.distortion.k2 = d->get("k2", 0.0), c.distortion.k3 = d->get("k3", 0.0);
    c.distortion.p1 = d->get("p1", 0.0), c.distortion.p2 = d->get("p2", 0.0);
    d->finish();
  }
  n.finish();
  if (const std::string p = c.problem(); !p.empty()) throw n.error(p);
  return c;
}

Camera scaled_to(const Camera& c, int width, int height) {
  if (width == c.width_px && height == c.height_px) return c;
  const double sx = static_cast<double>(width) / c.width_px, sy = static_cast<double>(height) / c.height_px;
  if (std::abs(sx * c.height_px - height) > 0.5 + 1e-9)
    throw InputError({}, fmt::format("images of {} x {} px are not the calibration's {} x {} px scaled (another aspect ratio)", width, height,
                                     c.width_px, c.height_px));
  Camera s = c;
  s.width_px = width, s.height_px = height;
  s.fx_px = c.fx_px * sx, s.fy_px = c.fy_px * sy;
  // Pixel edges scale, centres sit half a pixel in: (cx + 0.5) s - 0.5.
  s.cx_px = (c.cx_px + 0.5) * sx - 0.5, s.cy_px = (c.cy_px + 0.5) * sy - 0.5;
  return s;
}

}  // namespace pitlab

#include "pitlab/scenes/targets.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <fmt/format.h>

#include "pitlab/core/rng.hpp"
#include "pitlab/scenes/open_pit.hpp"

namespace pitlab::scenes {
namespace {

bool disc_fits(const TargetSite& site, const Eigen::Vector2d& c, double radius) {
  for (const auto& f : site.forbidden)
    if (distance_to_convex(f, c) < radius) return false;
  for (const auto& a : site.allowed)
    if (a.contains(c) && a.distance_to_boundary(c) >= radius) return true;
  return false;
}

void bounding_box(const std::vector<Polygon>& polys, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  lo = polys.at(0).outer.at(0), hi = lo;
  for (const auto& poly : polys) {
    const Bounds2 b = bounds_of(poly.outer);
    lo = lo.cwiseMin(b.min), hi = hi.cwiseMax(b.max);
  }
}

// Point at arc length s along a closed ring.
Eigen::Vector2d at_length(const Ring& ring, double s) {
  double length = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) length += (ring[(i + 1) % ring.size()] - ring[i]).norm();
  s = std::fmod(std::fmod(s, length) + length, length);
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Eigen::Vector2d a = ring[i], b = ring[(i + 1) % ring.size()];
    const double l = (b - a).norm();
    if (s <= l || i + 1 == ring.size()) return a + std::min(1.0, s / l) * (b - a);
    s -= l;
  }
  return ring.front();
}

// n points evenly along the ring; one that cannot hold a disc slides to the nearest free place
// less than half the spacing away.
std::vector<Eigen::Vector2d> along_ring(const TargetSite& site, int n, double radius) {
  double length = 0.0;
  for (std::size_t i = 0; i < site.perimeter.size(); ++i) length += (site.perimeter[(i + 1) % site.perimeter.size()] - site.perimeter[i]).norm();
  std::vector<Eigen::Vector2d> out;
  const double spacing = length / n, step = 0.25;
  for (int k = 0; k < n; ++k) {
    const double s = spacing * k;
    Eigen::Vector2d best = at_length(site.perimeter, s);
    for (double shift = step; shift < spacing / 2 && !disc_fits(site, best, radius); shift += step)
      for (double sign : {1.0, -1.0})
        if (disc_fits(site, at_length(site.perimeter, s + sign * shift), radius)) {
          best = at_length(site.perimeter, s + sign * shift);
          break;
        }
    out.push_back(best);
  }
  return out;
}

}  // namespace

TargetOptions parse_targets(const ConfigNode& n) {
  TargetOptions o;
  const std::string layout = n.get<std::string>("layout", "perimeter");
  if (layout == "perimeter") o.layout = TargetLayout::Perimeter;
  else if (layout == "perimeter+centre") o.layout = TargetLayout::PerimeterCentre;
  else if (layout == "grid") o.layout = TargetLayout::Grid;
  else if (layout == "random") o.layout = TargetLayout::Random;
  else throw n.error_at("layout", fmt::format("unknown layout '{}' (expected perimeter, perimeter+centre, grid or random)", layout));
  o.count = n.get("count", o.count, Range::closed(1, 1000));
  o.check_count = n.get("check_count", o.check_count, Range::closed(0, 1000));
  if (o.check_count >= o.count)
    throw n.error_at("check_count", fmt::format("check_count {} leaves no control points out of count {}", o.check_count, o.count));
  o.size_m = n.get("size_m", o.size_m, Range::positive());
  o.min_spacing_m = n.get("min_spacing_m", o.min_spacing_m, Range::positive());
  o.where = n.location();
  n.finish();
  return o;
}

std::optional<TargetDisc> target_disc(const SurfaceSampler& surface, const Eigen::Vector2d& xy, double radius) {
  const auto z = surface.height(xy.x(), xy.y());
  if (!z) return std::nullopt;
  TargetDisc d;
  const double h = 0.5;
  const auto hx0 = surface.height(xy.x() - h, xy.y()), hx1 = surface.height(xy.x() + h, xy.y());
  const auto hy0 = surface.height(xy.x(), xy.y() - h), hy1 = surface.height(xy.x(), xy.y() + h);
  if (hx0 && hx1 && hy0 && hy1) d.normal = Eigen::Vector3d(-(*hx1 - *hx0) / (2 * h), -(*hy1 - *hy0) / (2 * h), 1.0).normalized();
  // The disc's plane through (xy, z): z + slope . offset. Sampled on 4 rings of 32, so a crease
  // between samples rises less than its slope change x radius / 32 above the plane.
  double lift = 0.0;
  for (int ring = 1; ring <= 4; ++ring)
    for (int k = 0; k < 32; ++k) {
      const double t = 2 * std::numbers::pi * k / 32, r = radius * ring / 4;
      const Eigen::Vector2d p = xy + r * Eigen::Vector2d(std::cos(t), std::sin(t));
      const auto g = surface.height(p.x(), p.y());
      if (!g) continue;
      const double plane = *z - (d.normal.x() * (p.x() - xy.x()) + d.normal.y() * (p.y() - xy.y())) / d.normal.z();
      lift = std::max(lift, *g - plane);
    }
  d.centre = {xy.x(), xy.y(), *z + lift};
  return d;
}

GcpSet place_targets(const TargetOptions& o, const TargetSite& site, const SurfaceSampler& surface, const Frame& frame,
                     std::uint64_t seed, const Location& where) {
  auto error = [&](const char* field, const std::string& message) {
    return InputError({where.file, where.line, where.column, fmt::format("key 'targets.{}'", field)}, message);
  };
  const double radius = o.size_m / 2;
  std::vector<Eigen::Vector2d> centres;
  switch (o.layout) {
    case TargetLayout::Perimeter: centres = along_ring(site, o.count, radius); break;
    case TargetLayout::PerimeterCentre:
      centres = along_ring(site, o.count - 1, radius);
      centres.push_back(site.centre);
      break;
    case TargetLayout::Grid: {
      // The most nearly square grid of >= count cells over the allowed area's bounding box; cells
      // whose centre cannot hold a disc are skipped, then `count` of them spread evenly through
      // the rows are kept (the first `count` would leave the last rows empty).
      Eigen::Vector2d lo, hi;
      bounding_box(site.allowed, lo, hi);
      const Eigen::Vector2d size = hi - lo;
      for (int k = 1; k < 64 && static_cast<int>(centres.size()) < o.count; ++k) {
        centres.clear();
        const int nx = std::max(1, static_cast<int>(std::ceil(std::sqrt(o.count * size.x() / size.y()))) + k - 1);
        const int ny = std::max(1, static_cast<int>(std::ceil(static_cast<double>(o.count) / nx)) + k - 1);
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) {
            const Eigen::Vector2d c = lo + Eigen::Vector2d((i + 0.5) * size.x() / nx, (j + 0.5) * size.y() / ny);
            if (disc_fits(site, c, radius)) centres.push_back(c);
          }
      }
      if (static_cast<int>(centres.size()) > o.count) {
        std::vector<Eigen::Vector2d> kept;
        for (int i = 0; i < o.count; ++i) kept.push_back(centres[static_cast<std::size_t>((2 * i + 1) * centres.size() / (2 * o.count))]);
        centres = std::move(kept);
      }
      break;
    }
    case TargetLayout::Random: {
      Rng rng = make_rng(seed, "targets");
      Eigen::Vector2d lo, hi;
      bounding_box(site.allowed, lo, hi);
      std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
      for (int attempt = 0; attempt < 100000 && static_cast<int>(centres.size()) < o.count; ++attempt) {
        const double y = uy(rng), x = ux(rng);  // in this order: core/rng.hpp
        const Eigen::Vector2d c(x, y);
        if (!disc_fits(site, c, radius)) continue;
        bool spaced = true;
        for (const auto& q : centres) spaced = spaced && (q - c).norm() >= std::max(o.min_spacing_m, o.size_m);
        if (spaced) centres.push_back(c);
      }
      break;
    }
  }
  if (static_cast<int>(centres.size()) < o.count)
    throw error("count", fmt::format("only {} of {} targets fit the allowed area with size_m {} and the layout's spacing",
                                              centres.size(), o.count, o.size_m));
  for (std::size_t i = 0; i < centres.size(); ++i) {
    if (!disc_fits(site, centres[i], radius))
      throw error("size_m", fmt::format("target {} at ({:.2f}, {:.2f}) does not fit on the allowed surface "
                                                 "(its {} m disc leaves it or falls off the edge)",
                                                 i + 1, centres[i].x(), centres[i].y(), o.size_m));
    for (std::size_t j = 0; j < i; ++j)
      if ((centres[i] - centres[j]).norm() < o.size_m)
        throw error("count", fmt::format("targets {} and {} overlap ({:.2f} m apart, size_m {})", j + 1, i + 1,
                                                  (centres[i] - centres[j]).norm(), o.size_m));
  }
  // Check points spread evenly through the layout order.
  std::vector<bool> is_check(centres.size(), false);
  for (int j = 0; j < o.check_count; ++j)
    is_check[static_cast<std::size_t>((2 * j + 1) * o.count / (2 * o.check_count))] = true;
  GcpSet set;
  set.frame = frame;
  int nc = 0, nk = 0;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const auto disc = target_disc(surface, centres[i], radius);
    if (!disc) throw error("count", fmt::format("target {} is off the surface", i + 1));
    Gcp g;
    g.role = is_check[i] ? GcpRole::Check : GcpRole::Control;
    g.id = is_check[i] ? fmt::format("C{}", ++nk) : fmt::format("G{}", ++nc);
    g.position = disc->centre;
    set.points.push_back(g);
  }
  return set;
}

}  // namespace pitlab::scenes

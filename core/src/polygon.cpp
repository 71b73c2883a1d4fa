#include "pitlab/core/polygon.hpp"

// GCC 12 at -O3 reports a false -Wmaybe-uninitialized inside CGAL's Polygon_2 simplicity test after
// inlining it here; the diagnostic is for CGAL's code, not ours.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>

namespace pitlab {
namespace {

bool ring_contains(const Ring& r, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) {
    const auto& a = r[i];
    const auto& b = r[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

std::string ring_problem(const Ring& r, const std::string& name) {
  if (r.size() < 3) return fmt::format("{} has {} vertices; a polygon needs at least 3", name, r.size());
  for (std::size_t i = 0; i < r.size(); ++i)
    if (!std::isfinite(r[i].x()) || !std::isfinite(r[i].y())) return fmt::format("{} vertex {} is not finite", name, i);
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  const K::Point_2 a(r[0].x(), r[0].y());
  bool collinear = true;
  for (std::size_t i = 1; i + 1 < r.size() && collinear; ++i)
    collinear = CGAL::collinear(a, K::Point_2(r[i].x(), r[i].y()), K::Point_2(r[i + 1].x(), r[i + 1].y()));
  if (collinear) return fmt::format("{} has zero area (all vertices on one line)", name);
  CGAL::Polygon_2<K> poly;
  for (const auto& p : r) poly.push_back(K::Point_2(p.x(), p.y()));
  if (!poly.is_simple()) return fmt::format("{} is self-intersecting (or repeats a vertex)", name);
  return {};
}

}  // namespace

double signed_area(const Ring& r) {
  double a = 0.0;
  for (std::size_t i = 0, n = r.size(); i < n; ++i) {
    const auto& p = r[i];
    const auto& q = r[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

double distance_to_ring(const Ring& r, const Eigen::Vector2d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Eigen::Vector2d a = r[i], ab = r[(i + 1) % r.size()] - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    d = std::min(d, (a + t * ab - p).norm());
  }
  return d;
}

Bounds2 bounds_of(const Ring& r) {
  Bounds2 b{r.at(0), r.at(0)};
  for (const auto& p : r) b.min = b.min.cwiseMin(p), b.max = b.max.cwiseMax(p);
  return b;
}

double Polygon::distance_to_boundary(const Eigen::Vector2d& p) const {
  double d = distance_to_ring(outer, p);
  for (const auto& h : holes) d = std::min(d, distance_to_ring(h, p));
  return d;
}

double Polygon::area() const {
  double a = std::abs(signed_area(outer));
  for (const auto& h : holes) a -= std::abs(signed_area(h));
  return a;
}

bool Polygon::contains(const Eigen::Vector2d& p) const {
  if (outer.size() < 3 || !ring_contains(outer, p)) return false;
  for (const auto& h : holes)
    if (h.size() >= 3 && ring_contains(h, p)) return false;
  return true;
}

std::string Polygon::problem() const {
  if (auto p = ring_problem(outer, "outer ring"); !p.empty()) return p;
  for (std::size_t i = 0; i < holes.size(); ++i)
    if (auto p = ring_problem(holes[i], fmt::format("hole {}", i)); !p.empty()) return p;
  return {};
}

}  // namespace pitlab
#pragma GCC diagnostic pop

#include "pitlab/estimators/planes.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <numeric>

#include "pitlab/core/kdtree.hpp"
#include "pca.hpp"
#include "pitlab/core/error.hpp"

namespace pitlab::estimators {

namespace {
constexpr double kDeg = std::numbers::pi / 180;
}

std::string PlaneFitOptions::problem() const {
  if (!(radius_m > 0) || !std::isfinite(radius_m)) return fmt::format("plane fit: the radius must be > 0 m (got {})", radius_m);
  if (min_points < 3) return fmt::format("plane fit: a plane needs at least 3 points (got min_points {})", min_points);
  return {};
}

std::string JointSetOptions::problem() const {
  if (!(cone_deg > 0 && cone_deg < 45)) return fmt::format("joint sets: the cone must be in (0, 45) degrees (got {})", cone_deg);
  if (!(min_fraction > 0 && min_fraction < 1)) return fmt::format("joint sets: min_fraction must be in (0, 1) (got {})", min_fraction);
  if (max_sets < 1) return fmt::format("joint sets: max_sets must be >= 1 (got {})", max_sets);
  if (max_seed_poles < 10) return "joint sets: max_seed_poles must be >= 10";
  return {};
}

std::vector<PlaneFit> fit_planes(const PointCloud& cloud, std::span<const Eigen::Vector3d> centres, const PlaneFitOptions& o) {
  if (const std::string p = o.problem(); !p.empty()) throw InputError({}, p);
  if (cloud.empty()) throw InputError({}, "plane fit: the cloud is empty");
  const Eigen::Vector3d origin = cloud.positions.front();
  std::vector<Eigen::Vector3d> pts(cloud.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!cloud.positions[i].allFinite()) throw InputError({}, fmt::format("plane fit: point {} has a non-finite coordinate", i));
    pts[i] = cloud.positions[i] - origin;
  }
  const KdTree3 tree(pts);
  std::vector<PlaneFit> out(centres.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, centres.size(), 512), [&](const auto& range) {
    std::vector<std::pair<std::uint32_t, double>> hits;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      PlaneFit& f = out[i];
      if (!centres[i].allFinite()) continue;
      tree.radius(centres[i] - origin, o.radius_m * o.radius_m, hits);
      f.count = static_cast<std::uint32_t>(hits.size());
      if (hits.size() < static_cast<std::size_t>(o.min_points)) continue;
      const detail::Pca es = detail::pca_of(pts, hits);
      const Eigen::Vector3d l = es.eigenvalues.cwiseMax(0.0);  // ascending
      if (!(l(1) > 1e-12 * l(2))) continue;                      // collinear points: no plane
      const double s1 = std::sqrt(l(2)), s2 = std::sqrt(l(1)), s3 = std::sqrt(l(0));
      Eigen::Vector3d n = es.eigenvectors.col(0);
      if (n.z() < 0) n = -n;
      f.normal = n;
      f.centroid = es.mean + origin;
      f.rms_m = std::sqrt(l(0) / static_cast<double>(hits.size()));
      f.planarity = (s2 - s3) / s1;
      f.linearity = (s1 - s2) / s1;
      f.orientation = orientation_of(n);
    }
  });
  return out;
}

Rgb8 orientation_colour(const PlaneOrientation& o) {
  if (!std::isfinite(o.dip_deg) || !std::isfinite(o.dip_direction_deg)) return {128, 128, 128};
  // HSL -> RGB (e.g. Foley et al., Computer Graphics, sec. 13.3.5) with L = 0.5.
  const double h = o.strike_deg() / 60.0, s = std::clamp(o.dip_deg / 90.0, 0.0, 1.0), l = 0.5;
  const double c = (1 - std::abs(2 * l - 1)) * s;
  const double x = c * (1 - std::abs(std::fmod(h, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h) % 6) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  const double m = l - c / 2;
  auto byte = [&](double v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v + m, 0.0, 1.0) * 255)); };
  return {byte(r), byte(g), byte(b)};
}

namespace {

// The Fisher mean of the poles within cos_cone of `axis`, each flipped onto axis's side.
Eigen::Vector3d axial_mean(std::span<const Eigen::Vector3d> poles, std::span<const std::size_t> which, const Eigen::Vector3d& axis,
                           double cos_cone, std::size_t* members) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t m = 0;
  for (std::size_t i : which) {
    const double d = poles[i].dot(axis);
    if (std::abs(d) < cos_cone) continue;
    sum += d < 0 ? -poles[i] : poles[i];
    ++m;
  }
  if (members) *members = m;
  return m ? sum.normalized() : axis;
}

}  // namespace

JointSetResult joint_sets(std::span<const Eigen::Vector3d> input, const JointSetOptions& o) {
  if (const std::string p = o.problem(); !p.empty()) throw InputError({}, p);
  std::vector<Eigen::Vector3d> poles;
  std::vector<std::size_t> index_of;  // pole -> input index
  for (std::size_t i = 0; i < input.size(); ++i)
    if (input[i].allFinite() && input[i].norm() > 0) poles.push_back(input[i].normalized()), index_of.push_back(i);
  JointSetResult result;
  result.membership.assign(input.size(), -1);
  if (poles.empty()) return result;
  const double cos_cone = std::cos(o.cone_deg * kDeg), cos_exclude = std::cos(2 * o.cone_deg * kDeg);

  // Seeding on an even stride of at most max_seed_poles poles: the O(n^2) density stays bounded.
  const std::size_t stride = std::max<std::size_t>(1, poles.size() / o.max_seed_poles);
  std::vector<std::size_t> sample;
  for (std::size_t i = 0; i < poles.size(); i += stride) sample.push_back(i);
  std::vector<std::size_t> density(sample.size(), 0);
  for (std::size_t a = 0; a < sample.size(); ++a)
    for (std::size_t b = 0; b < sample.size(); ++b) density[a] += std::abs(poles[sample[a]].dot(poles[sample[b]])) >= cos_cone;
  std::vector<bool> removed(sample.size(), false);
  std::vector<Eigen::Vector3d> means;
  const double min_count = o.min_fraction * static_cast<double>(sample.size());
  while (static_cast<int>(means.size()) < o.max_sets) {
    // The densest remaining pole, counting only remaining poles.
    std::size_t best = sample.size(), best_density = 0;
    std::vector<std::size_t> remaining;
    for (std::size_t a = 0; a < sample.size(); ++a)
      if (!removed[a]) remaining.push_back(sample[a]);
    for (std::size_t a = 0; a < sample.size(); ++a) {
      if (removed[a] || density[a] <= best_density) continue;
      std::size_t d = 0;
      for (std::size_t r : remaining) d += std::abs(poles[sample[a]].dot(poles[r])) >= cos_cone;
      density[a] = d;  // densities only fall as poles are removed: a stale count is an upper bound
      if (d > best_density) best_density = d, best = a;
    }
    if (best == sample.size() || static_cast<double>(best_density) < min_count) break;
    Eigen::Vector3d mean = poles[sample[best]];
    for (int it = 0; it < 50; ++it) {
      const Eigen::Vector3d next = axial_mean(poles, remaining, mean, cos_cone, nullptr);
      const bool converged = next.dot(mean) > std::cos(1e-6 * kDeg);
      mean = next;
      if (converged) break;
    }
    means.push_back(mean.z() < 0 ? -mean : mean);
    for (std::size_t a = 0; a < sample.size(); ++a)
      if (std::abs(poles[sample[a]].dot(mean)) >= cos_exclude) removed[a] = true;
  }

  // Every pole to the nearest set mean within the cone; Fisher statistics per set.
  std::vector<std::vector<std::size_t>> members(means.size());
  for (std::size_t i = 0; i < poles.size(); ++i) {
    int best = -1;
    double best_dot = cos_cone;
    for (std::size_t s = 0; s < means.size(); ++s) {
      const double d = std::abs(poles[i].dot(means[s]));
      if (d >= best_dot) best_dot = d, best = static_cast<int>(s);
    }
    if (best >= 0) members[static_cast<std::size_t>(best)].push_back(i);
  }
  std::vector<std::size_t> order(means.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return members[a].size() > members[b].size(); });
  for (std::size_t s : order) {
    const auto& m = members[s];
    if (m.size() < 2) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t i : m) sum += poles[i].dot(means[s]) < 0 ? -poles[i] : poles[i];
    const double n = static_cast<double>(m.size()), R = sum.norm();
    JointSetEstimate e;
    e.mean_normal = sum / R;
    if (e.mean_normal.z() < 0) e.mean_normal = -e.mean_normal;
    e.orientation = orientation_of(e.mean_normal);
    e.count = m.size();
    e.fraction = n / static_cast<double>(poles.size());
    e.kappa = R < n ? (n - 1) / (n - R) : std::numeric_limits<double>::infinity();
    const double cos_a95 = 1 - (n - R) / R * (std::pow(1 / 0.05, 1 / (n - 1)) - 1);
    e.alpha95_deg = std::acos(std::clamp(cos_a95, -1.0, 1.0)) / kDeg;
    double ss = 0;
    for (std::size_t i : m) {
      const double a = angle_between_planes_deg(poles[i], e.mean_normal);
      ss += a * a;
    }
    e.rms_angle_deg = std::sqrt(ss / n);
    const int label = static_cast<int>(result.sets.size());
    for (std::size_t i : m) result.membership[index_of[i]] = label;
    result.sets.push_back(e);
  }
  return result;
}

}  // namespace pitlab::estimators

#include "pitlab/estimators/m3c2.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <memory>
#include <tuple>

#include "pitlab/core/kdtree.hpp"
#include "pca.hpp"
#include "pitlab/core/error.hpp"

namespace pitlab::estimators {

namespace {

// The 97.5 % quantile of Student's t with Welch-Satterthwaite's degrees of freedom for a sum of
// variances v1 (from n1 points), v2 (from n2) and a known vk (Welch 1947, Biometrika 34;
// Satterthwaite 1946): nu = (v1 + v2 + vk)^2 / (v1^2 / (n1 - 1) + v2^2 / (n2 - 1)); 1.96 in the
// limit of many points (or when the known part dominates).
double welch_t975(double v1, std::size_t n1, double v2, std::size_t n2, double vk) {
  const double denom = (n1 > 1 ? v1 * v1 / static_cast<double>(n1 - 1) : 0.0) + (n2 > 1 ? v2 * v2 / static_cast<double>(n2 - 1) : 0.0);
  const double total = v1 + v2 + vk;
  if (!(denom > 0.0) || !(total > 0.0)) return 1.959963984540054;
  const double nu = std::min(total * total / denom, 1e6);
  return boost::math::quantile(boost::math::students_t(std::max(nu, 1.0)), 0.975);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool positive(double v) { return std::isfinite(v) && v > 0; }

// The positions about a local origin: a cloud 4e6 m from its origin keeps only ~1e-9 relative
// precision in a covariance of squared coordinates; about its own centre it keeps full precision.
std::vector<Eigen::Vector3d> localised(const std::vector<Eigen::Vector3d>& p, const Eigen::Vector3d& origin, const char* which) {
  std::vector<Eigen::Vector3d> out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p[i].allFinite()) throw InputError({}, fmt::format("m3c2: {} point {} has a non-finite coordinate", which, i));
    out[i] = p[i] - origin;
  }
  return out;
}

// Positions along the axis of the cylinder through `centre` along unit `axis`, of the points within
// `radius` of the axis and `half_length` of the centre. The cylinder is searched as a chain of
// spheres, each covering one slice of the axis; a point is taken from the slice its axial position
// falls in, so each point is counted once and the result is exact. Slices of 2 radius (spheres of
// radius sqrt(2) r) need few queries but visit twice the points of the cylinder where they cut the
// surface; slices of 1 radius (spheres of 1.12 r) visit 1.25 times as many with twice the queries.
// The shorter slices win once a cylinder holds more than ~64 points (measured on the bench pair:
// -14 % at 170 points per cylinder, +13 % at 17).
class CylinderQuery {
 public:
  CylinderQuery(const std::vector<Eigen::Vector3d>& points, const KdTree3& tree) : points_(points), tree_(tree) {}

  void run(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double radius, double half_length, double expected_points,
           std::vector<double>& t) {
    t.clear();
    const double slice_radii = expected_points > 64 ? 1.0 : 2.0;
    const int slices = std::max(1, static_cast<int>(std::ceil(2 * half_length / (slice_radii * radius))));
    const double slice = 2 * half_length / slices;
    Slice s{*this, t};
    s.centre = &centre;
    s.axis = &axis;
    s.r2 = radius * radius;
    s.search_r2 = radius * radius + 0.25 * slice * slice;
    for (int k = 0; k < slices; ++k) {
      s.lo = -half_length + k * slice;
      s.hi = (k + 1 == slices) ? half_length : s.lo + slice;
      s.last = (k + 1 == slices);
      tree_.search(centre + (s.lo + 0.5 * slice) * axis, s);
    }
  }

 private:
  // nanoflann result set: filters the sphere's points to the slice of the cylinder.
  struct Slice {
    CylinderQuery& q;
    std::vector<double>& t;
    const Eigen::Vector3d* centre = nullptr;
    const Eigen::Vector3d* axis = nullptr;
    double r2 = 0, search_r2 = 0, lo = 0, hi = 0;
    bool last = false;
    bool addPoint(double /*squared distance to the sphere centre*/, std::uint32_t index) {
      const Eigen::Vector3d d = q.points_[index] - *centre;
      const double along = d.dot(*axis);
      if (along < lo || along > hi || (along == hi && !last)) return true;
      if (d.squaredNorm() - along * along <= r2) t.push_back(along);
      return true;
    }
    double worstDist() const { return search_r2; }
    bool full() const { return true; }
    std::size_t size() const { return t.size(); }
  };
  const std::vector<Eigen::Vector3d>& points_;
  const KdTree3& tree_;
};

struct Spread {
  double central = kNaN, sigma = kNaN;
};

// Mean and sample standard deviation (two passes: the spread of 1e-3 m about a mean of 1e2 m keeps
// its digits), or median and IQR / 1.349 (the standard deviation of normal data).
Spread spread_of(std::vector<double>& t, CentralValue c) {
  Spread s;
  const std::size_t n = t.size();
  if (c == CentralValue::Mean) {
    double sum = 0;
    for (double v : t) sum += v;
    s.central = sum / static_cast<double>(n);
    double ss = 0;
    for (double v : t) ss += (v - s.central) * (v - s.central);
    s.sigma = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1)) : 0.0;
    return s;
  }
  std::sort(t.begin(), t.end());
  // Quantiles by linear interpolation between order statistics (Hyndman & Fan 1996 type 7, numpy's default).
  auto quantile = [&](double p) {
    const double h = p * static_cast<double>(n - 1);
    const auto lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(lo + 1, n - 1);
    return t[lo] + (h - static_cast<double>(lo)) * (t[hi] - t[lo]);
  };
  s.central = quantile(0.5);
  s.sigma = (quantile(0.75) - quantile(0.25)) / 1.349;
  return s;
}

struct Normal {
  Eigen::Vector3d n = Eigen::Vector3d::Constant(kNaN);
  double scale = kNaN;
  std::size_t count = 0;  // points within scale / 2
};

// PCA normal of the points within each scale's D/2 of `centre`; the most planar scale wins.
Normal pca_normal(const Eigen::Vector3d& centre, const std::vector<Eigen::Vector3d>& pts, const KdTree3& tree,
                  const M3C2Options& o, std::vector<std::pair<std::uint32_t, double>>& hits) {
  Normal best;
  double best_variation = std::numeric_limits<double>::infinity();
  for (double D : o.normal_scales_m) {
    tree.radius(centre, 0.25 * D * D, hits);
    if (hits.size() < static_cast<std::size_t>(o.min_normal_points)) continue;
    const detail::Pca es = detail::pca_of(pts, hits);
    const Eigen::Vector3d lambda = es.eigenvalues;
    const double total = lambda.sum();
    // A line (second eigenvalue ~0) or a single point has no plane.
    if (!(total > 0) || !(lambda(1) > 1e-12 * total)) continue;
    const double variation = lambda(0) / total;
    if (variation < best_variation) {
      best_variation = variation;
      best.n = es.eigenvectors.col(0);
      best.scale = D;
      best.count = hits.size();
    }
  }
  return best;
}

}  // namespace

std::string M3C2Options::problem() const {
  if (normal_scales_m.empty()) return "m3c2: no normal scale D given";
  for (double D : normal_scales_m)
    if (!positive(D)) return fmt::format("m3c2: the normal scale D must be > 0 m (got {})", D);
  if (!positive(projection_scale_m)) return fmt::format("m3c2: the projection scale d must be > 0 m (got {})", projection_scale_m);
  if (!positive(max_depth_m)) return fmt::format("m3c2: the maximum depth must be > 0 m (got {})", max_depth_m);
  if (min_normal_points < 3) return fmt::format("m3c2: a normal needs at least 3 points (got min_normal_points {})", min_normal_points);
  if (min_cylinder_points < 2) return fmt::format("m3c2: min_cylinder_points must be >= 2 for a spread (got {})", min_cylinder_points);
  if (!(registration_error_m >= 0) || !std::isfinite(registration_error_m))
    return fmt::format("m3c2: the registration error must be >= 0 m (got {})", registration_error_m);
  if (orientation == NormalOrientation::TowardsPoint && !orientation_point.allFinite()) return "m3c2: the orientation point is not finite";
  if (registration) {
    const auto& c = registration->covariance;
    if (!c.allFinite() || !registration->centre.allFinite()) return "m3c2: the registration covariance or its centre is not finite";
    if ((c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(c.cwiseAbs().maxCoeff(), 1e-300) || c.diagonal().minCoeff() < 0)
      return "m3c2: the registration covariance is not symmetric with a non-negative diagonal";
  }
  return {};
}

std::string ExternalAccuracy::problem() const {
  for (const auto& [name, a] : {std::pair{"reference", &reference}, std::pair{"compared", &compared}}) {
    if (a->count < 1) return fmt::format("m3c2 external test: the {} epoch has no check points (count {})", name, a->count);
    for (double v : {a->rmse_x_m, a->rmse_y_m, a->rmse_z_m})
      if (!(v >= 0) || !std::isfinite(v)) return fmt::format("m3c2 external test: the {} epoch's check-point RMSE must be >= 0 m (got {})", name, v);
  }
  if (!(rtk_sigma_xy_m >= 0) || !(rtk_sigma_z_m >= 0) || !std::isfinite(rtk_sigma_xy_m) || !std::isfinite(rtk_sigma_z_m))
    return "m3c2 external test: the RTK sigmas must be >= 0 m";
  if (!(alpha > 0 && alpha < 1)) return fmt::format("m3c2 external test: alpha must be in (0, 1) (got {})", alpha);
  return {};
}

double ExternalAccuracy::critical_value() const {
  const boost::math::fisher_f_distribution<double> f(3.0, static_cast<double>(reference.count + compared.count));
  return boost::math::quantile(f, 1.0 - alpha);
}

const char* to_string(M3C2Status s) {
  switch (s) {
    case M3C2Status::Ok: return "ok";
    case M3C2Status::NoNormal: return "no normal";
    case M3C2Status::FewReference: return "too few reference points in the cylinder";
    case M3C2Status::FewCompared: return "too few compared points in the cylinder";
  }
  return "?";
}

std::vector<M3C2Point> m3c2(const PointCloud& reference, const PointCloud& compared, std::span<const Eigen::Vector3d> core,
                            const M3C2Options& o, const ExternalAccuracy* external) {
  if (const std::string p = o.problem(); !p.empty()) throw InputError({}, p);
  if (external)
    if (const std::string p = external->problem(); !p.empty()) throw InputError({}, p);
  if (!(reference.frame == compared.frame))
    throw InputError({}, fmt::format("m3c2: the clouds are in different frames ({} and {}); bring them into one frame first",
                                     reference.frame.to_string(), compared.frame.to_string()));
  if (reference.empty() || compared.empty()) throw InputError({}, "m3c2: a cloud is empty");
  const ScalarField *sx = nullptr, *sy = nullptr, *sz = nullptr;
  if (o.orientation == NormalOrientation::Sensor) {
    sx = reference.field("sensor_x"), sy = reference.field("sensor_y"), sz = reference.field("sensor_z");
    if (!sx || !sy || !sz) throw InputError({}, "m3c2: normals towards the sensor need fields sensor_x, sensor_y, sensor_z in the reference cloud");
  }

  const Eigen::Vector3d origin = reference.positions.front();
  // The two clouds' copies and trees are independent: built side by side (nanoflann builds on one
  // thread, and at 10M points a tree takes seconds).
  std::vector<Eigen::Vector3d> ref, cmp;
  std::unique_ptr<KdTree3> ref_tree_ptr, cmp_tree_ptr;
  tbb::parallel_invoke(
      [&] {
        ref = localised(reference.positions, origin, "reference");
        ref_tree_ptr = std::make_unique<KdTree3>(ref);
      },
      [&] {
        cmp = localised(compared.positions, origin, "compared");
        cmp_tree_ptr = std::make_unique<KdTree3>(cmp);
      });
  const KdTree3 &ref_tree = *ref_tree_ptr, &cmp_tree = *cmp_tree_ptr;
  const double radius = 0.5 * o.projection_scale_m;
  const double f_critical = external ? external->critical_value() : kNaN;
  const double t95 = 1.96;  // Lague et al.'s (LodQuantile::Normal)

  std::vector<M3C2Point> out(core.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, core.size(), 256), [&](const auto& range) {
    std::vector<std::pair<std::uint32_t, double>> hits;
    std::vector<double> t1, t2;
    CylinderQuery q1(ref, ref_tree), q2(cmp, cmp_tree);
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      M3C2Point& r = out[i];
      if (!core[i].allFinite()) continue;  // NoNormal: a NaN core point has no neighbourhood
      const Eigen::Vector3d c = core[i] - origin;
      const Normal nm = pca_normal(c, ref, ref_tree, o, hits);
      if (!nm.n.allFinite()) continue;
      Eigen::Vector3d n = nm.n;
      bool oriented = true;
      switch (o.orientation) {
        case NormalOrientation::Up:
          if (n.z() < 0) n = -n;
          break;
        case NormalOrientation::TowardsPoint:
          if ((o.orientation_point - core[i]).dot(n) < 0) n = -n;
          break;
        case NormalOrientation::Sensor: {
          double d2 = 0;
          const std::uint32_t k = ref_tree.nearest(c, &d2);
          const Eigen::Vector3d sensor(sx->values[k], sy->values[k], sz->values[k]);
          oriented = sensor.allFinite();  // a NaN sensor position orients nothing
          if ((sensor - core[i]).dot(n) < 0) n = -n;
          break;
        }
      }
      if (!oriented) continue;  // NoNormal
      r.normal = n;
      r.normal_scale_m = nm.scale;
      // Points expected in a cylinder, from the density in the normal's neighbourhood (a disc of
      // diameter D through a surface), to choose the slicing.
      const double expected = static_cast<double>(nm.count) * (o.projection_scale_m / nm.scale) * (o.projection_scale_m / nm.scale);
      q1.run(c, n, radius, o.max_depth_m, expected, t1);
      q2.run(c, n, radius, o.max_depth_m, expected, t2);
      r.n1 = static_cast<std::uint32_t>(t1.size());
      r.n2 = static_cast<std::uint32_t>(t2.size());
      const auto min_n = static_cast<std::size_t>(o.min_cylinder_points);
      if (t1.size() < min_n) {
        r.status = M3C2Status::FewReference;
        continue;
      }
      if (t2.size() < min_n) {
        r.status = M3C2Status::FewCompared;
        continue;
      }
      r.status = M3C2Status::Ok;
      const Spread s1 = spread_of(t1, o.central), s2 = spread_of(t2, o.central);
      r.sigma1_m = s1.sigma;
      r.sigma2_m = s2.sigma;
      r.distance_m = s2.central - s1.central;
      const double v1 = s1.sigma * s1.sigma / r.n1, v2 = s2.sigma * s2.sigma / r.n2;
      const bool welch = o.lod_quantile == LodQuantile::Welch;
      r.lod95_m = (welch ? welch_t975(v1, r.n1, v2, r.n2, 0.0) : t95) * (std::sqrt(v1 + v2) + o.registration_error_m);
      r.significant = std::abs(r.distance_m) > r.lod95_m;
      if (o.registration) {
        Eigen::Matrix<double, 6, 1> a;
        a.head<3>() = (core[i] - o.registration->centre).cross(n);  // both in the clouds' frame, not the local one
        a.tail<3>() = n;
        r.sigma_reg_m = std::sqrt(std::max(a.dot(o.registration->covariance * a), 0.0));
        // Student's t at Welch-Satterthwaite's degrees of freedom: the two spreads are estimated
        // from n1, n2 points (few at survey densities: 5-10 in a 3 m cylinder at 1 m spacing), the
        // registration variance is stated (infinite degrees of freedom).
        const double vr = r.sigma_reg_m * r.sigma_reg_m;
        r.lod95_ep_m = (welch ? welch_t975(v1, r.n1, v2, r.n2, vr) : t95) * std::sqrt(v1 + v2 + vr);
        r.significant_ep = std::abs(r.distance_m) > r.lod95_ep_m;
      }
      r.c_xy_m = std::abs(r.distance_m) * n.head<2>().norm();
      r.c_ratio = r.distance_m != 0 ? r.c_xy_m / r.distance_m : kNaN;
      if (external) {
        const auto& a = external->reference;
        const auto& b = external->compared;
        const double sigma_c2 = n.x() * n.x() * (a.rmse_x_m * a.rmse_x_m + b.rmse_x_m * b.rmse_x_m) +
                                n.y() * n.y() * (a.rmse_y_m * a.rmse_y_m + b.rmse_y_m * b.rmse_y_m) +
                                n.z() * n.z() * (a.rmse_z_m * a.rmse_z_m + b.rmse_z_m * b.rmse_z_m);
        const double sigma_cr2 = sigma_c2 + external->rtk_sigma_xy_m * external->rtk_sigma_xy_m + external->rtk_sigma_z_m * external->rtk_sigma_z_m;
        r.sigma_cr_m = std::sqrt(sigma_cr2);
        r.t_external = sigma_cr2 > 0 ? r.distance_m * r.distance_m / (3 * sigma_cr2) : std::numeric_limits<double>::infinity();
        r.significant_external = r.t_external > f_critical;
      }
    }
  });
  return out;
}

M3C2Summary summarise(std::span<const M3C2Point> results, const ExternalAccuracy* external) {
  M3C2Summary s;
  s.core_points = results.size();
  std::vector<double> d, lod;
  for (const auto& r : results) {
    switch (r.status) {
      case M3C2Status::Ok:
        ++s.computed;
        d.push_back(r.distance_m);
        lod.push_back(r.lod95_m);
        s.significant += r.significant;
        s.significant_external += r.significant_external;
        break;
      case M3C2Status::NoNormal: ++s.no_normal; break;
      case M3C2Status::FewReference: ++s.few_reference; break;
      case M3C2Status::FewCompared: ++s.few_compared; break;
    }
  }
  auto median = [](std::vector<double>& v) {
    if (v.empty()) return kNaN;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    if (v.size() % 2) return *mid;
    return 0.5 * (*mid + *std::max_element(v.begin(), mid));
  };
  s.median_distance_m = median(d);
  s.median_lod95_m = median(lod);
  if (external) s.f_critical = external->critical_value();
  return s;
}

std::vector<Eigen::Vector3d> core_points(const PointCloud& reference, CoreLayout layout, double spacing_m) {
  if (layout == CoreLayout::All) return reference.positions;
  if (!positive(spacing_m)) throw InputError({}, fmt::format("m3c2: the core-point spacing must be > 0 m (got {})", spacing_m));
  if (reference.empty()) return {};
  const Eigen::Vector3d origin = reference.positions.front();
  using Key = std::tuple<long long, long long, long long>;
  auto cell = [&](const Eigen::Vector3d& p, int dims) {
    const Eigen::Vector3d q = (p - origin) / spacing_m;
    return Key{static_cast<long long>(std::floor(q.x())), static_cast<long long>(std::floor(q.y())),
               dims == 3 ? static_cast<long long>(std::floor(q.z())) : 0LL};
  };
  std::vector<Eigen::Vector3d> out;
  if (layout == CoreLayout::Subsample) {
    std::map<Key, std::pair<double, std::size_t>> best;  // ordered: the output order is the cells' order
    for (std::size_t i = 0; i < reference.size(); ++i) {
      const Eigen::Vector3d& p = reference.positions[i];
      if (!p.allFinite()) throw InputError({}, fmt::format("m3c2: reference point {} has a non-finite coordinate", i));
      const Key k = cell(p, 3);
      const Eigen::Vector3d centre = origin + spacing_m * (Eigen::Vector3d(static_cast<double>(std::get<0>(k)), static_cast<double>(std::get<1>(k)),
                                                                           static_cast<double>(std::get<2>(k))) +
                                                           Eigen::Vector3d::Constant(0.5));
      const double d2 = (p - centre).squaredNorm();
      auto [it, fresh] = best.try_emplace(k, d2, i);
      if (!fresh && (d2 < it->second.first || (d2 == it->second.first && i < it->second.second))) it->second = {d2, i};
    }
    out.reserve(best.size());
    for (const auto& [k, v] : best) out.push_back(reference.positions[v.second]);
    return out;
  }
  std::map<Key, std::pair<double, std::size_t>> cells;  // sum of z, count
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const Eigen::Vector3d& p = reference.positions[i];
    if (!p.allFinite()) throw InputError({}, fmt::format("m3c2: reference point {} has a non-finite coordinate", i));
    auto& c = cells[cell(p, 2)];
    c.first += p.z();
    ++c.second;
  }
  out.reserve(cells.size());
  for (const auto& [k, v] : cells)
    out.emplace_back(origin.x() + spacing_m * (static_cast<double>(std::get<0>(k)) + 0.5), origin.y() + spacing_m * (static_cast<double>(std::get<1>(k)) + 0.5),
                     v.first / static_cast<double>(v.second));
  return out;
}

PointCloud m3c2_cloud(std::span<const Eigen::Vector3d> core, std::span<const M3C2Point> results, const Frame& frame, bool with_external,
                      bool with_registration) {
  if (core.size() != results.size()) throw Error(fmt::format("m3c2_cloud: {} core points but {} results", core.size(), results.size()));
  PointCloud c;
  c.frame = frame;
  c.positions.assign(core.begin(), core.end());
  c.normals.resize(core.size());
  std::vector<std::pair<const char*, ValueType>> names = {
      {"distance_m", ValueType::Float64}, {"lod95_m", ValueType::Float64}, {"sigma1_m", ValueType::Float32}, {"sigma2_m", ValueType::Float32},
      {"n1", ValueType::UInt32},          {"n2", ValueType::UInt32},       {"significant", ValueType::UInt8}, {"normal_scale_m", ValueType::Float32},
      {"status", ValueType::UInt8},       {"c_xy_m", ValueType::Float64},  {"c_ratio", ValueType::Float32}};
  if (with_external) {
    names.push_back({"t_external", ValueType::Float64});
    names.push_back({"sigma_cr_m", ValueType::Float32});
    names.push_back({"significant_external", ValueType::UInt8});
  }
  if (with_registration) {
    names.push_back({"sigma_reg_m", ValueType::Float32});
    names.push_back({"lod95_ep_m", ValueType::Float64});
    names.push_back({"significant_ep", ValueType::UInt8});
  }
  for (const auto& [name, type] : names) c.add_field(name, type);
  std::vector<std::vector<double>*> f;
  for (const auto& [name, type] : names) f.push_back(&c.field(name)->values);
  for (std::size_t i = 0; i < core.size(); ++i) {
    const M3C2Point& r = results[i];
    c.normals[i] = r.normal.cast<float>();
    std::vector<double> v = {r.distance_m, r.lod95_m, r.sigma1_m, r.sigma2_m, static_cast<double>(r.n1), static_cast<double>(r.n2),
                             r.significant ? 1.0 : 0.0, r.normal_scale_m, static_cast<double>(r.status), r.c_xy_m, r.c_ratio};
    if (with_external) v.insert(v.end(), {r.t_external, r.sigma_cr_m, r.significant_external ? 1.0 : 0.0});
    if (with_registration) v.insert(v.end(), {r.sigma_reg_m, r.lod95_ep_m, r.significant_ep ? 1.0 : 0.0});
    for (std::size_t k = 0; k < f.size(); ++k) (*f[k])[i] = v[k];
  }
  return c;
}

}  // namespace pitlab::estimators

#include "pitlab/estimators/icp.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <unordered_map>
#include <utility>

#include <fmt/format.h>

#include <spdlog/spdlog.h>

#include "pitlab/core/kdtree.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/median.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::estimators {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMinPoints = 50;  // fewer cannot constrain 6 parameters robustly after trimming

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

void check_cloud(const PointCloud& c, const char* which) {
  if (c.size() < kMinPoints)
    throw InputError({}, fmt::format("the {} cloud has {} points; ICP needs at least {}", which, c.size(), kMinPoints));
  for (std::size_t i = 0; i < c.size(); ++i)
    if (!c.positions[i].allFinite()) throw InputError({}, fmt::format("the {} cloud has a non-finite coordinate at point {}", which, i));
}

// k distinct indices of [0, n) in increasing order, uniformly at random (Knuth's selection
// sampling, TAOCP vol. 2, Algorithm S): O(n) time, no O(n) memory.
std::vector<std::size_t> random_subset(const std::vector<std::size_t>* candidates, std::size_t n, std::size_t k, Rng& rng) {
  std::vector<std::size_t> out;
  k = std::min(k, n);
  out.reserve(k);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n && out.size() < k; ++i)
    if (static_cast<double>(n - i) * u(rng) < static_cast<double>(k - out.size())) out.push_back(candidates ? (*candidates)[i] : i);
  return out;
}

std::vector<std::size_t> voxel_subset(const PointCloud& c, const std::vector<std::size_t>* candidates, double voxel) {
  std::unordered_map<std::uint64_t, std::size_t> first;
  const std::size_t n = candidates ? candidates->size() : c.size();
  const Eigen::Vector3d lo = c.bounds().min;
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = candidates ? (*candidates)[k] : k;
    const Eigen::Vector3d v = ((c.positions[i] - lo) / voxel).array().floor();
    // 21 bits per axis: 2 million voxels along each, i.e. 2 km at 1 mm.
    const std::uint64_t key = (static_cast<std::uint64_t>(v.x()) & 0x1FFFFF) | ((static_cast<std::uint64_t>(v.y()) & 0x1FFFFF) << 21) |
                              ((static_cast<std::uint64_t>(v.z()) & 0x1FFFFF) << 42);
    if (first.emplace(key, i).second) out.push_back(i);
  }
  return out;
}

// Sorts points along a Z-order (Morton) curve over x, y: neighbours in space become neighbours in
// memory, so k-d tree queries made in this order hit the cache (2-3x faster on large samples).
void spatial_sort(std::span<Eigen::Vector3d> pts) {
  if (pts.empty()) return;
  Eigen::Vector2d lo = pts[0].head<2>(), hi = lo;
  for (const auto& p : pts) lo = lo.cwiseMin(p.head<2>()), hi = hi.cwiseMax(p.head<2>());
  const Eigen::Vector2d scale = 65535.0 / (hi - lo).cwiseMax(Eigen::Vector2d::Constant(1e-9)).array();
  auto spread = [](std::uint32_t v) {  // 16 bits to the even bits of 32
    v = (v | (v << 8)) & 0x00FF00FFu;
    v = (v | (v << 4)) & 0x0F0F0F0Fu;
    v = (v | (v << 2)) & 0x33333333u;
    return (v | (v << 1)) & 0x55555555u;
  };
  std::vector<std::pair<std::uint32_t, Eigen::Vector3d>> keyed(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d q = (pts[i].head<2>() - lo).cwiseProduct(scale);
    keyed[i] = {spread(static_cast<std::uint32_t>(q.x())) | (spread(static_cast<std::uint32_t>(q.y())) << 1), pts[i]};
  }
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = keyed[i].second;
}

// Unit normals by PCA of the k nearest neighbours, oriented upwards (+z) so that signed residuals
// read "moving above reference" as positive.
std::vector<Eigen::Vector3d> pca_normals(const std::vector<Eigen::Vector3d>& pts, const KdTree3& tree, int k) {
  std::vector<Eigen::Vector3d> normals(pts.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pts.size(), 1024), [&](const auto& range) {
    std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
    std::vector<double> d2(static_cast<std::size_t>(k));
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::size_t found = tree.knn(pts[i], static_cast<std::size_t>(k), idx.data(), d2.data());
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t j = 0; j < found; ++j) mean += pts[idx[j]];
      mean /= static_cast<double>(found);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t j = 0; j < found; ++j) {
        const Eigen::Vector3d d = pts[idx[j]] - mean;
        cov += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(cov);  // closed form for 3 x 3: ~10x faster than the iterative solver
      Eigen::Vector3d n = es.eigenvectors().col(0);
      if (n.z() < 0) n = -n;
      normals[i] = n;
    }
  });
  return normals;
}

struct Pairing {
  std::vector<std::uint32_t> nearest;  // per moving sample point
  std::vector<double> distance;        // Euclidean, to the nearest reference point
  std::vector<double> residual;        // signed point-to-plane distance, or the Euclidean distance
};

Pairing pair_up(std::span<const Eigen::Vector3d> mov, const std::vector<Eigen::Vector3d>& ref,
                const std::vector<Eigen::Vector3d>& normals, const KdTree3& tree, IcpMetric metric) {
  Pairing p;
  p.nearest.resize(mov.size());
  p.distance.resize(mov.size());
  p.residual.resize(mov.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mov.size(), 2048), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      double d2 = 0;
      const std::uint32_t j = tree.nearest(mov[i], &d2);
      p.nearest[i] = j;
      p.distance[i] = std::sqrt(d2);
      p.residual[i] = metric == IcpMetric::PointToPlane ? normals[j].dot(mov[i] - ref[j]) : p.distance[i];
    }
  });
  return p;
}

struct Trimmed {
  std::vector<std::size_t> kept;  // indices into the pairing
  std::size_t in_cap = 0;         // pairs within the distance cap, before trimming
  double fraction = 0.0;          // kept / moving sample points paired
  double rmse_m = 0.0;            // of the kept residuals
  // The objective the trimming minimises, comparable between two poses under the same options:
  // trimmed ICP's psi (overlap estimated), the kept pairs' mean square (a fixed overlap), or the
  // mean of min(r^2, cap^2) over every moving point (untrimmed: a truncated quadratic).
  double merit = 0.0;
};

// The pairs kept: within the cap, the best `overlap` fraction of the moving sample (or trimmed
// ICP's estimate when overlap == 0).
Trimmed trim(const Pairing& p, double cap, double support, double overlap, double min_overlap) {
  std::vector<std::size_t> idx;
  idx.reserve(p.residual.size());
  for (std::size_t i = 0; i < p.residual.size(); ++i)
    if (std::abs(p.residual[i]) <= cap && p.distance[i] <= cap + support) idx.push_back(i);
  Trimmed t;
  t.in_cap = idx.size();
  const std::size_t n = p.residual.size();
  auto by_residual = [&](std::size_t a, std::size_t b) { return std::abs(p.residual[a]) < std::abs(p.residual[b]); };
  std::size_t keep = idx.size();
  double best = kInf;  // trimmed ICP's least psi
  if (overlap == 0.0) {
    std::sort(idx.begin(), idx.end(), by_residual);
    // psi(xi) = e(xi) / xi^3, e the mean squared residual of the best xi n pairs (Chetverikov et al. 2005, lambda = 2).
    const auto first = static_cast<std::size_t>(std::ceil(min_overlap * static_cast<double>(n)));
    double sum = 0;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      sum += p.residual[idx[k]] * p.residual[idx[k]];
      if (k + 1 < first) continue;
      const double xi = static_cast<double>(k + 1) / static_cast<double>(n);
      const double psi = sum / static_cast<double>(k + 1) / (xi * xi * xi);
      if (psi < best) best = psi, keep = k + 1;
    }
  } else if (overlap < 1.0) {
    keep = std::min(idx.size(), static_cast<std::size_t>(std::llround(overlap * static_cast<double>(n))));
    std::nth_element(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(keep), idx.end(), by_residual);
  }
  idx.resize(keep);
  t.fraction = static_cast<double>(keep) / static_cast<double>(n);
  double ssr = 0;
  for (std::size_t i : idx) ssr += p.residual[i] * p.residual[i];
  t.rmse_m = idx.empty() ? 0.0 : std::sqrt(ssr / static_cast<double>(idx.size()));
  if (overlap == 0.0)
    t.merit = best;
  else if (overlap < 1.0)
    t.merit = idx.empty() ? kInf : ssr / static_cast<double>(idx.size());
  else
    t.merit = (ssr + (std::isfinite(cap) ? static_cast<double>(n - idx.size()) * cap * cap : 0.0)) / static_cast<double>(n);
  t.kept = std::move(idx);
  return t;
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& pts, const std::vector<std::size_t>& idx) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::size_t i : idx) c += pts[i];
  return c / static_cast<double>(std::max<std::size_t>(idx.size(), 1));
}

struct Normal {
  Eigen::MatrixXd a;  // J^T J
  Eigen::VectorXd b;  // J^T r
  double ssr = 0;     // sum of squared residuals
};

// The row of a point-to-plane residual for a small rigid correction [omega, t] about the centre:
// [q x n, n], q the point relative to the centre (the rotation's lever arm).
Vec6 plane_row(const Eigen::Vector3d& q, const Eigen::Vector3d& n) {
  Vec6 a;
  a << q.cross(n), n;
  return a;
}

// Normal equations of the linearised point-to-plane problem for a correction x = [omega, t, (ds)]
// about centre c: r_i(x) = n . ((1 + ds) R(omega) (q - c) + c + t - p) ~ r_i + [(q - c) x n, n, n . (q - c)] x.
Normal plane_normal_equations(const std::vector<Eigen::Vector3d>& mov, const std::vector<Eigen::Vector3d>& normals, const Pairing& p, const std::vector<std::size_t>& kept,
                              const Eigen::Vector3d& c, bool scale) {
  const int dim = scale ? 7 : 6;
  Normal ne{Eigen::MatrixXd::Zero(dim, dim), Eigen::VectorXd::Zero(dim), 0.0};
  Eigen::VectorXd a(dim);
  for (std::size_t i : kept) {
    const Eigen::Vector3d& n = normals[p.nearest[i]];
    const Eigen::Vector3d q = mov[i] - c;
    a.head<6>() = plane_row(q, n);
    if (scale) a(6) = n.dot(q);
    const double r = p.residual[i];
    ne.a.selfadjointView<Eigen::Lower>().rankUpdate(a);
    ne.b += a * r;
    ne.ssr += r * r;
  }
  ne.a = ne.a.selfadjointView<Eigen::Lower>();
  return ne;
}

// Point-to-point normal equations (for the covariance): three rows per pair, r = q - p.
Normal point_normal_equations(const std::vector<Eigen::Vector3d>& mov, const std::vector<Eigen::Vector3d>& ref, const Pairing& p,
                              const std::vector<std::size_t>& kept, const Eigen::Vector3d& c) {
  Normal ne{Eigen::MatrixXd::Zero(6, 6), Eigen::VectorXd::Zero(6), 0.0};
  for (std::size_t i : kept) {
    const Eigen::Vector3d q = mov[i] - c;
    Eigen::Matrix<double, 3, 6> j;
    j.leftCols<3>() << 0, q.z(), -q.y(), -q.z(), 0, q.x(), q.y(), -q.x(), 0;  // d(omega x q)/d omega = -[q]x
    j.rightCols<3>().setIdentity();
    const Eigen::Vector3d r = mov[i] - ref[p.nearest[i]];
    ne.a += j.transpose() * j;
    ne.b += j.transpose() * r;
    ne.ssr += r.squaredNorm();
  }
  return ne;
}

// Smallest over largest eigenvalue of J^T J with the rotation columns scaled by the inliers' RMS
// radius, so that both blocks are in metres: ~0 when the geometry leaves a parameter free.
double conditioning(const Mat6& jtj, double radius) {
  Vec6 s;
  s << radius, radius, radius, 1, 1, 1;
  const Mat6 scaled = s.asDiagonal().inverse() * jtj * s.asDiagonal().inverse();
  Eigen::SelfAdjointEigenSolver<Mat6> es(scaled);
  return es.eigenvalues()(0) / std::max(es.eigenvalues()(5), 1e-300);
}

// sigma0^2 (J^T J)^-1 for the 6 rigid parameters, sigma0 from the residuals (rows - 6 redundancy).
Mat6 covariance_of(const Normal& ne, double rows) {
  const double sigma0_2 = ne.ssr / std::max(rows - 6.0, 1.0);
  const Mat6 jtj = ne.a.topLeftCorner<6, 6>();
  return sigma0_2 * jtj.ldlt().solve(Mat6::Identity());
}

Similarity3 shift(const Eigen::Vector3d& t) { return Similarity3::rigid(Eigen::Matrix3d::Identity(), t); }

// The sandwich covariance of the point-to-plane estimate with spatially correlated residuals
// (icp.hpp, IcpResult::covariance): the inliers' rows of J and residuals summed per grid cell,
// the variogram of the cells' mean residuals fitted, then
//   J^T Sigma J = nugget J^T J + sum over cell pairs (c, d) of A_c A_d^T C(|x_c - x_d|),
// A_c the sum of cell c's rows, C(h) = sum_k s_k (1 - Sph(h / a_k)) the correlated part's
// covariance (points of one cell taken at lag 0). Returns the independent form when the
// residuals show no correlation or too few cells hold inliers (`out.note` says which).
constexpr int kPermutations = 99;
constexpr int kSignificantReach = 5;  // of 99 shuffles reaching the observed statistic: p >= 0.05

Mat6 correlated_covariance(const std::vector<Eigen::Vector3d>& mov, const std::vector<Eigen::Vector3d>& normals, const Pairing& p,
                           const std::vector<std::size_t>& kept, const Eigen::Vector3d& c, const Normal& ne, const IcpOptions& o,
                           IcpResult::Correlation& out) {
  const double rows = static_cast<double>(kept.size());
  const double sigma0_2 = ne.ssr / std::max(rows - 6.0, 1.0);
  const Mat6 jtj = ne.a.topLeftCorner<6, 6>();
  const Mat6 independent = covariance_of(ne, rows);
  out.residual_variance_m2 = sigma0_2;
  out.nugget_m2 = sigma0_2;
  out.effective_residuals = rows;
  if (!(sigma0_2 > 0)) {
    out.note = "residuals all zero: nothing to correlate";
    return independent;
  }
  const Mat6 n_inv = independent / sigma0_2;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(kInf), hi = -lo;
  for (std::size_t i : kept) lo = lo.cwiseMin(mov[i].head<2>()), hi = hi.cwiseMax(mov[i].head<2>());
  const Eigen::Vector2d span = (hi - lo).cwiseMax(1e-9);
  const double cell = std::sqrt(span.x() * span.y() / o.correlation_cells);
  const int w = std::max(1, static_cast<int>(std::ceil(span.x() / cell))), h = std::max(1, static_cast<int>(std::ceil(span.y() / cell)));
  struct Sums {
    Vec6 a = Vec6::Zero();
    Eigen::Vector2d xy = Eigen::Vector2d::Zero();
    double r = 0.0;
    std::size_t n = 0;
  };
  std::vector<Sums> sums(static_cast<std::size_t>(w) * h);
  for (std::size_t i : kept) {
    const int col = std::min(w - 1, static_cast<int>((mov[i].x() - lo.x()) / cell));
    const int row = std::min(h - 1, static_cast<int>((hi.y() - mov[i].y()) / cell));
    Sums& s = sums[static_cast<std::size_t>(row) * w + col];
    s.a += plane_row(mov[i] - c, normals[p.nearest[i]]), s.xy += mov[i].head<2>(), s.r += p.residual[i], ++s.n;
  }
  Raster means = Raster::filled(w, h, {lo.x(), hi.y(), cell, -cell}, Frame{});
  std::vector<std::size_t> filled;
  for (std::size_t k = 0; k < sums.size(); ++k)
    if (sums[k].n > 0) {
      means.values[k] = sums[k].r / static_cast<double>(sums[k].n);
      sums[k].xy /= static_cast<double>(sums[k].n);
      filled.push_back(k);
    }
  out.cell_m = cell;
  out.cells = filled.size();
  VariogramOptions vo;
  vo.seed = o.seed;
  vo.long_pairs = 300000;
  VariogramModel model;
  try {
    model = fit_variogram(empirical_variogram(means, nullptr, vo), o.correlation_ranges);
  } catch (const Error& e) {
    out.note = fmt::format("residual correlation not modelled ({}): independent residuals assumed", e.what());
    return independent;
  }
  // A fitted range is not yet a correlation: the semivariances of a few thousand independent
  // cells scatter by a few per cent, and a weak component of long range fitted to that scatter
  // would multiply the stated variance of an offset several times. So a permutation test first.
  // Its statistics: for blocks of 2 x 2, 4 x 4 and 8 x 8 cells, the between-block mean square of
  // the cells' means over their variance (one-way ANOVA's F: about 1 for independent cells at
  // every block size, larger where neighbours agree; the large blocks see the long ranges that
  // matter most for an offset), and a neighbour statistic below. Each is standardised by its mean and spread over 99 shuffles of
  // the values among the cells, the largest taken, and the residuals count as correlated when at
  // most 4 shuffles reach the observed one (p < 0.05).
  // The statistics' geometry, fixed over the shuffles: each filled cell's block at each block
  // size, and the 4-neighbour pairs of filled cells.
  const int block_sizes[] = {2, 4, 8};
  std::array<std::vector<int>, 3> block_of;
  std::array<int, 3> blocks{};
  for (std::size_t b = 0; b < 3; ++b) {
    const int bs = block_sizes[b], bw = (w + bs - 1) / bs;
    std::vector<int> dense(static_cast<std::size_t>(bw) * ((h + bs - 1) / bs), -1);
    for (const std::size_t cell_index : filled) {
      const int col = static_cast<int>(cell_index % static_cast<std::size_t>(w)), row = static_cast<int>(cell_index / static_cast<std::size_t>(w));
      int& id = dense[static_cast<std::size_t>((row / bs) * bw + col / bs)];
      if (id < 0) id = blocks[b]++;
      block_of[b].push_back(id);
    }
  }
  std::vector<int> cell_of(sums.size(), -1);
  for (std::size_t k = 0; k < filled.size(); ++k) cell_of[filled[k]] = static_cast<int>(k);
  std::vector<std::pair<std::size_t, std::size_t>> neighbours;
  for (std::size_t k = 0; k < filled.size(); ++k) {
    const std::size_t i = filled[k];
    const int col = static_cast<int>(i % static_cast<std::size_t>(w));
    if (col + 1 < w && cell_of[i + 1] >= 0) neighbours.emplace_back(k, static_cast<std::size_t>(cell_of[i + 1]));
    if (i + static_cast<std::size_t>(w) < sums.size() && cell_of[i + w] >= 0) neighbours.emplace_back(k, static_cast<std::size_t>(cell_of[i + w]));
  }
  auto statistics = [&](const std::vector<double>& v) {
    std::array<double, 4> t{};
    double mean = 0.0, ss = 0.0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    for (double x : v) ss += (x - mean) * (x - mean);
    const double var = ss / std::max<double>(static_cast<double>(v.size()) - 1.0, 1.0);
    for (std::size_t b = 0; b < 3; ++b) {
      std::vector<std::pair<double, int>> sum(static_cast<std::size_t>(blocks[b]), {0.0, 0});
      for (std::size_t k = 0; k < v.size(); ++k) {
        auto& e = sum[static_cast<std::size_t>(block_of[b][k])];
        e.first += v[k], ++e.second;
      }
      double between = 0.0;
      for (const auto& e : sum) between += e.second * std::pow(e.first / e.second - mean, 2);
      t[b] = blocks[b] > 1 && var > 0 ? between / static_cast<double>(blocks[b] - 1) / var : 1.0;
    }
    // And 1 - Geary's c over the 4-neighbour pairs of cells (Geary 1954): 0 for independent
    // cells, towards 1 where neighbours agree; the short ranges the blocks average away.
    double d2 = 0.0;
    for (const auto& [k, l] : neighbours) d2 += std::pow(v[k] - v[l], 2);
    t[3] = !neighbours.empty() && var > 0 ? 1.0 - d2 / (2.0 * static_cast<double>(neighbours.size()) * var) : 0.0;
    return t;
  };
  std::vector<double> values;
  for (std::size_t k : filled) values.push_back(means.values[k]);
  const std::array<double, 4> observed = statistics(values);
  Rng shuffle_rng = make_rng(o.seed, "icp.covariance.permutation");
  std::vector<std::array<double, 4>> shuffled(kPermutations);
  for (auto& t : shuffled) {
    std::shuffle(values.begin(), values.end(), shuffle_rng);
    t = statistics(values);
  }
  std::array<double, 4> mu{}, sd{};
  for (std::size_t b = 0; b < 4; ++b) {
    for (const auto& t : shuffled) mu[b] += t[b] / kPermutations;
    for (const auto& t : shuffled) sd[b] += (t[b] - mu[b]) * (t[b] - mu[b]) / (kPermutations - 1);
    sd[b] = std::sqrt(std::max(sd[b], 1e-300));
  }
  auto largest = [&](const std::array<double, 4>& t) {
    double z = -std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < 4; ++b) z = std::max(z, (t[b] - mu[b]) / sd[b]);
    return z;
  };
  const double z_observed = largest(observed);
  int reached = 0;
  for (const auto& t : shuffled) reached += largest(t) >= z_observed ? 1 : 0;
  if (reached >= kSignificantReach) {
    out.note = fmt::format("no significant correlation in the residuals (block means F = {:.2f} / {:.2f} / {:.2f} for blocks of 2 / 4 / 8 "
                           "cells, 1 - Geary's c {:.3f}: reached by {} of {} shuffles): independent residuals",
                           observed[0], observed[1], observed[2], observed[3], reached, kPermutations);
    return independent;
  }
  double sill = 0.0, reach = 0.0;
  for (const SphericalComponent& k : model.components)
    if (k.range_m > cell && k.sill_m2 > 0) {
      out.components.push_back(k);
      sill += k.sill_m2, reach = std::max(reach, k.range_m);
    }
  if (out.components.empty()) {
    out.note = "no correlation beyond a cell in the residuals: independent residuals";
    return independent;
  }
  // The components' sills are of the cells' means; the points' own variance bounds them.
  const double scale = sill > sigma0_2 ? sigma0_2 / sill : 1.0;
  for (SphericalComponent& k : out.components) k.sill_m2 *= scale;
  sill *= scale;
  out.nugget_m2 = sigma0_2 - sill;
  // The correlated part's covariance at lag d: its sill less its semivariance.
  const VariogramModel correlated{0.0, out.components, 0.0};
  auto covariance = [&](double d) { return sill - correlated.gamma(d); };
  Mat6 m = out.nugget_m2 * jtj;
  for (std::size_t u = 0; u < filled.size(); ++u) {
    const Sums& su = sums[filled[u]];
    m.noalias() += sill * su.a * su.a.transpose();
    for (std::size_t v = u + 1; v < filled.size(); ++v) {
      const Sums& sv = sums[filled[v]];
      const double d = (su.xy - sv.xy).norm();
      if (d >= reach) continue;
      const Mat6 outer = su.a * sv.a.transpose();
      m.noalias() += covariance(d) * (outer + outer.transpose());
    }
  }
  const Mat6 result = n_inv * m * n_inv;
  out.modelled = true;
  out.effective_residuals = rows * independent(5, 5) / std::max(result(5, 5), 1e-300);
  out.note = fmt::format("sandwich covariance with the residuals' variogram: {} correlated component(s), longest range {:.3g} m, "
                         "{:.0f} % of the residual variance; t_z variance x{:.1f}",
                         out.components.size(), reach, 100 * sill / sigma0_2, result(5, 5) / std::max(independent(5, 5), 1e-300));
  return result;
}

}  // namespace

const char* to_string(IcpMetric m) { return m == IcpMetric::PointToPlane ? "point-to-plane" : "point-to-point"; }

std::string IcpOptions::problem() const {
  if (!(overlap >= 0.0 && overlap <= 1.0)) return fmt::format("overlap must be in [0, 1] (0 = estimated), not {}", overlap);
  if (!(min_overlap > 0.0 && min_overlap <= 1.0)) return fmt::format("min_overlap must be in (0, 1], not {}", min_overlap);
  for (std::size_t i = 0; i < max_distance_m.size(); ++i) {
    if (!(max_distance_m[i] > 0.0)) return fmt::format("max_distance_m[{}] must be > 0, not {}", i, max_distance_m[i]);
    if (i > 0 && max_distance_m[i] > max_distance_m[i - 1]) return "max_distance_m must decrease from stage to stage";
  }
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(tolerance_translation_m > 0.0) || !(tolerance_rotation_deg > 0.0)) return "tolerances must be > 0";
  if (!(sample_fraction > 0.0 && sample_fraction <= 1.0)) return fmt::format("sample_fraction must be in (0, 1], not {}", sample_fraction);
  if (min_sample < kMinPoints || max_sample < min_sample) return fmt::format("need {} <= min_sample <= max_sample", kMinPoints);
  if (!(reference_ratio >= 1.0)) return "reference_ratio must be >= 1";
  if (!(voxel_m >= 0.0)) return "voxel_m must be >= 0";
  if (normal_neighbours < 3 || normal_neighbours > 256) return "normal_neighbours must be in [3, 256]";
  if (anderson_memory < 0 || anderson_memory > 20) return "anderson_memory must be in [0, 20]";
  if (histogram_bins < 1) return "histogram_bins must be >= 1";
  if (correlation_cells < 100) return "correlation_cells must be >= 100";
  if (correlation_ranges < 1 || correlation_ranges > 2) return "correlation_ranges must be 1 or 2";
  if (stable_area) {
    const std::string p = stable_area->problem();
    if (!p.empty()) return "stable_area: " + p;
  }
  if (stable_mask && (stable_mask->width < 1 || stable_mask->height < 1 ||
                      stable_mask->values.size() != static_cast<std::size_t>(stable_mask->width) * stable_mask->height))
    return "stable_mask: an empty or malformed raster";
  return "";
}

RigidParameters rigid_parameters(const Similarity3& t) {
  // R = Rz(kappa) Ry(phi) Rx(omega): r20 = -sin(phi), r21 / r22 = tan(omega), r10 / r00 = tan(kappa).
  const double phi = std::asin(std::clamp(-t.rotation(2, 0), -1.0, 1.0));
  const double omega = std::atan2(t.rotation(2, 1), t.rotation(2, 2));
  const double kappa = std::atan2(t.rotation(1, 0), t.rotation(0, 0));
  return {Eigen::Vector3d(omega, phi, kappa) / kDeg, t.translation};
}

Similarity3 rigid_transform(const RigidParameters& p) {
  const Eigen::Vector3d a = p.rotation_deg * kDeg;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(a(2), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a(1), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(a(0), Eigen::Vector3d::UnitX())).toRotationMatrix();
  return Similarity3::rigid(r, p.translation_m);
}

void transform_cloud(const Similarity3& t, PointCloud& cloud) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), 1 << 16), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) cloud.positions[i] = t * cloud.positions[i];
    if (cloud.has_normals())
      for (std::size_t i = range.begin(); i != range.end(); ++i)
        cloud.normals[i] = (t.rotation.cast<float>() * cloud.normals[i]).normalized();
  });
}

IcpResult icp(const PointCloud& reference, const PointCloud& moving, const IcpOptions& o) {
  if (const std::string p = o.problem(); !p.empty()) throw InputError({}, "ICP options: " + p);
  check_cloud(reference, "reference");
  check_cloud(moving, "moving");
  if (!(reference.frame == moving.frame))
    throw InputError({}, fmt::format("the clouds are in different frames ({} and {}); convert one first", reference.frame.to_string(),
                                 moving.frame.to_string()));
  IcpResult res;
  const auto start = std::chrono::steady_clock::now();
  // Every return below goes through `done`, which stamps the wall time.
  auto done = [&]() -> IcpResult& {
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return res;
  };
  Rng rng = make_rng(o.seed, "icp.subsample");

  // Moving sample: stable area first, then a random (or voxel) subset.
  std::vector<std::size_t> stable;
  const std::vector<std::size_t>* candidates = nullptr;
  if (o.stable_mask && !(o.stable_mask->frame == moving.frame))
    throw InputError({}, fmt::format("the stable mask's frame ({}) is not the clouds' ({})", o.stable_mask->frame.to_string(), moving.frame.to_string()));
  const auto is_stable = [&o](const Eigen::Vector2d& xy) {
    if (o.stable_area && !o.stable_area->contains(xy)) return false;
    return !o.stable_mask || o.stable_mask->value_at(xy) > 0;  // NaN (off the grid, nodata) compares false
  };
  if (o.stable_area || o.stable_mask) {
    for (std::size_t i = 0; i < moving.size(); ++i)
      if (is_stable((o.initial * moving.positions[i]).head<2>())) stable.push_back(i);
    if (stable.size() < kMinPoints)
      throw InputError({}, fmt::format("only {} moving points lie inside the stable area; ICP needs at least {}", stable.size(), kMinPoints));
    candidates = &stable;
  }
  const std::size_t n_mov = candidates ? candidates->size() : moving.size();
  const std::size_t k_mov = std::clamp(static_cast<std::size_t>(std::llround(o.sample_fraction * static_cast<double>(n_mov))),
                                       std::min(o.min_sample, n_mov), std::min(o.max_sample, n_mov));
  const auto k_ref = std::min(reference.size(), static_cast<std::size_t>(o.reference_ratio * static_cast<double>(k_mov)));
  const std::vector<std::size_t> mov_idx = o.voxel_m > 0 ? voxel_subset(moving, candidates, o.voxel_m) : random_subset(candidates, n_mov, k_mov, rng);
  const std::vector<std::size_t> ref_idx = o.voxel_m > 0 ? voxel_subset(reference, nullptr, o.voxel_m / std::cbrt(o.reference_ratio))
                                                         : random_subset(nullptr, reference.size(), k_ref, rng);
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (std::size_t i : ref_idx) origin += reference.positions[i];
  origin /= static_cast<double>(ref_idx.size());
  std::vector<Eigen::Vector3d> ref(ref_idx.size()), mov(mov_idx.size());
  for (std::size_t k = 0; k < ref_idx.size(); ++k) ref[k] = reference.positions[ref_idx[k]] - origin;
  for (std::size_t k = 0; k < mov_idx.size(); ++k) mov[k] = o.initial * moving.positions[mov_idx[k]] - origin;
  // Shuffled, so that the coarse phase's prefix is a random subset; then the prefix and the rest
  // each in Z-order for cache-friendly queries.
  std::shuffle(mov.begin(), mov.end(), rng);
  const std::size_t coarse = o.coarse_sample > 0 && mov.size() > 2 * o.coarse_sample ? o.coarse_sample : mov.size();
  spatial_sort(std::span(mov).first(coarse));
  spatial_sort(std::span(mov).subspan(coarse));
  spatial_sort(ref);
  res.moving_sample = mov.size();
  res.reference_sample = ref.size();
  res.stable_points = n_mov;
  spdlog::info("ICP: {} of {} moving{} and {} of {} reference points, {}", mov.size(), moving.size(),
               candidates ? fmt::format(" ({} on the stable ground)", n_mov) : std::string(), ref.size(), reference.size(), to_string(o.metric));

  // No horizontal overlap of the extents at the start: nothing to align.
  Eigen::Vector2d rlo = Eigen::Vector2d::Constant(kInf), rhi = -rlo, mlo = rlo, mhi = -rlo;
  for (const auto& p : ref) rlo = rlo.cwiseMin(p.head<2>()), rhi = rhi.cwiseMax(p.head<2>());
  for (const auto& p : mov) mlo = mlo.cwiseMin(p.head<2>()), mhi = mhi.cwiseMax(p.head<2>());
  const Eigen::Vector2d ilo = rlo.cwiseMax(mlo), ihi = rhi.cwiseMin(mhi);
  if ((ihi - ilo).minCoeff() <= 0) {
    res.status = "no overlap: the moving cloud's horizontal extent does not meet the reference's";
    return done();
  }

  const double t_sample = done().seconds;
  const KdTree3 tree(ref);
  const double t_tree = done().seconds;
  const std::vector<Eigen::Vector3d> normals = pca_normals(ref, tree, o.normal_neighbours);
  spdlog::debug("ICP: sampling {:.2f} s, k-d tree {:.2f} s, normals {:.2f} s", t_sample, t_tree - t_sample, done().seconds - t_tree);
  // Typical reference spacing (median nearest-neighbour distance of 1000 sample points): sets the
  // support distance of the final overlap measure.
  std::vector<double> spacing;
  for (std::size_t i = 0; i < ref.size(); i += std::max<std::size_t>(1, ref.size() / 1000)) {
    std::uint32_t idx[2];
    double d2[2];
    if (tree.knn(ref[i], 2, idx, d2) == 2) spacing.push_back(std::sqrt(d2[1]));
  }
  const double ref_spacing = upper_median(spacing);
  // A point-to-plane pair is capped on its plane distance; its nearest neighbour may lie a few
  // sample spacings away on the same plane.
  const double pair_support = o.metric == IcpMetric::PointToPlane ? 3.0 * ref_spacing : 0.0;

  const std::vector<double> caps = o.max_distance_m.empty() ? std::vector<double>{kInf} : o.max_distance_m;
  Similarity3 acc;  // in the shifted frame: mov(now) = acc * mov(start)
  int stage = 0;
  // Coarse to fine: far from the solution many iterations are needed but few points suffice, so
  // the first convergence is reached on a prefix of the sample and only the last iterations
  // pair the whole sample (the precision comes from those).
  std::size_t active = coarse;
  // With the overlap estimated and no distance schedule, a final stage caps residuals at 3 robust
  // sigmas (point-to-plane only: point-to-point residuals hold the sampling spacing, not noise).
  const bool auto_refine = o.overlap == 0.0 && o.max_distance_m.empty() && o.metric == IcpMetric::PointToPlane;
  bool refining = false;
  double refine_cap = kInf;
  // A gross phase first (overlap estimated, no distance schedule given): on the coarse prefix,
  // every pair within a distance cap, the cap halved at each convergence from twice the first
  // pairing's 90th percentile distance (at most 5 % of the sample's RMS radius) until it would
  // cut into the noise (4 robust sigmas of
  // the residuals, or 3 reference spacings). Trimming by rank while the clouds are still metres
  // apart keeps the pairs that already agree and drops those that carry the remaining motion:
  // two scans of a terraced pit from one station, 1 degree and 2 m apart, slid towards the truth
  // by about 1e-3 degrees an iteration and stopped unconverged (issue 28). The cap keeps the
  // pull of those pairs; the trimmed stages then start near the answer.
  bool gross = o.gross_phase && o.overlap == 0.0 && o.max_distance_m.empty();
  double gross_cap = kInf;
  Pairing pairs;
  // Anderson acceleration of the fixed-point iteration u -> G(u) (Walker & Ni 2011; for ICP
  // Pavlov et al. 2018, AA-ICP): where the surfaces leave a direction weakly constrained (a
  // terraced pit seen from one station turns about its vertical almost freely) each plain step
  // moves along it by a nearly constant small amount, and the iteration converges linearly in
  // hundreds of steps; AA extrapolates from the last `anderson_memory` steps. u is the pose
  // (rotation vector times the sample's RMS radius, so both halves are metres of motion, and
  // the translation). Safeguarded: an accelerated pose whose trimmed objective is worse than
  // the pose it came from is replaced by that pose's plain step, and the history restarts; so
  // is the history at every change of stage (the objective changes there).
  const bool accelerate = o.anderson_memory > 0 && !o.estimate_scale;
  const std::vector<Eigen::Vector3d> mov0 = accelerate ? mov : std::vector<Eigen::Vector3d>();
  double radius = 0;
  for (const auto& p : mov0) radius += p.squaredNorm();
  radius = std::sqrt(radius / static_cast<double>(std::max<std::size_t>(mov0.size(), 1)));
  auto to_u = [radius](const Similarity3& a) {
    Vec6 u;
    const Eigen::AngleAxisd aa(a.rotation);
    u << radius * aa.angle() * aa.axis(), a.translation;
    return u;
  };
  auto from_u = [radius](const Vec6& u) {
    const Eigen::Vector3d w = u.head<3>() / radius;
    const Eigen::Matrix3d r = w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
    return Similarity3::rigid(r, u.tail<3>());
  };
  std::vector<Vec6> hist_g, hist_f;  // G(u_i) and G(u_i) - u_i, oldest first
  bool accelerated = false;          // the present pose is an AA extrapolation
  double merit_before = kInf;        // the objective at the pose it was extrapolated from
  Similarity3 fallback;              // that pose's plain step
  auto restart = [&]() { hist_g.clear(), hist_f.clear(), accelerated = false, merit_before = kInf; };
  auto move_to = [&](const Similarity3& a) {
    acc = a;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mov.size(), 8192), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) mov[i] = a * mov0[i];
    });
  };
  for (int it = 1; it <= o.max_iterations; ++it) {
    pairs = pair_up(std::span(mov).first(active), ref, normals, tree, o.metric);
    if (gross && !std::isfinite(gross_cap)) {
      std::vector<double> d = pairs.distance;
      std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() * 9 / 10), d.end());
      // Capped at 5 % of the sample's RMS radius: a cap of the clouds' own size would let a
      // cloud slide onto any part of the other that resembles it.
      const std::span<const Eigen::Vector3d> paired = std::span(mov).first(active);
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (const auto& p : paired) m += p;
      m /= static_cast<double>(active);
      double r2 = 0;
      for (const auto& p : paired) r2 += (p - m).squaredNorm();
      const double extent_cap = 0.05 * std::sqrt(r2 / static_cast<double>(active));
      gross_cap = std::max(std::min(2.0 * d[d.size() * 9 / 10], extent_cap), 3.0 * ref_spacing);
    }
    const double cap = gross ? gross_cap : refining ? refine_cap : caps[static_cast<std::size_t>(stage)];
    const Trimmed t = trim(pairs, cap, pair_support, gross || refining ? 1.0 : o.overlap, o.min_overlap);
    if (accelerated && !(t.merit <= merit_before)) {
      // The extrapolation made things worse: back to the plain step, history restarted.
      ++res.accelerations_rejected;
      move_to(fallback);
      restart();
      --it;
      continue;
    }
    const std::vector<std::size_t>& kept = t.kept;
    if (kept.size() < kMinPoints) {
      res.status = fmt::format("no overlap: only {} pairs within {:.3g} m at iteration {}", kept.size(), cap, it);
      res.iterations = it;
      return done();
    }
    IcpIteration log{it, stage, cap, active, t.in_cap, kept.size(), t.fraction, t.rmse_m, 0, 0};

    const Eigen::Vector3d c = centroid(mov, kept);
    const bool plane = o.metric == IcpMetric::PointToPlane;
    Similarity3 step;
    Normal ne;
    if (!plane) {
      Eigen::Matrix3Xd src(3, kept.size()), dst(3, kept.size());
      for (std::size_t k = 0; k < kept.size(); ++k) src.col(static_cast<Eigen::Index>(k)) = mov[kept[k]], dst.col(static_cast<Eigen::Index>(k)) = ref[pairs.nearest[kept[k]]];
      const Eigen::Matrix4d m = Eigen::umeyama(src, dst, o.estimate_scale);
      const double s = o.estimate_scale ? std::cbrt(m.topLeftCorner<3, 3>().determinant()) : 1.0;
      step = {s, m.topLeftCorner<3, 3>() / s, m.topRightCorner<3, 1>()};
    } else {
      ne = plane_normal_equations(mov, normals, pairs, kept, c, o.estimate_scale);
      double radius2 = 0;
      for (std::size_t i : kept) radius2 += (mov[i] - c).squaredNorm();
      if (conditioning(ne.a.topLeftCorner<6, 6>(), std::sqrt(radius2 / static_cast<double>(kept.size()))) < 1e-9) {
        res.status = "degenerate geometry: the paired surfaces (a plane, a cylinder) leave part of the rigid motion free";
        res.iterations = it;
        res.log.push_back(log);
        return done();
      }
      const Eigen::VectorXd x = ne.a.ldlt().solve(-ne.b);
      const Eigen::Vector3d w = x.head<3>();
      const Eigen::Matrix3d r = w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
      const double s = o.estimate_scale ? 1.0 + x(6) : 1.0;
      step = {s, r, c + x.segment<3>(3) - s * (r * c)};
    }
    const Similarity3 plain = step * acc;  // G(u)
    // The plain step taken: in place without acceleration (as plain ICP always did), else from
    // the start positions, where an accelerated pose is also set.
    auto take_plain = [&]() {
      if (!accelerate) {
        for (auto& p : mov) p = step * p;
        acc = plain;
      } else {
        move_to(plain);
      }
    };
    log.step_rotation_deg = Eigen::AngleAxisd(step.rotation).angle() / kDeg;
    log.step_translation_m = (step * c - c).norm();
    log.accelerated = accelerated;
    res.log.push_back(log);
    res.iterations = it;
    spdlog::debug("ICP iteration {}: stage {}, {} of {} pairs kept, rmse {:.4f} m, step {:.2e} m {:.2e} deg{}", it, stage, kept.size(),
                  log.pairs, log.rmse_m, log.step_translation_m, log.step_rotation_deg, accelerated ? " (accelerated)" : "");
    // Re-pairing noisy points makes the estimate jitter by about its own precision, so a
    // point-to-plane (Gauss-Newton) step below half a sigma is as converged as the data allow.
    // A point-to-point step is not an estimate of the remaining error (it converges linearly,
    // in small steps), so only the tolerances end it.
    double sigma_t = 0, sigma_r = 0;
    if (plane) {
      const Mat6 cov = covariance_of(ne, static_cast<double>(kept.size()));
      sigma_t = std::sqrt(cov.diagonal().tail<3>().maxCoeff());
      sigma_r = std::sqrt(cov.diagonal().head<3>().maxCoeff()) / kDeg;
    }
    const bool stage_done = log.step_translation_m < std::max(o.tolerance_translation_m, 0.5 * sigma_t) &&
                            log.step_rotation_deg < std::max(o.tolerance_rotation_deg, 0.5 * sigma_r);
    if (stage_done) {
      bool finished = false;
      if (gross) {
        std::vector<double> a;
        for (std::size_t i : kept) a.push_back(std::abs(pairs.residual[i]));
        const double sigma = 1.4826 * upper_median(a);
        gross_cap /= 2;
        if (gross_cap < std::max(4.0 * sigma, 3.0 * ref_spacing)) gross = false;
      } else if (active < mov.size()) {
        active = mov.size();
      } else if (auto_refine && !refining) {
        // Trimmed ICP's overlap estimate errs low with noisy points (it kept 74 % of a pair whose
        // unchanged share is 89 %), dropping steep faces that carry the rotation about the
        // vertical. A last stage keeps every pair within 3 robust sigmas instead: the noise, not
        // the change. Sigma from the median absolute residual of all pairs (robust to half of
        // them being changed).
        std::vector<double> a(pairs.residual.size());
        for (std::size_t i = 0; i < a.size(); ++i) a[i] = std::abs(pairs.residual[i]);
        refine_cap = 3.0 * 1.4826 * upper_median(a);
        refining = true;
      } else if (refining || ++stage == static_cast<int>(caps.size())) {
        res.converged = true;
        finished = true;
      }
      restart();
      take_plain();
      if (finished) break;
      continue;
    }
    if (!accelerate) {
      take_plain();
      continue;
    }
    // u_next = G(u_k) - dG gamma, gamma minimising |f_k - dF gamma| over the last steps'
    // differences (Walker & Ni 2011, eq. 3.2 in the "type II" form).
    const Vec6 u = to_u(acc), g = to_u(plain);
    hist_g.push_back(g), hist_f.push_back(g - u);
    if (hist_g.size() > static_cast<std::size_t>(o.anderson_memory) + 1) hist_g.erase(hist_g.begin()), hist_f.erase(hist_f.begin());
    const auto m = static_cast<Eigen::Index>(hist_g.size()) - 1;
    if (m < 1) {
      take_plain();
      accelerated = false;
      continue;
    }
    Eigen::Matrix<double, 6, Eigen::Dynamic> dF(6, m), dG(6, m);
    for (Eigen::Index j = 0; j < m; ++j) {
      dF.col(j) = hist_f[static_cast<std::size_t>(j + 1)] - hist_f[static_cast<std::size_t>(j)];
      dG.col(j) = hist_g[static_cast<std::size_t>(j + 1)] - hist_g[static_cast<std::size_t>(j)];
    }
    const Eigen::VectorXd gamma = dF.colPivHouseholderQr().solve(hist_f.back());
    const Vec6 next = g - dG * gamma;
    if (!next.allFinite()) {
      take_plain();
      restart();
      continue;
    }
    fallback = plain, merit_before = t.merit, accelerated = true;
    move_to(from_u(next));
  }
  res.ref_from_mov = shift(origin) * acc * shift(-origin) * o.initial;

  // Final evaluation at the result: inliers, residuals, overlap, covariance.
  const double cap = refining ? refine_cap : caps.back();
  pairs = pair_up(mov, ref, normals, tree, o.metric);
  const Trimmed final = trim(pairs, cap, pair_support, refining ? 1.0 : o.overlap, o.min_overlap);
  const std::vector<std::size_t>& kept = final.kept;
  res.inlier_rmse_m = final.rmse_m;
  res.inlier_fraction = final.fraction;
  const double support = 3.0 * ref_spacing + 3.0 * res.inlier_rmse_m;
  std::size_t supported = 0;
  for (double d : pairs.distance) supported += d <= support ? 1 : 0;
  res.overlap = static_cast<double>(supported) / static_cast<double>(mov.size());

  const Eigen::Vector3d c = centroid(mov, kept);
  res.centre = c + origin;
  const Normal ne = o.metric == IcpMetric::PointToPlane ? plane_normal_equations(mov, normals, pairs, kept, c, false)
                                                        : point_normal_equations(mov, ref, pairs, kept, c);
  res.covariance_independent = covariance_of(ne, static_cast<double>(kept.size()) * (o.metric == IcpMetric::PointToPlane ? 1.0 : 3.0));
  if (o.metric != IcpMetric::PointToPlane) {
    res.correlation.note = "point-to-point: residual correlation not modelled, independent residuals assumed";
    res.covariance = res.covariance_independent;
  } else if (!o.correlated_covariance) {
    res.correlation.note = "off (correlated_covariance false): independent residuals assumed";
    res.covariance = res.covariance_independent;
  } else {
    res.covariance = correlated_covariance(mov, normals, pairs, kept, c, ne, o, res.correlation);
  }
  res.sigma_rotation_deg = res.covariance.diagonal().head<3>().cwiseSqrt() / kDeg;
  res.sigma_translation_m = res.covariance.diagonal().tail<3>().cwiseSqrt();
  res.sigma_rotation_independent_deg = res.covariance_independent.diagonal().head<3>().cwiseSqrt() / kDeg;
  res.sigma_translation_independent_m = res.covariance_independent.diagonal().tail<3>().cwiseSqrt();
  spdlog::debug("ICP covariance: {}", res.correlation.note);

  // Signed residuals of every pair, the end bins holding the tails (the changed area's, say).
  const double half = std::max(4.0 * res.inlier_rmse_m, 1e-6);
  res.residuals.lower = -half;
  res.residuals.bin_width = 2 * half / o.histogram_bins;
  res.residuals.counts.assign(static_cast<std::size_t>(o.histogram_bins), 0);
  for (std::size_t i = 0; i < pairs.residual.size(); ++i) {
    const double r = pairs.residual[i];
    const auto b = static_cast<long>(std::floor((r - res.residuals.lower) / res.residuals.bin_width));
    ++res.residuals.counts[static_cast<std::size_t>(std::clamp<long>(b, 0, o.histogram_bins - 1))];
  }

  if (!res.converged) {
    res.status = fmt::format("did not converge in {} iterations (last step {:.2e} m, {:.2e} deg)", o.max_iterations,
                             res.log.back().step_translation_m, res.log.back().step_rotation_deg);
  } else if (res.overlap < o.min_overlap) {
    res.converged = false;
    res.status = fmt::format("no overlap: only {:.0f} % of the moving sample lies within {:.3g} m of the reference (min_overlap {:.0f} %)",
                             100 * res.overlap, support, 100 * o.min_overlap);
  } else {
    res.status = "converged";
  }
  spdlog::info("ICP: {} after {} iterations; inlier rmse {:.4f} m, {:.1f} % inliers, overlap {:.1f} %", res.status, res.iterations,
               res.inlier_rmse_m, 100 * res.inlier_fraction, 100 * res.overlap);
  return done();
}

}  // namespace pitlab::estimators

#include "pitlab/estimators/variogram.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "pitlab/core/error.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::estimators {

namespace {

template <typename T>
T spherical(T h, T a) {
  const T q = h / a;
  return q < T(1) ? T(1.5) * q - T(0.5) * q * q * q : T(1);
}

// One bin's misfit; p = [log nugget, (log sill, log range) per component], in units of the
// values' variance so that the logs start near 0.
struct BinResidual {
  double lag, gamma, weight;
  int components;
  template <typename T>
  bool operator()(const T* const p, T* r) const {
    T g = exp(p[0]);
    for (int k = 0; k < components; ++k) g += exp(p[1 + 2 * k]) * spherical(T(lag), exp(p[2 + 2 * k]));
    r[0] = T(weight) * (g - T(gamma));
    return true;
  }
};

}  // namespace

std::string VariogramOptions::problem() const {
  if (short_lag_cells < 1) return fmt::format("variogram: short_lag_cells must be >= 1, not {}", short_lag_cells);
  if (bins < 4) return fmt::format("variogram: bins must be >= 4, not {}", bins);
  if (ranges != 1 && ranges != 2) return fmt::format("variogram: ranges must be 1 or 2, not {}", ranges);
  if (!(max_lag_m >= 0)) return "variogram: max_lag_m must be >= 0 (0: automatic)";
  return "";
}

EmpiricalVariogram empirical_variogram(const Raster& z, const Raster* stable, const VariogramOptions& o) {
  if (const std::string p = o.problem(); !p.empty()) throw InputError({}, p);
  if (stable && (stable->width != z.width || stable->height != z.height)) throw InputError({}, "variogram: the stable-ground raster is not on the values' grid");
  auto usable = [&](std::size_t i) { return std::isfinite(z.values[i]) && (!stable || stable->values[i] > 0); };
  std::vector<std::size_t> cells;
  for (std::size_t i = 0; i < z.values.size(); ++i)
    if (usable(i)) cells.push_back(i);
  if (cells.size() < 100) throw InputError({}, fmt::format("variogram: {} stable cells with data; at least 100 are needed", cells.size()));
  EmpiricalVariogram v;
  v.cells = cells.size();
  double sum = 0, ss = 0;
  int c0 = z.width, c1 = 0, r0 = z.height, r1 = 0;
  for (std::size_t i : cells) {
    sum += z.values[i], ss += z.values[i] * z.values[i];
    const int c = static_cast<int>(i % static_cast<std::size_t>(z.width)), r = static_cast<int>(i / static_cast<std::size_t>(z.width));
    c0 = std::min(c0, c), c1 = std::max(c1, c), r0 = std::min(r0, r), r1 = std::max(r1, r);
  }
  const double n = static_cast<double>(cells.size());
  v.variance_m2 = std::max(0.0, ss / n - (sum / n) * (sum / n));
  const double cw = std::abs(z.transform.cell_width), ch = std::abs(z.transform.cell_height);
  const double diagonal = std::hypot((c1 - c0 + 1) * cw, (r1 - r0 + 1) * ch);
  const double max_lag = o.max_lag_m > 0 ? o.max_lag_m : diagonal / 2;
  const double min_lag = 0.5 * std::min(cw, ch);
  if (!(max_lag > 2 * min_lag)) throw InputError({}, "variogram: the stable cells span too small an area for any lag");

  std::vector<double> lag_sum(static_cast<std::size_t>(o.bins), 0.0), sq_sum(lag_sum.size(), 0.0);
  std::vector<std::size_t> count(lag_sum.size(), 0);
  const double log_lo = std::log(min_lag), log_step = (std::log(max_lag) - log_lo) / o.bins;
  auto add = [&](double h, double dz) {
    const int b = static_cast<int>(std::floor((std::log(h) - log_lo) / log_step));
    if (b < 0 || b >= o.bins) return;
    lag_sum[static_cast<std::size_t>(b)] += h, sq_sum[static_cast<std::size_t>(b)] += dz * dz, ++count[static_cast<std::size_t>(b)];
  };

  Rng rng = make_rng(o.seed, "variogram");
  // Short lags: a random subset of cells, each against every cell within R cells in one half
  // plane (each unordered pair once).
  std::vector<std::size_t> subset = cells;
  if (subset.size() > o.max_short_cells) {
    std::shuffle(subset.begin(), subset.end(), rng);
    subset.resize(o.max_short_cells);
  }
  const int R = o.short_lag_cells;
  const double short_max = R * std::min(cw, ch);
  for (std::size_t i : subset) {
    const int c = static_cast<int>(i % static_cast<std::size_t>(z.width)), r = static_cast<int>(i / static_cast<std::size_t>(z.width));
    for (int dr = 0; dr <= R; ++dr)
      for (int dc = -R; dc <= R; ++dc) {
        if (dr == 0 && dc <= 0) continue;
        const double h = std::hypot(dc * cw, dr * ch);
        if (h > short_max) continue;
        const int cc = c + dc, rr = r + dr;
        if (cc < 0 || rr < 0 || cc >= z.width || rr >= z.height) continue;
        const std::size_t j = static_cast<std::size_t>(rr) * static_cast<std::size_t>(z.width) + static_cast<std::size_t>(cc);
        if (usable(j)) add(h, z.values[i] - z.values[j]);
      }
  }
  // Longer lags: random pairs of cells, counted only beyond the exhaustive lags.
  std::uniform_int_distribution<std::size_t> pick(0, cells.size() - 1);
  for (std::size_t k = 0; k < o.long_pairs; ++k) {
    const std::size_t i = cells[pick(rng)], j = cells[pick(rng)];
    const double dc = static_cast<double>(static_cast<long>(i % static_cast<std::size_t>(z.width)) - static_cast<long>(j % static_cast<std::size_t>(z.width)));
    const double dr = static_cast<double>(static_cast<long>(i / static_cast<std::size_t>(z.width)) - static_cast<long>(j / static_cast<std::size_t>(z.width)));
    const double h = std::hypot(dc * cw, dr * ch);
    if (h > short_max) add(h, z.values[i] - z.values[j]);
  }
  for (std::size_t b = 0; b < count.size(); ++b)
    if (count[b] >= 30) {  // fewer pairs give a semivariance too noisy to fit
      v.lag_m.push_back(lag_sum[b] / static_cast<double>(count[b]));
      v.gamma_m2.push_back(sq_sum[b] / (2.0 * static_cast<double>(count[b])));
      v.pairs.push_back(count[b]);
    }
  if (v.lag_m.size() < 4) throw InputError({}, "variogram: fewer than 4 lag bins hold enough pairs");
  return v;
}

double VariogramModel::gamma(double h) const {
  double g = h > 0 ? nugget_m2 : 0.0;
  for (const auto& c : components) g += c.sill_m2 * spherical(h, c.range_m);
  return g;
}

double VariogramModel::sill_m2() const {
  double s = nugget_m2;
  for (const auto& c : components) s += c.sill_m2;
  return s;
}

VariogramModel fit_variogram(const EmpiricalVariogram& v, int ranges) {
  if (ranges != 1 && ranges != 2) throw InputError({}, fmt::format("variogram: ranges must be 1 or 2, not {}", ranges));
  if (v.lag_m.size() < 4) throw InputError({}, "variogram: fewer than 4 lag bins to fit");
  double scale = 0;
  for (double g : v.gamma_m2) scale = std::max(scale, g);
  if (!(scale > 0)) {  // no error at all: a zero model fits exactly
    VariogramModel m;
    m.components.resize(static_cast<std::size_t>(ranges), {0.0, v.lag_m.back()});
    return m;
  }
  double total = 0;
  for (std::size_t p : v.pairs) total += static_cast<double>(p);
  const double lo = v.lag_m.front(), hi = v.lag_m.back();
  std::vector<std::array<double, 2>> starts;
  if (ranges == 1)
    starts = {{hi / 30, 0}, {hi / 10, 0}, {hi / 3, 0}};
  else
    starts = {{hi / 30, hi / 3}, {hi / 10, hi / 2}, {std::max(lo * 3, hi / 100), hi / 10}};
  VariogramModel best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const auto& s : starts)
    for (double nugget_share : {0.1, 0.5}) {
      std::array<double, 5> p{};
      p[0] = std::log(nugget_share);
      for (int k = 0; k < ranges; ++k) {
        p[static_cast<std::size_t>(1 + 2 * k)] = std::log((1 - nugget_share) / ranges);
        p[static_cast<std::size_t>(2 + 2 * k)] = std::log(s[static_cast<std::size_t>(k)] / 1.0);
      }
      ceres::Problem problem;
      for (std::size_t b = 0; b < v.lag_m.size(); ++b) {
        const double w = std::sqrt(static_cast<double>(v.pairs[b]) / total);
        ceres::CostFunction* f = nullptr;
        auto* r = new BinResidual{v.lag_m[b], v.gamma_m2[b] / scale, w, ranges};
        if (ranges == 1)
          f = new ceres::AutoDiffCostFunction<BinResidual, 1, 3>(r);
        else
          f = new ceres::AutoDiffCostFunction<BinResidual, 1, 5>(r);
        problem.AddResidualBlock(f, nullptr, p.data());
      }
      // Ranges within the lags measured (a range beyond them is not identified), sills and
      // nugget above 1e-9 of the largest semivariance.
      const int np = 1 + 2 * ranges;
      for (int i = 0; i < np; ++i) problem.SetParameterLowerBound(p.data(), i, std::log(1e-9));
      for (int k = 0; k < ranges; ++k) {
        problem.SetParameterLowerBound(p.data(), 2 + 2 * k, std::log(lo / 2));
        problem.SetParameterUpperBound(p.data(), 2 + 2 * k, std::log(2 * hi));
        p[static_cast<std::size_t>(2 + 2 * k)] = std::clamp(p[static_cast<std::size_t>(2 + 2 * k)], std::log(lo / 2) + 1e-6, std::log(2 * hi) - 1e-6);
      }
      ceres::Solver::Options so;
      so.max_num_iterations = 200;
      so.logging_type = ceres::SILENT;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      if (!(summary.final_cost < best_cost)) continue;
      best_cost = summary.final_cost;
      best = VariogramModel{};
      best.nugget_m2 = scale * std::exp(p[0]);
      for (int k = 0; k < ranges; ++k)
        best.components.push_back({scale * std::exp(p[static_cast<std::size_t>(1 + 2 * k)]), std::exp(p[static_cast<std::size_t>(2 + 2 * k)])});
    }
  std::sort(best.components.begin(), best.components.end(), [](const auto& a, const auto& b) { return a.range_m < b.range_m; });
  // A range shorter than the shortest lag measured is a nugget by observation (it has risen to its
  // sill before the first bin): it joins the nugget, as the volume's random term counts it.
  while (!best.components.empty() && best.components.front().range_m < lo) {
    best.nugget_m2 += best.components.front().sill_m2;
    best.components.erase(best.components.begin());
  }
  auto misfit = [&](const VariogramModel& m) {
    double ss = 0;
    for (std::size_t b = 0; b < v.lag_m.size(); ++b) ss += static_cast<double>(v.pairs[b]) / total * std::pow(m.gamma(v.lag_m[b]) - v.gamma_m2[b], 2);
    return std::sqrt(ss);
  };
  best.rms_misfit_m2 = misfit(best);
  // A component must show in the lags measured: its rise there (the whole sill within its range,
  // a part of it beyond) at least twice the fit's RMS misfit. A weak range fitted to the bins'
  // scatter at the longest lags (a 362 m range of 0.004 m^2 on a variogram flat to 0.003 from
  // 2 to 150 m: a ray-cast pit's stable ground) would state the area's mean error many times too
  // large. Such a component is dropped and the rest refitted: two ranges become one, one none.
  for (const auto& k : best.components) {
    const double rise = k.sill_m2 * spherical(std::min(hi, k.range_m), k.range_m);
    if (rise >= 2 * best.rms_misfit_m2) continue;
    if (ranges == 2) return fit_variogram(v, 1);
    VariogramModel flat;
    double g = 0;
    for (std::size_t b = 0; b < v.lag_m.size(); ++b) g += static_cast<double>(v.pairs[b]) / total * v.gamma_m2[b];
    flat.nugget_m2 = g;
    flat.rms_misfit_m2 = misfit(flat);
    return flat;
  }
  return best;
}

double disc_variance_factor(double area_m2, double range_m) {
  if (!(range_m > 0) || !(area_m2 > 0)) return 0.0;
  const double l = std::sqrt(area_m2 / std::numbers::pi);
  if (l >= range_m) return range_m * range_m / (5 * l * l);
  const double q = l / range_m;
  return 1 - q + q * q * q / 5;
}

double mean_error_variance(const VariogramModel& m, double area_m2, double cells) {
  if (!(area_m2 > 0) || !(cells > 0)) return 0.0;
  double var = m.nugget_m2 / cells;
  for (const auto& c : m.components) var += c.sill_m2 * disc_variance_factor(area_m2, c.range_m);
  return var;
}

MeanDifferenceVariance difference_of_means_variance(const VariogramModel& m, const Raster& grid, const std::vector<double>& a,
                                                    const std::vector<double>& b) {
  const std::size_t n = grid.values.size();
  if (a.size() != n || b.size() != n) throw InputError({}, "difference_of_means_variance: the weights are not on the grid");
  double sa = 0, sb = 0;
  for (std::size_t i = 0; i < n; ++i) sa += std::max(a[i], 0.0), sb += std::max(b[i], 0.0);
  if (!(sa > 0) || !(sb > 0)) throw InputError({}, "difference_of_means_variance: an area without cells");
  std::vector<double> d(n);
  double d2 = 0;
  int c0 = grid.width, c1 = -1, r0 = grid.height, r1 = -1;
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = std::max(a[i], 0.0) / sa - std::max(b[i], 0.0) / sb;
    if (d[i] == 0) continue;
    d2 += d[i] * d[i];
    const int c = static_cast<int>(i % static_cast<std::size_t>(grid.width)), r = static_cast<int>(i / static_cast<std::size_t>(grid.width));
    c0 = std::min(c0, c), c1 = std::max(c1, c), r0 = std::min(r0, r), r1 = std::max(r1, r);
  }
  MeanDifferenceVariance v;
  v.nugget_m2 = m.nugget_m2 * d2;
  if (c1 < 0) return v;  // A = B: nothing is left
  const double cw = std::abs(grid.transform.cell_width), ch = std::abs(grid.transform.cell_height);
  // Blocks of k x k cells, at most ~2,500 over the cells' bounding box.
  const int k = std::max(1, static_cast<int>(std::ceil(std::sqrt((c1 - c0 + 1.0) * (r1 - r0 + 1.0) / 2500.0))));
  const int bw = (c1 - c0) / k + 1, bh = (r1 - r0) / k + 1;
  std::vector<double> block(static_cast<std::size_t>(bw) * bh, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (d[i] == 0) continue;
    const int c = static_cast<int>(i % static_cast<std::size_t>(grid.width)), r = static_cast<int>(i / static_cast<std::size_t>(grid.width));
    block[static_cast<std::size_t>((r - r0) / k) * bw + (c - c0) / k] += d[i];
  }
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < block.size(); ++i)
    if (block[i] != 0) used.push_back(i);
  const double block_m = k * std::max(cw, ch);
  for (const SphericalComponent& comp : m.components) {
    if (comp.range_m < 4 * block_m) {
      v.correlated_m2 += comp.sill_m2 * d2 * std::max(1.0, std::numbers::pi * comp.range_m * comp.range_m / (5 * cw * ch));
      continue;
    }
    double sum = 0;
    for (std::size_t p = 0; p < used.size(); ++p) {
      const double xp = static_cast<double>(used[p] % bw) * k * cw, yp = static_cast<double>(used[p] / bw) * k * ch;
      sum += block[used[p]] * block[used[p]];
      for (std::size_t q = p + 1; q < used.size(); ++q) {
        const double dx = static_cast<double>(used[q] % bw) * k * cw - xp, dy = static_cast<double>(used[q] / bw) * k * ch - yp;
        const double h = std::sqrt(dx * dx + dy * dy);
        if (h < comp.range_m) sum += 2 * block[used[p]] * block[used[q]] * (1 - spherical(h, comp.range_m));
      }
    }
    v.correlated_m2 += comp.sill_m2 * std::max(sum, 0.0);
  }
  return v;
}

}  // namespace pitlab::estimators

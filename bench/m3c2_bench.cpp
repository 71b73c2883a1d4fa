// M3C2 on the issue-8 pit pair (bench/pit_pair.hpp: epoch 0 and the epoch with its floor cut 5 m
// deep, 3 cm noise, registered) at 1M and 10M points per epoch with 100k and 1M core points
// (a subsample of the reference cloud), D = d = 2 m (17 points per cylinder at 1M, 170 at 10M),
// max depth 6 m. Beside it, the yardstick of issue 9: a plain nanoflann loop making, per core
// point, the three radius queries of radius D / 2 any M3C2 needs at least (the normal's
// neighbourhood in the reference, the cylinder's cross-section in each cloud), with no
// statistics. Counters: core points per second and neighbour queries per second.
#include <benchmark/benchmark.h>
#include <nanoflann.hpp>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <cmath>
#include <map>
#include <memory>

#include "pit_pair.hpp"
#include "pitlab/estimators/m3c2.hpp"

namespace pitlab::bench {
namespace {

constexpr double kScale_m = 2.0, kMaxDepth_m = 6.0;

struct Pair {
  PointCloud ref, cmp;
};

const Pair& pair_of(std::size_t n) {
  static std::map<std::size_t, Pair> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, Pair{pit_epoch(0, n, 11, false), pit_epoch(1, n, 12, false)}).first;
  return it->second;
}

std::vector<Eigen::Vector3d> cores(const PointCloud& ref, std::size_t n) {
  std::vector<Eigen::Vector3d> c;
  const std::size_t stride = std::max<std::size_t>(1, ref.size() / n);
  for (std::size_t i = 0; i < ref.size() && c.size() < n; i += stride) c.push_back(ref.positions[i]);
  return c;
}

void BM_M3C2(benchmark::State& state) {
  const Pair& p = pair_of(static_cast<std::size_t>(state.range(0)));
  const auto core = cores(p.ref, static_cast<std::size_t>(state.range(1)));
  estimators::M3C2Options o;
  o.normal_scales_m = {kScale_m};
  o.projection_scale_m = kScale_m;
  o.max_depth_m = kMaxDepth_m;
  std::vector<estimators::M3C2Point> r;
  for (auto _ : state) r = estimators::m3c2(p.ref, p.cmp, core, o);
  const estimators::M3C2Summary s = estimators::summarise(r);
  // One sphere for the normal, and per cloud one per slice of the cylinder: slices of 2 r, or of r
  // where a cylinder holds more than 64 points (estimators/src/m3c2.cpp, CylinderQuery).
  double mean_n1 = 0;
  for (const auto& x : r) mean_n1 += x.n1;
  mean_n1 /= static_cast<double>(r.size());
  const double slice_m = (mean_n1 > 64 ? 1.0 : 2.0) * kScale_m / 2;
  const double queries = 1 + 2 * std::ceil(2 * kMaxDepth_m / slice_m);
  state.counters["points_per_cylinder"] = mean_n1;
  state.counters["core_per_s"] = benchmark::Counter(static_cast<double>(core.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["queries_per_s"] = benchmark::Counter(queries * static_cast<double>(core.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["computed_pct"] = 100.0 * static_cast<double>(s.computed) / static_cast<double>(s.core_points);
  state.counters["median_lod95_mm"] = 1000 * s.median_lod95_m;
}

// The yardstick: nanoflann radius queries only, parallel the same way (TBB via the same grain).
struct Adaptor {
  const std::vector<Eigen::Vector3d>& p;
  std::size_t kdtree_get_point_count() const { return p.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return p[i][static_cast<Eigen::Index>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>, Adaptor, 3, std::uint32_t>;

void BM_RadiusQueryLoop(benchmark::State& state) {
  const Pair& p = pair_of(static_cast<std::size_t>(state.range(0)));
  const auto core = cores(p.ref, static_cast<std::size_t>(state.range(1)));
  const Adaptor ar{p.ref.positions}, ac{p.cmp.positions};
  std::size_t found = 0;
  for (auto _ : state) {
    // Building the trees is part of M3C2's time too, side by side as M3C2 builds them.
    std::unique_ptr<Tree> trp, tcp;
    tbb::parallel_invoke([&] { trp = std::make_unique<Tree>(3, ar, nanoflann::KDTreeSingleIndexAdaptorParams(16)); },
                         [&] { tcp = std::make_unique<Tree>(3, ac, nanoflann::KDTreeSingleIndexAdaptorParams(16)); });
    const Tree &tr = *trp, &tc = *tcp;
    std::vector<std::size_t> per(core.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, core.size(), 256), [&](const auto& range) {
      std::vector<std::pair<std::uint32_t, double>> hits;
      const nanoflann::SearchParams sp(32, 0.0f, false);
      const double r2 = kScale_m * kScale_m / 4;
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        std::size_t f = tr.radiusSearch(core[i].data(), r2, hits, sp);
        f += tr.radiusSearch(core[i].data(), r2, hits, sp);
        f += tc.radiusSearch(core[i].data(), r2, hits, sp);
        per[i] = f;
      }
    });
    for (std::size_t f : per) found += f;
  }
  benchmark::DoNotOptimize(found);
  state.counters["core_per_s"] = benchmark::Counter(static_cast<double>(core.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["queries_per_s"] = benchmark::Counter(3.0 * static_cast<double>(core.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void Sizes(benchmark::internal::Benchmark* b) {
  b->Args({1'000'000, 100'000})->Args({1'000'000, 1'000'000})->Args({10'000'000, 100'000})->Args({10'000'000, 1'000'000});
  b->Unit(benchmark::kMillisecond)->Iterations(1);
}
BENCHMARK(BM_M3C2)->Apply(Sizes);
BENCHMARK(BM_RadiusQueryLoop)->Apply(Sizes);

}  // namespace
}  // namespace pitlab::bench

// The point-cloud estimators at 200k, 1M, 2M and 20M points per epoch on the issue-8 pit pair
// (bench/pit_pair.hpp): trimmed point-to-plane ICP on a 1 % subsample, the transform applied to
// the whole moving cloud, TIN gridding at 0.1 m, and the whole chain (align, grid both epochs,
// difference, volume inside the crest) that seed 000 reports at 4 min for 200k points and 60 min
// for 2M. Counters: the transform's error against the known misregistration and the volume error.
#include <benchmark/benchmark.h>

#include <map>

#include "pit_pair.hpp"
#include "pitlab/estimators/icp.hpp"
#include "pitlab/estimators/volume.hpp"

namespace pitlab::bench {
namespace {

struct Epochs {
  PointCloud ref, mov;
};

const Epochs& epochs(std::size_t n) {
  static std::map<std::size_t, Epochs> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, Epochs{pit_epoch(0, n, 1, false), pit_epoch(1, n, 2, true)}).first;
  return it->second;
}

// pitlab's defaults: 1 % of the moving cloud as in seed 000, but at least 100,000 points.
estimators::IcpOptions seed_options() { return {}; }

void set_error_counters(benchmark::State& state, const estimators::IcpResult& r) {
  const TransformError e = transform_error(r.ref_from_mov);
  state.counters["rot_err_mdeg"] = 1000 * e.rotation_deg;
  state.counters["centre_err_mm"] = 1000 * e.centre_m;
  state.counters["corner_err_mm"] = 1000 * e.corner_m;
  state.counters["iterations"] = r.iterations;
  state.counters["converged"] = r.converged;
}

void BM_Icp(benchmark::State& state) {
  const Epochs& e = epochs(static_cast<std::size_t>(state.range(0)));
  estimators::IcpResult r;
  for (auto _ : state) r = estimators::icp(e.ref, e.mov, seed_options());
  set_error_counters(state, r);
}

void BM_TinGrid(benchmark::State& state) {
  const Epochs& e = epochs(static_cast<std::size_t>(state.range(0)));
  estimators::DemOptions d;
  d.resolution_m = 0.1;
  for (auto _ : state) benchmark::DoNotOptimize(estimators::grid_dem(e.ref, d));
}

// Align (ICP on 1 %, applied to all), grid both epochs at 0.1 m, difference inside the crest.
void BM_AlignAndDifference(benchmark::State& state) {
  const Epochs& e = epochs(static_cast<std::size_t>(state.range(0)));
  estimators::VolumeOptions vo;
  vo.mask = pit_pair().scene.mask;
  estimators::VolumeResult v;
  estimators::IcpResult r;
  for (auto _ : state) {
    r = estimators::icp(e.ref, e.mov, seed_options());
    PointCloud aligned = e.mov;
    estimators::transform_cloud(r.ref_from_mov, aligned);
    estimators::DemOptions d;
    d.resolution_m = 0.1;
    const estimators::Dem before = estimators::grid_dem(e.ref, d);
    const estimators::Dem after = estimators::grid_dem(aligned, d);
    v = estimators::volume(estimators::dem_difference(after.heights, before.heights), vo);
  }
  set_error_counters(state, r);
  state.counters["volume_err_pct"] = 100 * (-v.net_m3 / pit_pair().excavated_m3 - 1);
}

BENCHMARK(BM_Icp)->Arg(200'000)->Arg(1'000'000)->Arg(2'000'000)->Arg(20'000'000)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_TinGrid)->Arg(200'000)->Arg(1'000'000)->Arg(2'000'000)->Arg(20'000'000)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_AlignAndDifference)->Arg(200'000)->Arg(1'000'000)->Arg(2'000'000)->Arg(20'000'000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace pitlab::bench

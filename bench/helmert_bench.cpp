// Helmert estimation cost against the number of point pairs (10 to 10,000), and data snooping on
// 10 GCPs.
#include <benchmark/benchmark.h>

#include <random>

#include "pitlab/estimators/helmert.hpp"

namespace {

std::vector<pitlab::estimators::PointPair> pairs(int n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-500, 500);
  std::normal_distribution<double> g(0.0, 0.02);
  const pitlab::Similarity3 t{1.00002, Eigen::AngleAxisd(0.01, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(), {10, 20, 30}};
  std::vector<pitlab::estimators::PointPair> out;
  for (int i = 0; i < n; ++i) {
    pitlab::estimators::PointPair p;
    p.id = std::to_string(i);
    p.src = {u(rng), u(rng), 0.05 * u(rng)};
    p.dst = t * p.src + Eigen::Vector3d(g(rng), g(rng), g(rng));
    p.dst_sigma = Eigen::Vector3d::Constant(0.02);
    out.push_back(p);
  }
  return out;
}

void BM_HelmertEstimate(benchmark::State& state) {
  const auto p = pairs(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(pitlab::estimators::estimate_helmert(p).sigma0_squared);
  state.SetComplexityN(state.range(0));
}

void BM_SnoopTenGcps(benchmark::State& state) {
  auto p = pairs(10);
  p[3].dst.x() += 0.3;
  for (auto _ : state) benchmark::DoNotOptimize(pitlab::estimators::snoop_blunders(p).rejected.size());
}

}  // namespace

BENCHMARK(BM_HelmertEstimate)->RangeMultiplier(10)->Range(10, 10000)->Complexity(benchmark::oN)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SnoopTenGcps)->Unit(benchmark::kMicrosecond);

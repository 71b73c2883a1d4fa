// Scene construction and DSM ray casting: how long a 1 km open pit takes to build, and how many
// vertical rays per second the AABB-tree surface sampler answers (the cost of every DSM).
#include <benchmark/benchmark.h>

#include <numbers>
#include <random>

#include "pitlab/scenes/open_pit.hpp"
#include "pitlab/scenes/surface.hpp"

namespace {

pitlab::scenes::OpenPitOptions km_pit() {
  pitlab::scenes::OpenPitOptions o;
  for (int i = 0; i < 28; ++i) {
    const double t = 2 * std::numbers::pi * i / 28;
    o.floor.emplace_back(90 * std::cos(t), 55 * std::sin(t));
  }
  o.extent_min_x_m = o.extent_min_y_m = -500;
  o.extent_max_x_m = o.extent_max_y_m = 500;
  return o;
}

void BM_BuildOpenPitSolid(benchmark::State& state) {
  const auto o = km_pit();
  for (auto _ : state) benchmark::DoNotOptimize(pitlab::scenes::make_open_pit_solid(o, 1).number_of_faces());
}

void BM_SurfaceHeightRays(benchmark::State& state) {
  const pitlab::Mesh m = pitlab::scenes::make_open_pit_solid(km_pit(), 1);
  const pitlab::scenes::SurfaceSampler s(m);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-490, 490);
  for (auto _ : state) benchmark::DoNotOptimize(s.height(u(rng), u(rng)));
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Dsm1m(benchmark::State& state) {
  const pitlab::Mesh m = pitlab::scenes::make_open_pit_solid(km_pit(), 1);
  const pitlab::scenes::SurfaceSampler s(m);
  for (auto _ : state) benchmark::DoNotOptimize(s.dsm({-500, 500, 1.0, -1.0}, 1000, 1000, pitlab::Frame()).values.data());
  state.counters["cells_per_s"] = benchmark::Counter(1e6 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_BuildOpenPitSolid)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SurfaceHeightRays);
BENCHMARK(BM_Dsm1m)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

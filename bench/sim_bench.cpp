// Simulation costs: POV-Ray render time per image of the pool scene at two resolutions (the real
// povray, one process, one thread: multiply by the cores for a flight), the ray-cast sampler's
// points per second, and the laser scanner's rays per second.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/scenes/povray.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/sim/flight.hpp"
#include "pitlab/sim/raycast.hpp"
#include "pitlab/sim/render.hpp"

namespace {
namespace fs = std::filesystem;

const pitlab::scenes::BuiltScene& pool() {
  static const pitlab::scenes::BuiltScene scene = [] {
    const fs::path dir = fs::temp_directory_path() / "pitlab_bench_pool";
    fs::create_directories(dir);
    pitlab::write_text_atomically(dir / "pool.yaml", "name: pool\nanchor: {lat_deg: 47.5, lon_deg: 19.0, h_m: 110}\npool: {}\n");
    auto s = pitlab::scenes::build_scene(pitlab::scenes::load_scene(dir / "pool.yaml"));
    pitlab::write_text_atomically(dir / "scene.inc", pitlab::scenes::povray_scene(s));
    return s;
  }();
  return scene;
}

// One nadir image over the pool from 30 m, rendered at W x 2/3 W with +A0.1; no cache hits (the
// cache directory is emptied each iteration).
void BM_RenderPoolImage(benchmark::State& state) {
  pool();
  const fs::path dir = fs::temp_directory_path() / "pitlab_bench_pool";
  pitlab::Camera cam;
  cam.width_px = static_cast<int>(state.range(0));
  cam.height_px = cam.width_px * 2 / 3;
  cam.fx_px = cam.fy_px = 0.75 * cam.width_px;
  cam.cx_px = (cam.width_px - 1) / 2.0, cam.cy_px = (cam.height_px - 1) / 2.0;
  pitlab::Pose pose;
  pose.world_from_cam = pitlab::sim::world_from_camera(0, 0, 0);
  pose.centre = {0, 0, 30};
  for (auto _ : state) {
    fs::remove_all(dir / "cache");
    pitlab::sim::render_images(dir / "scene.inc", {{"bench", cam, pose, dir / "bench.png"}}, {0.1, 3, 1, dir / "cache"});
  }
  state.counters["pixels"] = static_cast<double>(cam.width_px) * cam.height_px;
}

void BM_RaycastCloud(benchmark::State& state) {
  const pitlab::RayCaster ground(pool().ground.mesh);
  pitlab::sim::PlanOptions o;
  o.altitude_agl_m = 30, o.forward_overlap = 0.8, o.side_overlap = 0.7, o.datum_m = 0.0;
  const auto plan = pitlab::sim::plan_flight(o, {pitlab::sim::camera_preset("dji_fc6310s"), 0.2}, pool().extent.outer, ground);
  pitlab::sim::RaycastOptions ro;
  std::size_t points = 0;
  for (auto _ : state) points += pitlab::sim::raycast_cloud(plan, ground, ro, pitlab::Frame()).size();
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
}

void BM_LaserScan(benchmark::State& state) {
  const pitlab::RayCaster ground(pool().ground.mesh);
  pitlab::sim::ScanOptions o;
  o.station = {-16, -10, 1.6};
  o.step_deg = 0.25;
  std::size_t rays = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(pitlab::sim::laser_scan(ground, o, pitlab::Frame()).size());
    rays += static_cast<std::size_t>(360 / o.step_deg * 90 / o.step_deg);
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_RenderPoolImage)->Arg(300)->Arg(600)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_RaycastCloud)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LaserScan)->Unit(benchmark::kMillisecond);

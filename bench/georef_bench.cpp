// Cost of georeferencing a block: Helmert after SfM against the GCP-constrained bundle adjustment,
// and the plain bundle adjustment of the same block for scale. A synthetic nadir block (6 lines x
// 10 images at 50 m, 3000 points, 0.3 px noise, 10 GCPs of which 7 control), started at the truth
// moved by a similarity, so every variant does the same work every iteration.
#include <benchmark/benchmark.h>

#include <random>

#include "pitlab/estimators/georef.hpp"

namespace pitlab::estimators {
namespace {

struct GeorefCase {
  BundleProblem model;
  GcpSet gcps;
  std::vector<TargetObservation> observations;
};

const GeorefCase& georef_case() {
  static const GeorefCase c = [] {
    GeorefCase g;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> px(0.0, 0.3);
    std::uniform_real_distribution<double> ux(-20, 110), uy(-20, 95), uz(-5, 5);
    Camera& cam = g.model.camera;
    cam.width_px = 1000, cam.height_px = 750, cam.fx_px = cam.fy_px = 900, cam.cx_px = 499.5, cam.cy_px = 374.5;
    for (int line = 0; line < 6; ++line)
      for (int k = 0; k < 10; ++k) {
        Pose p;
        p.world_from_cam << 1, 0, 0, 0, -1, 0, 0, 0, -1;
        p.centre = {k * 10.0, line * 15.0, 50.0};
        g.model.poses.push_back(p);
      }
    auto observe = [&](const Eigen::Vector3d& x, auto&& add) {
      for (std::size_t im = 0; im < g.model.poses.size(); ++im)
        if (const auto q = cam.project(g.model.poses[im].cam_from_world_point(x)); q && cam.in_image(*q))
          add(static_cast<int>(im), Eigen::Vector2d(*q + Eigen::Vector2d(px(rng), px(rng))));
    };
    for (int i = 0; i < 3000; ++i) {
      g.model.points.emplace_back(ux(rng), uy(rng), uz(rng));
      observe(g.model.points.back(), [&](int im, const Eigen::Vector2d& q) { g.model.observations.push_back({im, i, q}); });
    }
    for (int t = 0; t < 10; ++t) {
      const Eigen::Vector3d x(5 + (t % 5) * 20.0, 5 + (t / 5) * 60.0, 0.0);
      std::string id(1, t % 3 == 2 ? 'C' : 'G');
      id += std::to_string(t);
      g.gcps.points.push_back({id, t % 3 == 2 ? GcpRole::Check : GcpRole::Control, x, Eigen::Vector3d(0.02, 0.02, 0.04)});
      observe(x, [&](int im, const Eigen::Vector2d& q) { g.observations.push_back({id, im, q, q, 1.0}); });
    }
    const Similarity3 s{0.3, Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {10, 20, 5}};
    for (auto& p : g.model.poses) p.centre = s * p.centre, p.world_from_cam = s.rotation * p.world_from_cam;
    for (auto& x : g.model.points) x = s * x;
    return g;
  }();
  return c;
}

void BM_GeorefHelmert(benchmark::State& state) {
  const GeorefCase& c = georef_case();
  for (auto _ : state) benchmark::DoNotOptimize(georeference(c.model, c.gcps, c.observations));
}

void BM_GeorefGcpBundle(benchmark::State& state) {
  const GeorefCase& c = georef_case();
  GeorefOptions o;
  o.method = GeorefMethod::GcpBundle;
  for (auto _ : state) benchmark::DoNotOptimize(georeference(c.model, c.gcps, c.observations, o));
}

void BM_PlainBundle(benchmark::State& state) {
  const GeorefCase& c = georef_case();
  for (auto _ : state) {
    BundleProblem b = c.model;
    BundleOptions o;
    o.fixed_images = {0, 1};
    benchmark::DoNotOptimize(bundle_adjust(b, o));
  }
}

BENCHMARK(BM_GeorefHelmert)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeorefGcpBundle)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlainBundle)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pitlab::estimators

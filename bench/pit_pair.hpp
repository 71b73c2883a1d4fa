// The benchmark epoch pair of issue 8 (scenes/pit_floor_cut.yaml): a terraced pit (6 benches of
// 10 m round a 90 m x 55 m floor), its second epoch with the floor excavated 5 m deep (7.5 % of
// the 480 m x 390 m area, left in: ICP must reject it), 3 cm noise per axis, the second epoch
// misregistered by 1.2 degrees and 2.2 m. Points are drawn at uniform random (x, y) on the bilinear surface of each
// epoch's 0.25 m DSM (ray cast once), so 20 million points take seconds to make; that surface is
// the truth the volumes are checked against.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "pitlab/core/point_cloud.hpp"
#include "pitlab/core/transform.hpp"
#include "pitlab/estimators/dem.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/scenes/surface.hpp"

namespace pitlab::bench {

constexpr double kHalfX_m = 240.0, kHalfY_m = 195.0, kNoise_m = 0.03;

struct PitPair {
  scenes::BuiltScene scene;
  Raster dsm[2];  // epochs 0 and 1 at 0.25 m
  double excavated_m3 = 0.0;
};

inline Similarity3 misregistration() {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  return Similarity3::rigid(Eigen::AngleAxisd(1.2 * std::numbers::pi / 180, axis).toRotationMatrix(), {1.6, -1.2, 0.9});
}

inline const PitPair& pit_pair() {
  static const PitPair p = [] {
    PitPair q;
    q.scene = scenes::build_scene(scenes::load_scene(std::filesystem::path(PITLAB_SOURCE_DIR) / "scenes/pit_floor_cut.yaml"));
    const GeoTransform g{-kHalfX_m - 1, kHalfY_m + 1, 0.25, -0.25};
    const int w = static_cast<int>((2 * kHalfX_m + 2) / 0.25), h = static_cast<int>((2 * kHalfY_m + 2) / 0.25);
    for (int e = 0; e < 2; ++e) q.dsm[e] = scenes::SurfaceSampler(q.scene.epochs[static_cast<std::size_t>(e)].ground.mesh).dsm(g, w, h, q.scene.frame);
    q.excavated_m3 = q.scene.epochs[1].excavated_m3;
    return q;
  }();
  return p;
}

// n points of epoch e (0 or 1), moved by misregistration() when `misregistered`.
inline PointCloud pit_epoch(int e, std::size_t n, std::uint64_t seed, bool misregistered) {
  const PitPair& p = pit_pair();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-kHalfX_m, kHalfX_m), uy(-kHalfY_m, kHalfY_m);
  std::normal_distribution<double> noise(0.0, kNoise_m);
  PointCloud c;
  c.frame = p.scene.frame;
  c.positions.reserve(n);
  const Similarity3 error = misregistration();
  while (c.positions.size() < n) {
    const double x = ux(rng), y = uy(rng);
    const double z = estimators::sample_bilinear(p.dsm[e], {x, y});
    if (std::isnan(z)) continue;
    Eigen::Vector3d q(x + noise(rng), y + noise(rng), z + noise(rng));
    c.positions.push_back(misregistered ? error * q : q);
  }
  return c;
}

// How far ref_from_mov is from undoing the misregistration: rotation angle (degrees) and the
// displacement at the area's centre and farthest corner (metres).
struct TransformError {
  double rotation_deg, centre_m, corner_m;
};
inline TransformError transform_error(const Similarity3& ref_from_mov) {
  const Similarity3 e = ref_from_mov * misregistration();
  const Eigen::Vector3d corner(kHalfX_m, kHalfY_m, 0);
  return {Eigen::AngleAxisd(e.rotation).angle() * 180 / std::numbers::pi, e.translation.norm(), (e * corner - corner).norm()};
}

}  // namespace pitlab::bench

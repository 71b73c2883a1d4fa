// Test truth for the point-cloud estimators: a terraced open pit (scenes/) with a second epoch in
// which the whole floor is excavated by a known volume, and clouds sampled from the true surfaces
// at random (x, y) with Gaussian noise, as a dense-matching cloud would be.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/core/point_cloud.hpp"
#include "pitlab/core/transform.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/scenes/surface.hpp"

namespace pitlab::test {

// scenes/pit_floor_cut.yaml: 6 benches of 10 m round a 90 m x 55 m elliptic floor; the second
// epoch deepens the floor by 5 m (walls at 60 degrees, 3 m inside the toe): ~14,000 m^2, 11 % of
// the sampled 400 m x 320 m area.
inline scenes::BuiltScene pit_two_epochs() {
  return scenes::build_scene(scenes::load_scene(std::filesystem::path(PITLAB_SOURCE_DIR) / "scenes/pit_floor_cut.yaml"));
}

constexpr double kSampledHalfX_m = 200.0, kSampledHalfY_m = 160.0;

// `density` points per m^2 at uniform random (x, y) in the sampled area, z on the surface, then
// isotropic Gaussian noise of `sigma_m` per axis.
inline PointCloud sample_surface(const Mesh& mesh, const Frame& frame, double density, double sigma_m, std::uint64_t seed,
                                 double half_x = kSampledHalfX_m, double half_y = kSampledHalfY_m) {
  const scenes::SurfaceSampler s(mesh);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-half_x, half_x), uy(-half_y, half_y);
  std::normal_distribution<double> noise(0.0, sigma_m);
  PointCloud c;
  c.frame = frame;
  const auto n = static_cast<std::size_t>(density * 4 * half_x * half_y);
  c.positions.reserve(n);
  while (c.positions.size() < n) {
    const double x = ux(rng), y = uy(rng);
    if (const auto z = s.height(x, y)) c.positions.push_back(Eigen::Vector3d(x, y, *z) + test::draws(noise, noise, noise, rng));
  }
  return c;
}

// A georeferencing error of the kind the seed removes by ICP: 1.2 degrees about a tilted axis
// through the pit centre and a 2.2 m shift (mov = error(truth)).
inline Similarity3 epoch_misregistration() {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  return Similarity3::rigid(Eigen::AngleAxisd(1.2 * std::numbers::pi / 180, axis).toRotationMatrix(), {1.6, -1.2, 0.9});
}

}  // namespace pitlab::test

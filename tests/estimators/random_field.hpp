// Test helper: Gaussian random fields with an exactly known (spherical) covariance, the truth
// the variogram fit and the ICP's correlated covariance are checked against.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "pitlab/core/raster.hpp"

namespace pitlab::test {

// A Gaussian random field on a w x h grid of 1 m cells whose covariance is exactly spherical of
// range a = 2 rho and sill 1: the plane z = 0 of 3D white noise averaged over balls of radius
// rho (the overlap volume of two balls at distance h is the spherical model; a plane section of
// an isotropic 3D field keeps its covariance). Discretised on the cells, so its range is 2 rho
// to within about a cell.
inline Raster spherical_field(int w, int h, int rho, std::uint64_t seed, const Frame& frame = Frame{}) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  const int pad = rho, nx = w + 2 * pad, ny = h + 2 * pad, nz = 2 * rho + 1;
  std::vector<double> noise(static_cast<std::size_t>(nx) * ny * nz);
  for (double& v : noise) v = normal(rng);
  std::vector<std::array<int, 3>> ball;
  for (int dz = -rho; dz <= rho; ++dz)
    for (int dy = -rho; dy <= rho; ++dy)
      for (int dx = -rho; dx <= rho; ++dx)
        if (dx * dx + dy * dy + dz * dz <= rho * rho) ball.push_back({dx, dy, dz});
  const double norm = 1.0 / std::sqrt(static_cast<double>(ball.size()));
  Raster r = Raster::filled(w, h, {0, static_cast<double>(h), 1, -1}, frame, 0.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (const auto& b : ball)
        s += noise[(static_cast<std::size_t>(b[2] + rho) * ny + static_cast<std::size_t>(y + pad + b[1])) * nx + static_cast<std::size_t>(x + pad + b[0])];
      r.at(x, y) = s * norm;
    }
  return r;
}

}  // namespace pitlab::test

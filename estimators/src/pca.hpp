// Principal components of a neighbourhood, for the normals and plane fits of estimators/ (M3C2,
// plane fits). Internal to estimators/.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cstdint>
#include <utility>
#include <vector>

namespace pitlab::estimators::detail {

struct Pca {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();    // of the scatter matrix, ascending
  Eigen::Matrix3d eigenvectors = Eigen::Matrix3d::Identity();  // column 0: the plane's normal
};

// The mean of the points at `hits` (k-d tree results: index, squared distance) and the eigen
// decomposition of their scatter matrix about it (sum of outer products; the covariance times n).
// Eigen's iterative solver, not computeDirect: the closed form loses digits in the eigenvectors of
// nearly flat neighbourhoods, and a normal off by 1e-6 moves an M3C2 distance by 1e-6 of the radius.
// `hits` must not be empty.
inline Pca pca_of(const std::vector<Eigen::Vector3d>& pts, const std::vector<std::pair<std::uint32_t, double>>& hits) {
  Pca p;
  for (const auto& h : hits) p.mean += pts[h.first];
  p.mean /= static_cast<double>(hits.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& h : hits) {
    const Eigen::Vector3d d = pts[h.first] - p.mean;
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
  p.eigenvalues = es.eigenvalues();
  p.eigenvectors = es.eigenvectors();
  return p;
}

}  // namespace pitlab::estimators::detail

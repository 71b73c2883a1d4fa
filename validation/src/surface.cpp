#include "pitlab/validation/surface.hpp"

#include <tbb/parallel_for.h>


namespace pitlab::validation {

std::vector<double> surface_distances(const std::vector<Eigen::Vector3d>& points, const RayCaster& truth, const Similarity3& truth_from_estimate) {
  std::vector<double> d(points.size());
  tbb::parallel_for(std::size_t{0}, points.size(), [&](std::size_t i) { d[i] = truth.nearest(truth_from_estimate * points[i]).signed_distance; });
  return d;
}

}  // namespace pitlab::validation

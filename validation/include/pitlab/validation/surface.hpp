// Points against a true surface: each point's signed distance to the nearest point of the scene's
// mesh (core RayCaster::nearest, a CGAL AABB tree), positive above a ground face or in front of a
// wall. The measure of a dense cloud's accuracy that needs no gridding (docs/reconstruction.md);
// the points are first moved by `truth_from_estimate` (e.g. the similarity of the estimated onto
// the true camera centres, validation/poses.hpp, which removes the georeferencing error and
// leaves the reconstruction's own). Frame and units: the mesh's (local ENU metres in scenes/).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "pitlab/core/ray_caster.hpp"
#include "pitlab/core/transform.hpp"

namespace pitlab::validation {

std::vector<double> surface_distances(const std::vector<Eigen::Vector3d>& points, const RayCaster& truth,
                                      const Similarity3& truth_from_estimate = {});

}  // namespace pitlab::validation

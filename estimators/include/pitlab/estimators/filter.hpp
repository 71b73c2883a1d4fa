// Cleaning of point clouds before gridding: the statistical outlier filter every photogrammetry
// and point-cloud tool applies to matched points (a mismatched pair of features with a small
// disparity triangulates metres to hundreds of metres off the surface, and one such point drags a
// TIN's triangles and a volume with it), and clipping to an area of interest.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "pitlab/core/point_cloud.hpp"
#include "pitlab/core/polygon.hpp"

namespace pitlab::estimators {

// Statistical outlier removal (Rusu et al. 2008, Robotics and Autonomous Systems 56(11); PCL's
// StatisticalOutlierRemoval and CloudCompare's SOR filter): for each point the mean distance to
// its k nearest neighbours; a point is an outlier when that mean exceeds the mean of all points'
// means plus n_sigma of their standard deviation. Distances in the cloud's units (metres).
struct OutlierOptions {
  int neighbours = 8;
  double n_sigma = 3.0;
  std::string problem() const;  // empty when usable
};

struct OutlierResult {
  std::vector<std::size_t> kept;  // indices into the input, ascending
  std::size_t removed = 0;
  double mean_m = 0.0, sd_m = 0.0, threshold_m = 0.0;  // of the mean neighbour distances
};

// Throws InputError for bad options or non-finite coordinates. Clouds of at most k points are
// kept whole (no statistics to judge them by).
OutlierResult statistical_outliers(const PointCloud& cloud, const OutlierOptions& options = {});

// Indices (ascending) of the points whose horizontal position lies inside `area` (same frame;
// InputError otherwise).
std::vector<std::size_t> inside(const PointCloud& cloud, const Polygon& area);

// A threshold on a point's own value: one of the cloud's fields (the sparse cloud's track_length
// and reprojection_error_px, a dense cloud's views or sigma_m, a LAS file's classification) or a
// coordinate (x, y, z) or, where the cloud has normals, a normal's component (nx, ny, nz: a
// dense cloud's nz > 0.26 keeps the surface sloping less than 75 degrees), compared with a number. NaN satisfies no comparison but "!=".
struct FieldCondition {
  enum class Op { Less, LessEqual, Greater, GreaterEqual, Equal, NotEqual };
  std::string field;
  Op op = Op::Less;
  double value = 0.0;
};
// Parses "FIELD OP NUMBER" (OP one of < <= > >= == !=, spaces optional, e.g. "track_length>=3");
// throws InputError naming the text otherwise.
FieldCondition parse_field_condition(const std::string& text);
// Indices (ascending) of the points satisfying every condition; InputError naming a field the
// cloud lacks (and the fields it has).
std::vector<std::size_t> satisfying(const PointCloud& cloud, const std::vector<FieldCondition>& conditions);

}  // namespace pitlab::estimators

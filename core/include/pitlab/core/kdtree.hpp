// A nanoflann k-d tree over a vector of 3D points (float64), for nearest-neighbour queries: ICP,
// normals, M3C2 and the filters in estimators/, the dense cloud's completeness in validation/. The
// points must outlive the tree.
#pragma once

#include <nanoflann.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace pitlab {

struct PointsAdaptor {
  const std::vector<Eigen::Vector3d>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return points[i][static_cast<Eigen::Index>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

class KdTree3 {
 public:
  explicit KdTree3(const std::vector<Eigen::Vector3d>& points)
      : adaptor_{points}, tree_(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}

  // Nearest point to q: its index and squared distance. The tree must not be empty.
  std::uint32_t nearest(const Eigen::Vector3d& q, double* squared_distance) const {
    std::uint32_t index = 0;
    tree_.knnSearch(q.data(), 1, &index, squared_distance);
    return index;
  }
  // The k nearest (fewer if the tree is smaller); returns how many were found.
  std::size_t knn(const Eigen::Vector3d& q, std::size_t k, std::uint32_t* indices, double* squared_distances) const {
    return tree_.knnSearch(q.data(), k, indices, squared_distances);
  }
  // Every point strictly within sqrt(squared_radius) of q, unsorted, into `out` (cleared first).
  void radius(const Eigen::Vector3d& q, double squared_radius, std::vector<std::pair<std::uint32_t, double>>& out) const {
    tree_.radiusSearch(q.data(), squared_radius, out, nanoflann::SearchParams(32, 0.0f, false));
  }
  // The same search with a caller's result set (nanoflann's RadiusResultSet interface: addPoint,
  // worstDist, full, size), so that points can be filtered or reduced without being stored.
  template <class ResultSet>
  void search(const Eigen::Vector3d& q, ResultSet& result) const {
    tree_.findNeighbors(result, q.data(), nanoflann::SearchParams(32, 0.0f, false));
  }

 private:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>, PointsAdaptor, 3,
                                                   std::uint32_t>;
  PointsAdaptor adaptor_;
  Tree tree_;
};

}  // namespace pitlab

// Ray casting against a triangle mesh (CGAL AABB tree): the first surface point along a ray, the
// highest surface above (x, y), and line-of-sight tests. Coordinates are the mesh's (e.g. local ENU
// metres). Used by scenes (DSMs, target heights) and sim (footprints, the ray-cast point sampler,
// terrestrial scans).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "pitlab/core/mesh.hpp"

namespace pitlab {

class RayCaster {
 public:
  explicit RayCaster(const Mesh& mesh);  // keeps a reference: the mesh must outlive the caster
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  struct Hit {
    Eigen::Vector3d point;
    double distance = 0.0;  // along the ray, in units of |direction| = 1
    Mesh::Face_index face;
  };
  // First intersection of the ray origin + t direction, t > 0 (direction need not be unit).
  std::optional<Hit> first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
  // Height of the highest surface above (x, y); nullopt off the mesh. On a vertical wall the top of
  // the wall.
  std::optional<double> height(double x, double y) const;
  // Whether the segment from `from` to `to` is free of the surface except within `tolerance` of
  // `to` (the target point itself lies on the surface).
  bool visible(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double tolerance) const;
  double top_z() const { return top_z_; }  // above every vertex

  // The surface point nearest to p and its distance, signed by the side of the nearest face
  // (positive on the side its normal points to: above a ground face, in front of a wall, for a
  // mesh whose faces turn counter-clockwise seen from outside, as scenes/ builds them). The
  // distance-query tree is built on the first call (thread-safe).
  struct Nearest {
    Eigen::Vector3d point;
    double signed_distance = 0.0;
    Eigen::Vector3d normal;  // unit normal of the nearest face
    Mesh::Face_index face;
  };
  Nearest nearest(const Eigen::Vector3d& p) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
  const Mesh& mesh_;
  double top_z_ = 0.0;
};

}  // namespace pitlab

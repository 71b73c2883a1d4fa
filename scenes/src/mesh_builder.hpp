// Internal: builds a triangle Mesh from planar polygons, orienting each by the outward normal the
// caller names, so that solids come out consistently oriented without hand-ordering vertices.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "pitlab/core/mesh.hpp"
#include "pitlab/scenes/material.hpp"

namespace pitlab::scenes {

class MeshBuilder {
 public:
  using Index = Mesh::Vertex_index;
  MeshBuilder() : material_(material_map(mesh_)) {}
  Index vertex(const Eigen::Vector3d& p) { return mesh_.add_vertex(MeshPoint(p.x(), p.y(), p.z())); }
  // A convex planar polygon (>= 3 vertices in order around it), fan-triangulated from its first
  // vertex, oriented so that its normal has a positive component along `outward`.
  void polygon(std::vector<Index> v, const Eigen::Vector3d& outward, Material material);
  // Triangles of one patch, already oriented by the caller (e.g. by an exact 2D predicate, since a
  // normal computed from nearly collinear points can have the wrong sign), added in an order in
  // which each shares an edge with what is already built: Surface_mesh refuses a face that would
  // leave a vertex with two separate fans, which an arbitrary order of a triangulation can do.
  void patch(const std::vector<std::array<Index, 3>>& triangles, Material material);
  // A triangle exactly as given (no reorientation); returns its face.
  Mesh::Face_index triangle(Index a, Index b, Index c, Material material);
  Mesh& mesh() { return mesh_; }
  Mesh take() { return std::move(mesh_); }

 private:
  Eigen::Vector3d point(Index i) const {
    const auto& p = mesh_.point(i);
    return {p.x(), p.y(), p.z()};
  }
  Mesh mesh_;
  Mesh::Property_map<Mesh::Face_index, Material> material_;
};

}  // namespace pitlab::scenes

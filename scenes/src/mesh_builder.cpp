#include "mesh_builder.hpp"

#include <algorithm>
#include <stdexcept>

namespace pitlab::scenes {

void MeshBuilder::polygon(std::vector<Index> v, const Eigen::Vector3d& outward, Material material) {
  if (v.size() < 3) throw std::logic_error("MeshBuilder::polygon needs 3 vertices");
  // Newell's method gives the polygon normal robustly even with collinear runs of vertices.
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < v.size(); ++i) n += point(v[i]).cross(point(v[(i + 1) % v.size()]));
  if (n.dot(outward) < 0) std::reverse(v.begin(), v.end());
  for (std::size_t i = 1; i + 1 < v.size(); ++i) {
    // Skip slivers from collinear runs (e.g. several deck vertices along one skirt edge).
    const Eigen::Vector3d a = point(v[0]), b = point(v[i]), c = point(v[i + 1]);
    if ((b - a).cross(c - a).squaredNorm() == 0.0) continue;
    const auto f = mesh_.add_face(v[0], v[i], v[i + 1]);
    if (f == Mesh::null_face()) throw std::logic_error("MeshBuilder: face would make the mesh non-manifold");
    material_[f] = material;
  }
}

void MeshBuilder::patch(const std::vector<std::array<Index, 3>>& triangles, Material material) {
  std::vector<bool> done(triangles.size(), false);
  std::size_t left = triangles.size();
  while (left > 0) {
    bool progress = false;
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      if (done[i]) continue;
      const auto& t = triangles[i];
      bool attached = false, isolated = true;
      for (int k = 0; k < 3; ++k) {
        // An existing halfedge in the opposite direction means this triangle continues a built fan.
        attached = attached || mesh_.halfedge(t[static_cast<std::size_t>((k + 1) % 3)], t[static_cast<std::size_t>(k)]) != Mesh::null_halfedge();
        isolated = isolated && mesh_.is_isolated(t[static_cast<std::size_t>(k)]);
      }
      if (!attached && !isolated) continue;
      triangle(t[0], t[1], t[2], material);
      done[i] = true;
      --left;
      progress = true;
    }
    if (!progress) throw std::logic_error("MeshBuilder::patch: triangles do not form a connected patch");
  }
}

Mesh::Face_index MeshBuilder::triangle(Index a, Index b, Index c, Material material) {
  const auto f = mesh_.add_face(a, b, c);
  if (f == Mesh::null_face()) throw std::logic_error("MeshBuilder: face would make the mesh non-manifold");
  material_[f] = material;
  return f;
}

}  // namespace pitlab::scenes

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

}  // namespace pitlab::scenes

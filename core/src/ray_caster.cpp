#include "pitlab/core/ray_caster.hpp"

#include <Eigen/Geometry>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <mutex>

namespace pitlab {

using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Traits = CGAL::AABB_traits<MeshKernel, Primitive>;
struct RayCaster::Tree {
  CGAL::AABB_tree<Traits> tree;
  std::once_flag distance_tree;
};

RayCaster::RayCaster(const Mesh& mesh) : tree_(std::make_unique<Tree>()), mesh_(mesh) {
  tree_->tree.insert(faces(mesh).first, faces(mesh).second, mesh);
  tree_->tree.build();
  top_z_ = tree_->tree.bbox().zmax() + 1.0;
}

RayCaster::~RayCaster() = default;

std::optional<RayCaster::Hit> RayCaster::first_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  const MeshKernel::Ray_3 ray(MeshPoint(o.x(), o.y(), o.z()), MeshKernel::Vector_3(d.x(), d.y(), d.z()));
  const auto hit = tree_->tree.first_intersection(ray);
  if (!hit) return std::nullopt;
  Eigen::Vector3d p;
  if (const auto* q = boost::get<MeshPoint>(&hit->first)) {
    p = {q->x(), q->y(), q->z()};
  } else if (const auto* s = boost::get<MeshKernel::Segment_3>(&hit->first)) {
    // The ray runs in a triangle's plane: the segment end nearer the origin is the first point.
    const Eigen::Vector3d a(s->source().x(), s->source().y(), s->source().z()), b(s->target().x(), s->target().y(), s->target().z());
    p = (a - o).squaredNorm() < (b - o).squaredNorm() ? a : b;
  } else {
    return std::nullopt;
  }
  return Hit{p, (p - o).norm() / d.norm(), hit->second};
}

std::optional<double> RayCaster::height(double x, double y) const {
  const auto hit = first_hit({x, y, top_z_}, {0, 0, -1});
  if (!hit) return std::nullopt;
  return hit->point.z() + 0.0;  // + 0.0 turns the -0.0 of a ray meeting z = 0 into 0.0
}

bool RayCaster::visible(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double tolerance) const {
  const Eigen::Vector3d d = to - from;
  const auto hit = first_hit(from, d);
  return !hit || (hit->point - from).norm() >= d.norm() - tolerance;
}

RayCaster::Nearest RayCaster::nearest(const Eigen::Vector3d& p) const {
  std::call_once(tree_->distance_tree, [this] { tree_->tree.accelerate_distance_queries(); });
  const MeshPoint q(p.x(), p.y(), p.z());
  const auto [c, face] = tree_->tree.closest_point_and_primitive(q);
  const Eigen::Vector3d cp(c.x(), c.y(), c.z());
  Eigen::Vector3d v[3];
  int k = 0;
  for (const auto vi : vertices_around_face(halfedge(face, mesh_), mesh_)) {
    const MeshPoint& m = mesh_.point(vi);
    if (k < 3) v[k++] = {m.x(), m.y(), m.z()};
  }
  const Eigen::Vector3d normal = (v[1] - v[0]).cross(v[2] - v[0]).normalized();
  const double d = (p - cp).norm();
  return {cp, normal.dot(p - cp) < 0 ? -d : d, normal, face};
}

}  // namespace pitlab

#include "pitlab/scenes/surface.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "pitlab/core/progress.hpp"

namespace pitlab::scenes {
namespace PMP = CGAL::Polygon_mesh_processing;

using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Traits = CGAL::AABB_traits<MeshKernel, Primitive>;
struct SurfaceSampler::Tree {
  CGAL::AABB_tree<Traits> tree;
};

std::string solid_problem(const Mesh& mesh) {
  if (mesh.is_empty()) return "mesh is empty";
  if (!CGAL::is_triangle_mesh(mesh)) return "mesh has non-triangular faces";
  if (!CGAL::is_closed(mesh)) return "mesh is not closed (it has border edges)";
  if (PMP::does_self_intersect(mesh)) return "mesh intersects itself";
  if (!PMP::is_outward_oriented(mesh)) return "mesh faces are not oriented outwards";
  return {};
}

double enclosed_volume(const Mesh& mesh) { return PMP::volume(mesh); }

SurfaceSampler::SurfaceSampler(const Mesh& mesh) : tree_(std::make_unique<Tree>()) {
  tree_->tree.insert(faces(mesh).first, faces(mesh).second, mesh);
  tree_->tree.build();
  tree_->tree.accelerate_distance_queries();
  top_z_ = tree_->tree.bbox().zmax() + 1.0;
}

SurfaceSampler::~SurfaceSampler() = default;

std::optional<double> SurfaceSampler::height(double x, double y) const {
  const MeshKernel::Ray_3 ray(MeshPoint(x, y, top_z_), MeshKernel::Direction_3(0, 0, -1));
  const auto hit = tree_->tree.first_intersection(ray);
  if (!hit) return std::nullopt;
  // + 0.0 turns the -0.0 of a ray meeting the z = 0 plane into 0.0.
  if (const auto* p = boost::get<MeshPoint>(&hit->first)) return p->z() + 0.0;
  if (const auto* s = boost::get<MeshKernel::Segment_3>(&hit->first))
    return std::max(s->source().z(), s->target().z()) + 0.0;
  return std::nullopt;
}

Raster SurfaceSampler::dsm(const GeoTransform& grid, int width, int height_cells, const Frame& frame) const {
  Raster r = Raster::filled(width, height_cells, grid, frame);
  // Large DSMs take seconds: report progress (a bar on a terminal, log lines otherwise).
  const bool large = static_cast<double>(width) * height_cells > 1e6;
  Progress progress("DSM rows", static_cast<std::size_t>(height_cells), large ? ProgressStyle::Auto : ProgressStyle::Silent);
  tbb::parallel_for(0, height_cells, [&](int row) {
    for (int col = 0; col < width; ++col) {
      const Eigen::Vector2d c = grid.cell_center(col, row);
      if (auto z = height(c.x(), c.y())) r.at(col, row) = *z;
    }
    progress.advance();
  });
  return r;
}

}  // namespace pitlab::scenes

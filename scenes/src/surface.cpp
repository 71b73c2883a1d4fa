#include "pitlab/scenes/surface.hpp"

#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <stdexcept>

#include "mesh_builder.hpp"
#include "pitlab/core/progress.hpp"

namespace pitlab::scenes {
namespace PMP = CGAL::Polygon_mesh_processing;

std::string solid_problem(const Mesh& mesh) {
  if (mesh.is_empty()) return "mesh is empty";
  if (!CGAL::is_triangle_mesh(mesh)) return "mesh has non-triangular faces";
  if (!CGAL::is_closed(mesh)) return "mesh is not closed (it has border edges)";
  if (PMP::does_self_intersect(mesh)) return "mesh intersects itself";
  if (!PMP::is_outward_oriented(mesh)) return "mesh faces are not oriented outwards";
  return {};
}

double enclosed_volume(const Mesh& mesh) { return PMP::volume(mesh); }

namespace {

// The vertical prism over a counter-clockwise ring between two heights, as a closed mesh.
Mesh prism(const Ring& ring, double z_lo, double z_hi) {
  MeshBuilder b;
  std::vector<MeshBuilder::Index> lo, hi;
  for (const auto& p : ring) lo.push_back(b.vertex({p.x(), p.y(), z_lo})), hi.push_back(b.vertex({p.x(), p.y(), z_hi}));
  b.polygon(lo, {0, 0, -1}, Material::Hidden);
  b.polygon(hi, {0, 0, 1}, Material::Hidden);
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const std::size_t j = (i + 1) % ring.size();
    const Eigen::Vector2d e = ring[j] - ring[i];
    const Eigen::Vector3d out(e.y(), -e.x(), 0.0);  // counter-clockwise ring: outward is to the right
    b.polygon({lo[i], lo[j], hi[j], hi[i]}, out, Material::Hidden);
  }
  return b.take();
}

// The prism reaches kEpsilon past z_ref: a mask drawn along the mesh's own edges at z_ref (a
// pit's crest, a dump's toe) would otherwise meet the surface in edges shared by three faces, and
// CGAL refuses non-manifold output. The slab this adds is taken off again; it is exact where the
// surface inside the mask lies on the prism's side of z_ref and otherwise errs by at most
// kEpsilon x area.
constexpr double kEpsilon = 1e-6;

}  // namespace

double volume_below_plane(const Mesh& solid, const Ring& ring, double z_ref) {
  const double z_base = PMP::bbox(solid).zmin() + 1e-3 * (z_ref - PMP::bbox(solid).zmin());  // inside the solid
  Mesh box = prism(ring, z_base, z_ref + kEpsilon), rock = solid, air;
  if (!PMP::corefine_and_compute_difference(box, rock, air))
    throw std::runtime_error("volume_below_plane: CGAL could not intersect the prism with the solid");
  return (air.is_empty() ? 0.0 : PMP::volume(air)) - kEpsilon * signed_area(ring);
}

double volume_above_plane(const Mesh& solid, const Ring& ring, double z_ref) {
  const double z_top = PMP::bbox(solid).zmax() + 1.0;  // above the solid
  Mesh box = prism(ring, z_ref - kEpsilon, z_top), rock = solid, heap;
  if (!PMP::corefine_and_compute_intersection(box, rock, heap))
    throw std::runtime_error("volume_above_plane: CGAL could not intersect the prism with the solid");
  return (heap.is_empty() ? 0.0 : PMP::volume(heap)) - kEpsilon * signed_area(ring);
}

SurfaceSampler::SurfaceSampler(const Mesh& mesh) : caster_(std::make_unique<RayCaster>(mesh)) {}

SurfaceSampler::~SurfaceSampler() = default;

std::optional<double> SurfaceSampler::height(double x, double y) const { return caster_->height(x, y); }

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

// Queries on a scene's true surface mesh: exact enclosed volume, the highest surface at (x, y) and
// the 2.5D DSM derived from it. All coordinates are in the mesh's frame (local ENU metres).
#pragma once

#include <memory>
#include <optional>

#include "pitlab/core/mesh.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/raster.hpp"
#include "pitlab/core/ray_caster.hpp"

namespace pitlab::scenes {

// Checks a solid mesh: triangles only, closed (every edge on two faces), consistently oriented
// outwards, no self-intersection. Returns the first problem, empty if none.
std::string solid_problem(const Mesh& mesh);

// Volume enclosed by a closed, outward-oriented triangle mesh by the divergence theorem (sum of signed
// tetrahedra from the origin; CGAL::Polygon_mesh_processing::volume). Units: m^3.
double enclosed_volume(const Mesh& mesh);

// Volume of the air between a solid's surface and the plane z = z_ref inside a polygon: the
// vertical prism over `ring` (convex, counter-clockwise, ENU metres) from inside the solid's base up to
// z_ref, minus the solid (CGAL exact corefinement), measured by enclosed_volume. This is the
// "volume below a reference plane inside a mask" of a survey, exact for the mesh whatever its
// shape (ramps, cuts, heaps), to within 1e-6 m x the mask area where the surface rises above z_ref
// inside the mask (see the implementation). m^3.
double volume_below_plane(const Mesh& solid, const Ring& ring, double z_ref);
// Volume of the solid above the plane z = z_ref inside a polygon (a heap's or dump's volume above
// its toe plane): the prism over `ring` from z_ref up past the solid's top, intersected with the
// solid, by the same corefinement and to the same 1e-6 m x area where the surface dips below z_ref
// inside the mask. m^3.
double volume_above_plane(const Mesh& solid, const Ring& ring, double z_ref);

// Vertical ray casting against a mesh (core RayCaster, a CGAL AABB tree): the highest surface
// point at each (x, y).
class SurfaceSampler {
 public:
  explicit SurfaceSampler(const Mesh& mesh);  // keeps a reference: the mesh must outlive the sampler
  ~SurfaceSampler();
  SurfaceSampler(const SurfaceSampler&) = delete;
  SurfaceSampler& operator=(const SurfaceSampler&) = delete;

  // Height of the highest surface above (x, y); nullopt outside the mesh. On a vertical wall the top
  // of the wall is returned.
  std::optional<double> height(double x, double y) const;

  // The DSM on a grid: each cell holds the height at its centre (NaN where there is no surface).
  // Parallel over rows.
  Raster dsm(const GeoTransform& grid, int width, int height, const Frame& frame) const;

 private:
  std::unique_ptr<RayCaster> caster_;
};

}  // namespace pitlab::scenes

// Polygon: a planar area in a frame's (x, y), e.g. a mine contour used as the volume mask.
// One outer ring and optional holes; rings are stored without repeating the first vertex.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pitlab/core/frame.hpp"

namespace pitlab {

using Ring = std::vector<Eigen::Vector2d>;

// Signed area of a ring (shoelace): positive when counter-clockwise. Square units of the frame.
double signed_area(const Ring& ring);
// Distance from p to the ring's edges (its boundary), whichever side p is on.
double distance_to_ring(const Ring& ring, const Eigen::Vector2d& p);
// Axis-aligned bounds of a ring's vertices.
struct Bounds2 {
  Eigen::Vector2d min, max;
};
Bounds2 bounds_of(const Ring& ring);

struct Polygon {
  Frame frame;
  Ring outer;
  std::vector<Ring> holes;

  // Area in square units of the frame (m^2), holes subtracted (shoelace formula).
  double area() const;
  // Distance from p to the nearest edge of any ring (outer or hole).
  double distance_to_boundary(const Eigen::Vector2d& p) const;
  // Even-odd rule; points exactly on an edge may fall either way.
  bool contains(const Eigen::Vector2d& xy) const;
  // Empty when the polygon is usable as a mask, else the first defect: fewer than 3 vertices,
  // a non-finite vertex, zero area, or a self-intersecting ring (tested with CGAL::Polygon_2).
  std::string problem() const;
};

}  // namespace pitlab

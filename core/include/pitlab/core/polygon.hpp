// Polygon: a planar area in a frame's (x, y), e.g. a mine contour used as the volume mask.
// One outer ring and optional holes; rings are stored without repeating the first vertex.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pitlab/core/frame.hpp"

namespace pitlab {

using Ring = std::vector<Eigen::Vector2d>;

struct Polygon {
  Frame frame;
  Ring outer;
  std::vector<Ring> holes;

  // Area in square units of the frame (m^2), holes subtracted (shoelace formula).
  double area() const;
  // Even-odd rule; points exactly on an edge may fall either way.
  bool contains(const Eigen::Vector2d& xy) const;
  // Empty when the polygon is usable as a mask, else the first defect: fewer than 3 vertices,
  // a non-finite vertex, zero area, or a self-intersecting ring (tested with CGAL::Polygon_2).
  std::string problem() const;
};

}  // namespace pitlab

// The swimming-pool reference scene (seed 000_be59827f543a9206.txt: a pool surveyed with a tape
// measure gave the reference volume; the UAV method deviated by 1-2 %).
//
// Geometry in local ENU metres, origin at the centre of the pool at deck level (z = 0 is the deck
// plane, the anchor's ellipsoidal height). The basin spans x in [-L/2, L/2] (east, shallow end at
// -L/2) and y in [-W/2, W/2] (north), with vertical walls and a floor sloping linearly from the
// shallow depth to the deep depth (equal depths give a flat floor). A flat deck (the coping and
// surround) of width `deck_width_m` frames it. The pool is empty (dry). With `rotation_deg` the
// whole site (basin, deck, surround, outlines, the targets' perimeter) is turned about the
// origin by that angle, counter-clockwise from east seen from above: real basins are rarely
// aligned with east, and a flight's lines then cross the walls obliquely.
#pragma once

#include <Eigen/Core>
#include <string>

#include "pitlab/core/config.hpp"
#include "pitlab/core/mesh.hpp"
#include "pitlab/core/polygon.hpp"

namespace pitlab::scenes {

struct PoolOptions {
  double length_m = 25.0;
  double width_m = 12.5;
  double shallow_depth_m = 1.2;
  double deep_depth_m = 2.0;
  double deck_width_m = 5.0;
  double coping_width_m = 0.3;  // appearance only: a stone band around the basin edge
  double surround_m = 20.0;      // flat lawn around the deck at deck level, scenery
                                 // outside the scene's extent, so that images near its edge see ground, not void
  double rotation_deg = 0.0;     // the long axis's azimuth, counter-clockwise from east, in [-180, 180]
};

// A point of the unrotated layout (x along the length, y along the width) in the scene's ENU.
Eigen::Vector2d pool_to_enu(const PoolOptions& o, const Eigen::Vector2d& layout);

PoolOptions parse_pool(const ConfigNode& node);  // throws InputError naming the field

// Volume of water the empty basin holds up to the deck plane: L * W * (d_shallow + d_deep) / 2
// (a prism whose cross-section along x is a trapezoid). m^3.
double pool_volume_closed_form(const PoolOptions& o);

// The ground as a closed solid: deck, walls and floor on top, vertical skirts and a flat base
// `base_depth_m` below the deepest floor point, so that the volume below the deck plane inside the
// deck extent is footprint area x depth - enclosed_volume(mesh) (the footprint: the surround's
// outer rectangle, (L + 2 (deck + surround)) x (W + 2 (deck + surround)), turned with the pool).
Mesh make_pool_solid(const PoolOptions& o, double base_depth_m = 1.0);

// The deck extent (outer edge) and the basin outline (the volume mask), in ENU metres.
Polygon pool_deck_outline(const PoolOptions& o, const Frame& frame);
Polygon pool_basin_outline(const PoolOptions& o, const Frame& frame);

}  // namespace pitlab::scenes

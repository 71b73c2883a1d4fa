// Ground targets: GCP and check-point layouts placed on a scene's surface, with their true centres.
// Each target is a flat black/white checkerboard disc of diameter `size_m` whose centre is the
// surveyed point (the centre of the checkerboard's middle cross).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/config.hpp"
#include "pitlab/core/gcp.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/scenes/surface.hpp"

namespace pitlab::scenes {

enum class TargetLayout { Perimeter, PerimeterCentre, Grid, Random };

struct TargetOptions {
  TargetLayout layout = TargetLayout::Perimeter;
  int count = 8;            // targets in total
  int check_count = 3;      // of which check points, spread evenly through the layout order
  double size_m = 1.0;      // disc diameter
  double min_spacing_m = 5.0;  // Random layout: minimum distance between centres
  Location where;              // the YAML node it was read from, for placement errors
};

TargetOptions parse_targets(const ConfigNode& node);

// Where targets may go: inside `allowed` (holes excluded) with the whole disc on it and off every
// `forbidden` area, and the ring along which Perimeter layouts are spread (a closed polyline, e.g.
// the middle of a pool deck). A perimeter target that would land on a forbidden area (a haul ramp
// crossing the ring) slides along the ring to the nearest free place less than half the spacing away.
struct TargetSite {
  std::vector<Polygon> allowed;  // a disc must lie wholly inside one of them
  std::vector<Ring> forbidden;   // convex areas no disc may touch
  Ring perimeter;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
};

// A target disc's place on the ground (scene frame, metres): its axis the ground's normal from the
// heights 0.5 m either side of its centre, and its centre the ground's height there
// raised until no ground within the disc rises above its plane. A mesh is planar per triangle: a
// disc tilted to the mean of two triangles' slopes would otherwise be cut by the crease between
// them, leaving a sliver of the checkerboard to see (measured: half a 0.6 m disc buried on
// ground of 2 m undulation meshed at 5 m). The raised centre is the surveyed point.
struct TargetDisc {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ();
};
std::optional<TargetDisc> target_disc(const SurfaceSampler& surface, const Eigen::Vector2d& xy, double radius);

// Places the targets and returns their true centres (sigma 0) with ids G1.. (control) and C1..
// (check). Throws InputError located at `where` (the YAML targets node) when a target falls off
// the allowed area or discs overlap; `seed` drives the Random layout.
GcpSet place_targets(const TargetOptions& options, const TargetSite& site, const SurfaceSampler& surface,
                     const Frame& frame, std::uint64_t seed, const Location& where);

}  // namespace pitlab::scenes

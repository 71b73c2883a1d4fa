// The haul ramp of an open pit: a road that spirals down the pit walls from the crest to the floor
// at a constant grade, cut into the benches.
//
// Geometry in local ENU metres, on the pit of open_pit.hpp. Offsets d are measured outwards from
// the floor outline along its mitred offsets (the rings the benches are built from), so the bench
// stair is a function h(d) of the offset alone. A line through the toe of every face bounds it:
// d_line(z) = P (z - z_floor) / H, with P = face run + berm width and H the bench height, and the
// stair reaches height z somewhere in [d_line(z) - berm, d_line(z)]. At road level z:
//   - road surface: horizontal across the road, at height z, which falls by `grade` per metre of
//     horizontal centreline length;
//   - outer (back) edge at d_out(z) = d_line(z) - berm / 2 + width, so the road is width +- berm / 2
//     wide between its back wall and the edge where it leaves the benches (the stair meets z
//     somewhere in [d_line - berm, d_line]);
//   - back wall rising from the outer edge at wall_angle_deg, steeper than the faces so that it
//     meets the benches above (a wall parallel to the faces would never emerge);
//   - both ends lean at wall_angle_deg along the road instead of ending in vertical walls.
// The ramp is built as a closed "cut solid" (road bottom, back wall, a lid above the terrain and an
// inner side that lies in air) and subtracted from the pit solid by CGAL's exact corefinement
// (Polygon Mesh Processing), so the ramp's volume is exact for the mesh: the difference of the two
// solids' enclosed volumes.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pitlab/core/config.hpp"
#include "pitlab/core/mesh.hpp"
#include "pitlab/core/polygon.hpp"

namespace pitlab::scenes {

struct OpenPitOptions;
struct BenchCut;

struct HaulRampOptions {
  bool enabled = false;
  double width_m = 15.0;          // mean road width (2.5-4 truck widths is usual)
  double grade_percent = 10.0;    // fall per horizontal distance along the centreline
  double start_azimuth_deg = 0.0; // where the ramp leaves the crest, seen from the floor centroid
  bool clockwise = true;          // direction of descent seen from above
  double wall_angle_deg = 75.0;   // back wall and end walls, from horizontal; > face_angle_deg
};

// Reads the `ramp` node of an open_pit section; `pit` supplies the bench geometry the ramp's
// limits depend on (the wall angle must exceed the face angle, the road must be wider than half a
// berm). Throws InputError naming the field.
HaulRampOptions parse_haul_ramp(const ConfigNode& node, const OpenPitOptions& pit);

// One cross-section of the cut solid: at ring parameter s (vertex index + fraction along the next
// edge of the floor outline, in [0, n)), offsets and heights in ENU metres.
struct RampSection {
  double s = 0.0;
  double road_z_m = 0.0;        // bottom of the cut solid here (the road, or a leaning end wall)
  double d_inner_m = 0.0, d_outer_m = 0.0, d_top_m = 0.0;  // inner side, road back edge, wall top
  double d_centre_m = 0.0;      // road centreline
  bool on_road = false;         // false on the leaning end walls
  Eigen::Vector3d centreline = Eigen::Vector3d::Zero();    // road centre point (on the road only)
};

struct HaulRamp {
  std::vector<RampSection> sections;  // from the crest end to the floor end
  double length_m = 0.0;              // horizontal centreline length from crest to floor
  double lid_z_m = 0.0;               // top of the cut solid, above all terrain
  std::vector<Ring> footprint;        // plan view of the cut solid, as convex quads
};

// The ramp's path and sections. Throws std::invalid_argument with the reason when the ramp does
// not fit (it would wind more than once round the pit).
HaulRamp plan_haul_ramp(const OpenPitOptions& pit, const HaulRampOptions& ramp);

// The cut solid as a closed, outward-oriented mesh whose faces carry materials (road surface,
// wall rock; hidden elsewhere).
Mesh haul_ramp_cut_solid(const OpenPitOptions& pit, const HaulRamp& ramp);

// Subtracts the cut solid from `solid` in place (exact corefinement), carrying face materials
// over. Throws std::runtime_error when CGAL cannot (the inputs were not valid solids).
void cut_haul_ramp(Mesh& solid, const OpenPitOptions& pit, const HaulRamp& ramp);

// Empty when none of the bench cuts reaches the ramp's sections; otherwise which one does.
std::string ramp_bench_cut_problem(const OpenPitOptions& pit, const HaulRamp& ramp, const std::vector<BenchCut>& cuts);

// Point of the mitred offset ring at offset d and ring parameter s (see RampSection). ENU metres.
Eigen::Vector2d ring_point(const Ring& floor, double s, double d);

}  // namespace pitlab::scenes

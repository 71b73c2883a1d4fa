// The terraced open-pit scene: a pit of N benches (face + berm) on a convex floor outline, cut into
// gently undulating natural ground (seed 000_be59827f543a9206.txt: the quarry whose yearly
// excavation is measured by DEM of difference).
//
// Geometry in local ENU metres. The crest (top edge of the pit) is at z = 0, the reference plane of
// the pit volume; the floor at z = -benches * bench_height_m. Each bench rises bench_height_m on a
// planar face at face_angle_deg, and every bench but the top one ends in a flat berm of
// berm_width_m. Bench outlines are mitred offsets of the floor polygon (edges moved outwards in
// parallel), so all faces are exactly planar and the volume has a closed form (open_pit_volume).
// Outside the crest the natural ground undulates (a seeded sum of plane waves) with an amplitude
// that tapers to zero over `apron_m`, so the crest stays exactly at z = 0.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pitlab/core/config.hpp"
#include "pitlab/core/mesh.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/scenes/haul_ramp.hpp"

namespace pitlab::scenes {

struct GroundOptions {
  double amplitude_m = 2.0;      // peak height of the undulation far from the pit
  double wavelength_m = 180.0;   // dominant horizontal wavelength
  double apron_m = 25.0;         // flat-to-undulating transition width outside the crest
  double grid_m = 10.0;          // spacing of ground mesh vertices
};

struct OpenPitOptions {
  Ring floor;                    // convex floor outline, counter-clockwise, ENU metres
  int benches = 6;
  double bench_height_m = 10.0;
  double face_angle_deg = 65.0;  // from horizontal
  double berm_width_m = 8.0;
  double extent_min_x_m = -400, extent_min_y_m = -400, extent_max_x_m = 400, extent_max_y_m = 400;
  GroundOptions ground;
  HaulRampOptions ramp;          // haul_ramp.hpp; off unless the scene has a `ramp` section
};

OpenPitOptions parse_open_pit(const ConfigNode& node);  // throws InputError naming the field
// A terraced waste dump (seed 001_efaf270d7c458382.txt's detritus dump) is the pit turned upside
// down about its crest plane: its toe is the pit's crest (z = 0), its lifts are the pit's benches
// (bench 1, the pit's lowest, is the dump's top lift), its plateau is the pit's floor. The `dump`
// section gives the toe outline and lifts, lift_height_m, face_angle_deg (default 37, the angle of
// repose of tipped rock), berm_width_m; the plateau is the toe's mitred inset by every face's run
// and berm (an InputError when nothing is left). Returned as the pit it mirrors.
OpenPitOptions parse_dump(const ConfigNode& node);

// Outward unit normal of edge i (vertex i -> i + 1) of a counter-clockwise polygon.
Eigen::Vector2d edge_normal(const Ring& polygon, std::size_t edge);
// How far vertex i of the mitred offset moves per metre of offset: the vertex of
// offset_convex(polygon, d) is polygon[i] + d mitre_direction(polygon, i).
Eigen::Vector2d mitre_direction(const Ring& polygon, std::size_t vertex);

// Mitred outward offset of a convex counter-clockwise polygon by distance d (every edge moved
// outwards by d, corners extended): the outline of the pit at offset d from the floor.
Ring offset_convex(const Ring& polygon, double d);

// Horizontal offset from the floor outline at the bottom and top of bench k (1-based) face.
struct BenchLevels {
  double z_bottom_m, z_top_m, offset_bottom_m, offset_top_m;
};
std::vector<BenchLevels> bench_levels(const OpenPitOptions& o);

// Closed-form volume of bench k's slice of the pit (the frustum between its face's bottom and top
// outlines), by the Steiner-type area formula of a mitred offset of a convex polygon,
//   A(d) = A0 + P0 d + K d^2,  K = sum over corners of cot(interior angle / 2),
// integrated over the face height with d linear in z:
//   V = H [A0 + P0 (da + db) / 2 + K (da^2 + da db + db^2) / 3].
double bench_volume_closed_form(const OpenPitOptions& o, int bench);
// Sum over benches: the pit's volume below the crest plane z = 0. m^3.
double open_pit_volume_closed_form(const OpenPitOptions& o);

// The pit cavity as a closed mesh (floor, faces and berms, capped at z = 0), and bench k's slice
// as a closed frustum mesh, for checking the closed forms by the divergence theorem.
Mesh open_pit_cavity(const OpenPitOptions& o);
Mesh open_pit_bench_slice(const OpenPitOptions& o, int bench);

// A frustum on (spoil heap, landslide block) or cut into (excavation) the flat pit floor. Its
// footprint is a convex polygon at floor level; its other face is the mitred inset of the footprint
// by |dz_m| / tan(side_angle_deg), at floor level + dz_m. All faces are planar.
struct FloorFeature {
  std::string name;     // e.g. "epochs[1].edits[0] (cut)"
  Ring footprint;       // convex, counter-clockwise, ENU metres
  double dz_m = 0.0;    // > 0: deposit of this height; < 0: excavation of this depth
  double side_angle_deg = 35.0;
};
Ring feature_inner(const FloorFeature& f);
// The feature's volume (unsigned) by the same offset-area formula as the benches, with the offset
// running from 0 to -|dz| / tan(angle): V = |dz| [A0 - P0 s / 2 + K s^2 / 3], s = |dz| / tan(angle).
double feature_volume_closed_form(const FloorFeature& f);
// The feature as a closed frustum mesh, for checking the closed form.
Mesh feature_mesh(const FloorFeature& f, double floor_z);
// Empty when the feature fits on the floor: inside the floor outline with `margin_m` to spare, and
// an inset that does not collapse. Otherwise the reason.
std::string feature_problem(const FloorFeature& f, const OpenPitOptions& o, double margin_m);

// Cutting back bench faces: the faces of benches first_bench..last_bench (1-based, below the top
// bench so that the crest stays) move outwards in parallel by depth_m along the outline edges
// selected in `edges` (by outward azimuth), narrowing the berm above the last bench and widening
// the one below the first (or the floor). Faces stay planar.
struct BenchCut {
  std::string name;
  int first_bench = 1, last_bench = 1;
  double depth_m = 0.0;
  std::vector<bool> edges;  // per floor-outline edge
};
// Edges of the outline whose outward normal azimuth (clockwise from north) lies in [from, to],
// going clockwise (so 350..10 wraps through north).
std::vector<bool> edges_facing(const Ring& outline, double from_deg, double to_deg);
// Polygon whose edge i is that of `polygon` moved outwards by offsets[i] (convex, counter-clockwise).
Ring offset_per_edge(const Ring& polygon, const std::vector<double>& offsets);
// Volume removed by `cut` after the cuts in `before` (closed form: on each face the cross-section
// area is quadratic in z, so Simpson's rule on polygon areas is exact). m^3.
double bench_cut_volume_closed_form(const OpenPitOptions& o, const std::vector<BenchCut>& before, const BenchCut& cut);
// Empty when the cuts leave every berm at least 0.5 m wide and every ring a valid convex polygon.
std::string bench_cut_problem(const OpenPitOptions& o, const std::vector<BenchCut>& cuts);

// The ground as a closed solid: pit surface, natural ground out to the extent, skirts and a base.
// Floor features (pairwise disjoint, each passing feature_problem) are built into the floor; bench
// cuts move faces; the haul ramp, when enabled, is cut last (haul_ramp.hpp).
Mesh make_open_pit_solid(const OpenPitOptions& o, std::uint64_t seed, const std::vector<FloorFeature>& features = {},
                         const std::vector<BenchCut>& cuts = {});
// The dump as a closed solid: make_open_pit_solid with the surface inside the crest mirrored to
// z -> -z, lift faces of Spoil. Its volume above the toe plane inside the toe is the pit's below
// the crest, open_pit_volume_closed_form(o). No ramp (std::invalid_argument).
Mesh make_dump_solid(const OpenPitOptions& o, std::uint64_t seed);
// Natural ground height at (x, y) before tapering (the seeded undulation), m.
double natural_ground_height(const GroundOptions& g, std::uint64_t seed, double x, double y);

// Distance from p to a convex counter-clockwise polygon (0 inside it), and whether two such
// polygons are at least `gap_m` apart (separating-axis test).
double distance_to_convex(const Ring& polygon, const Eigen::Vector2d& p);
bool convex_apart(const Ring& a, const Ring& b, double gap_m);

Polygon open_pit_crest(const OpenPitOptions& o, const Frame& frame);  // the mine contour (mask)
Polygon open_pit_extent(const OpenPitOptions& o, const Frame& frame);

}  // namespace pitlab::scenes

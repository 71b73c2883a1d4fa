// The rock-face scene: a steep bench face whose surface is a mosaic of planar facets, each lying in
// a plane of one of the rock's joint (fracture) sets, for the orientation estimators (seed
// 003_a8feef27fab69d1b.txt: the Canadian Wollastonite Mine trench, walls 7-8 m high, joint sets
// 329/85, 183/8 and 32/78 given there as strike/dip).
//
// Orientation conventions (dip, dip direction, right-hand-rule strike): core/orientation.hpp.
//
// Geometry in local ENU metres. The face runs along `strike` of the wall, faces
// `facing_azimuth_deg` and rises height_m from its foot (z = 0 at the face centre) at face_dip_deg.
// Its surface is cut into cells of about cell_m; each cell is a plane of one joint set whose normal
// is within 70 degrees of the face's outward normal, through a point offset up to relief_m from the
// mean face plane. The floor in front and the bench top behind are planes of the flattest joint set
// (if it dips less than 20 degrees; horizontal otherwise). The surface is meshed on a grid of grid_m;
// triangles whose corners lie in one facet are exactly in its plane and carry its label.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pitlab/core/config.hpp"
#include "pitlab/core/mesh.hpp"
#include "pitlab/core/orientation.hpp"
#include "pitlab/core/polygon.hpp"

namespace pitlab::scenes {

// A joint set's mean orientation (core/orientation.hpp: upward_normal, orientation_of).
using JointSet = PlaneOrientation;

struct RockFaceOptions {
  double length_m = 30.0;
  double height_m = 8.0;
  double facing_azimuth_deg = 90.0;  // the wall faces east (the trench's west wall)
  double face_dip_deg = 80.0;
  double floor_depth_m = 6.0;        // flat ground in front of the foot
  double top_depth_m = 6.0;          // bench top behind the crest
  double cell_m = 1.6;
  double relief_m = 0.6;
  double grid_m = 0.1;
  std::vector<JointSet> joint_sets = {{59, 85}, {273, 8}, {122, 78}};  // seed 003's 329/85, 183/8, 32/78 as strike/dip
};

RockFaceOptions parse_rock_face(const ConfigNode& node);

// One planar facet of the true surface.
struct Facet {
  int id = 0;
  int joint_set = 0;              // index into joint_sets; facets on the floor and top use the flattest set
  Eigen::Vector3d normal;         // unit, pointing out of the rock
  Eigen::Vector3d point;          // on the plane (ENU)
  double area_m2 = 0.0;           // of the triangles labelled with it
};

struct RockFace {
  Mesh solid;                     // closed; face property "f:facet" = facet id, -1 for crease triangles
  std::vector<Facet> facets;
  Polygon extent;
  Polygon floor_area, top_area;   // flat ground in front and behind, 1 m clear of the face (for targets)
};

RockFace make_rock_face(const RockFaceOptions& o, std::uint64_t seed);

}  // namespace pitlab::scenes

// The haul ramp against truths that do not come from its planner: the pit's own design heights
// (crest z = 0, floor z = -benches x bench height), the configured grade and width, and a volume
// integrated from DSMs (ray casts) rather than from the solids' divergence-theorem volumes.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "../core/test_util.hpp"
#include "scene_test_util.hpp"
#include "pitlab/scenes/haul_ramp.hpp"
#include "pitlab/scenes/material.hpp"
#include "pitlab/scenes/open_pit.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/scenes/surface.hpp"

namespace pitlab::scenes {
namespace {
using test::TempDir;

constexpr double kHeightTol_m = 1e-6;  // the scene issue's bound for DSM samples

// A small pit (3 benches of 6 m) so that the DSM integral below stays quick.
std::string small_pit(const std::string& ramp, const std::string& extra = "") {
  return "name: ramp\nseed: 4\nanchor: {lat_deg: 39.13, lon_deg: 27.58, h_m: 250}\nopen_pit:\n"
         "  outline: {shape: ellipse, semi_axis_x_m: 40, semi_axis_y_m: 25, sides: 20, rotation_deg: 15}\n"
         "  benches: 3\n  bench_height_m: 6\n  face_angle_deg: 65\n  berm_width_m: 6\n"
         "  extent_m: [-120, -110, 120, 110]\n  ground: {amplitude_m: 1.5, wavelength_m: 90, apron_m: 15, grid_m: 5}\n" +
         ramp + "targets: {layout: perimeter, count: 6, check_count: 2}\n" + extra;
}

BuiltScene build(const TempDir& dir, const std::string& yaml) {
  test::write_file(dir / "s.yaml", yaml);
  return build_scene(load_scene(dir / "s.yaml"));
}

TEST(HaulRamp, RoadRunsFromCrestToFloorAtItsGrade) {
  TempDir dir;
  for (const char* descent : {"clockwise", "counterclockwise"}) {
    SCOPED_TRACE(descent);
    const BuiltScene b = build(dir, small_pit(std::string("  ramp: {width_m: 9, grade_percent: 12, start_azimuth_deg: 40, descent: ") +
                                              descent + "}\n"));
    ASSERT_EQ(solid_problem(b.ground.mesh), "");
    const OpenPitOptions& o = b.spec.open_pit;
    const SurfaceSampler surface(b.ground.mesh);
    std::vector<Eigen::Vector3d> road;
    for (const RampSection& x : b.ramp.sections)
      if (x.on_road) road.push_back({x.centreline.x(), x.centreline.y(), *surface.height(x.centreline.x(), x.centreline.y())});
    ASSERT_GT(road.size(), 20u);
    EXPECT_NEAR(road.front().z(), 0.0, kHeightTol_m);   // leaves the crest plane
    EXPECT_NEAR(road.back().z(), -18.0, kHeightTol_m);  // reaches the floor, 3 x 6 m down
    // The mesh's heights along the centreline fall at the grade: 18 m over 18 / 0.12 = 150 m.
    double length = 0.0;
    for (std::size_t k = 0; k + 1 < road.size(); ++k) {
      const double ds = (road[k + 1] - road[k]).head<2>().norm();
      length += ds;
      EXPECT_NEAR(road[k].z() - road[k + 1].z(), 0.12 * ds, kHeightTol_m) << "section " << k;
    }
    EXPECT_NEAR(length, 150.0, 1e-6);
    // Flat across, at least width - berm / 2 = 6 m wide: level from the line through the face toes,
    // d = P (z - z_floor) / H with P = 6 / tan(65 deg) + 6 and H = 6 (the stair meets the road
    // inside it), to 1 cm short of that width. The ramp is cut, never filled, so its first metre of
    // fall is skipped: there the road runs out over natural ground that may dip below the crest.
    const double pitch = 6.0 / std::tan(65.0 * std::numbers::pi / 180) + 6.0;
    for (const RampSection& x : b.ramp.sections) {
      if (!x.on_road || x.road_z_m > -1.0) continue;
      const double toe_line = pitch * (x.road_z_m + 18.0) / 6.0;
      for (const double d : {toe_line, toe_line + 3.0, toe_line + 5.99}) {
        const Eigen::Vector2d p = ring_point(o.floor, x.s, d);
        EXPECT_NEAR(*surface.height(p.x(), p.y()), x.road_z_m, kHeightTol_m) << "s " << x.s << " d " << d;
      }
    }
    // The road carries its own material for rendering.
    const auto mat = b.ground.mesh.property_map<Mesh::Face_index, Material>("f:material").first;
    EXPECT_GT(std::count_if(b.ground.mesh.faces().begin(), b.ground.mesh.faces().end(),
                            [&](Mesh::Face_index f) { return mat[f] == Material::Road; }),
              100);
  }
}

// The ramp's volume from the solids (divergence theorem on the exact corefinement) against the
// DSM difference integrated by the midpoint rule on a 0.2 m grid. The surfaces are continuous
// (the ramp's walls lean at 75 degrees), so the midpoint rule's error comes only from the creases
// and is far below the stated 1e-4 relative tolerance (measured: 7e-6, recorded as the test property dsm_relative_difference).
TEST(HaulRamp, VolumeEqualsTheDsmDifference) {
  TempDir dir;
  const BuiltScene b = build(dir, small_pit("  ramp: {width_m: 9, grade_percent: 12, start_azimuth_deg: 200}\n"));
  const auto it = std::find_if(b.volumes.begin(), b.volumes.end(), [](const TruthVolume& v) { return v.name == "haul_ramp_cut"; });
  ASSERT_NE(it, b.volumes.end());
  OpenPitOptions bare = b.spec.open_pit;
  bare.ramp.enabled = false;
  const Mesh before = make_open_pit_solid(bare, b.spec.seed);
  Eigen::Vector2d lo = b.ramp.footprint[0][0], hi = lo;
  for (const Ring& q : b.ramp.footprint)
    for (const auto& p : q) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double cell = 0.2;
  const int w = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 2, h = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 2;
  const GeoTransform grid{lo.x() - cell, hi.y() + cell, cell, -cell};
  const Raster r0 = SurfaceSampler(before).dsm(grid, w, h, b.frame), r1 = SurfaceSampler(b.ground.mesh).dsm(grid, w, h, b.frame);
  double v = 0.0;
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) v += (r0.at(col, row) - r1.at(col, row)) * cell * cell;
  RecordProperty("dsm_relative_difference", std::to_string(v / it->mesh_m3 - 1.0));
  EXPECT_NEAR(v / it->mesh_m3, 1.0, 1e-4) << "mesh " << it->mesh_m3 << " m^3, DSM " << v << " m^3";
  // The pit below the crest grows by the part of the ramp inside the crest, never by more.
  const double designed = open_pit_volume_closed_form(b.spec.open_pit);
  EXPECT_GT(b.volumes[0].mesh_m3, designed);
  EXPECT_LT(b.volumes[0].mesh_m3 - designed, it->mesh_m3);
  EXPECT_FALSE(b.volumes[0].closed_form_m3.has_value());
}

TEST(HaulRamp, TargetsKeepOffTheRoad) {
  TempDir dir;
  // The perimeter ring runs 7.5 m outside the crest, where the road starts: targets slide off it.
  const BuiltScene b = build(dir, small_pit("  ramp: {width_m: 12, grade_percent: 12, start_azimuth_deg: 0}\n"));
  const SurfaceSampler surface(b.ground.mesh);
  for (const Gcp& g : b.targets.points) {
    for (const Ring& q : b.ramp.footprint) EXPECT_GE(distance_to_convex(q, g.position.head<2>()), 0.5) << g.id;
    // On the ground, raised only over the mesh's creases under the disc (scenes/targets.hpp):
    // on this ground's 2 m undulation meshed at 5 m, millimetres.
    const double above = g.position.z() - *surface.height(g.position.x(), g.position.y());
    EXPECT_GE(above, -kHeightTol_m) << g.id;
    EXPECT_LT(above, 0.005) << g.id;
  }
}

TEST(HaulRampBadInput, EachErrorNamesTheField) {
  TempDir dir;
  auto expect = [&](const std::string& yaml, std::initializer_list<std::string> parts) { test::expect_scene_error(dir, yaml, parts); };
  expect(small_pit("  ramp: {wall_angle_deg: 60}\n"), {"open_pit.ramp.wall_angle_deg", "steeper than the bench faces"});
  expect(small_pit("  ramp: {width_m: 3}\n"), {"open_pit.ramp.width_m", "narrower than half a berm"});
  expect(small_pit("  ramp: {grade_percent: 2}\n"), {"open_pit.ramp", "more than once"});
  expect(small_pit("  ramp: {grade_percent: 0}\n"), {"open_pit.ramp.grade_percent"});
  expect(small_pit("  ramp: {descent: up}\n"), {"open_pit.ramp.descent", "clockwise"});
  expect(small_pit("  ramp: {lanes: 2}\n"), {"open_pit.ramp.lanes", "unknown key"});
  // Cutting back bench 1 and 2 where the ramp runs down them.
  expect(small_pit("  ramp: {width_m: 9, grade_percent: 12, start_azimuth_deg: 40}\n",
                   "epochs:\n  - name: e1\n    edits:\n"
                   "      - {type: bench_cut, benches: [1, 2], azimuth_from_deg: 0, azimuth_to_deg: 359, depth_m: 1}\n"),
         {"epochs[0].edits[0]", "reaches the haul ramp"});
}

}  // namespace
}  // namespace pitlab::scenes

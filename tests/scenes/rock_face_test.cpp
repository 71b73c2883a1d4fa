// The rock-face scene: its facets realise the joint sets of seed 003_a8feef27fab69d1b.txt
// (strike/dip 329/85, 183/8, 32/78), and the mesh is a valid solid whose labelled triangles lie
// exactly in their facets' planes.
#include <cmath>

#include "../core/test_util.hpp"
#include "scene_test_util.hpp"
#include "pitlab/scenes/rock_face.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/scenes/surface.hpp"

namespace pitlab::scenes {
namespace {
using test::TempDir;

constexpr double kAngleTol_deg = 1e-9;  // orientations are computed, not measured: float64 rounding only
constexpr double kPlaneTol_m = 1e-9;    // vertices of a labelled triangle lie on its facet's plane

TEST(RockFace, OrientationConventions) {
  // A plane dipping 90 degrees towards east has the horizontal normal +east.
  EXPECT_NEAR((upward_normal({90, 90}) - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-15);
  // A plane dipping 30 degrees towards north: normal (0, sin 30, cos 30).
  EXPECT_NEAR((upward_normal({0, 30}) - Eigen::Vector3d(0, 0.5, std::sqrt(3) / 2)).norm(), 0.0, 1e-15);
  const JointSet j = orientation_of(-upward_normal({59, 85}));  // either sign of the normal
  EXPECT_NEAR(j.dip_direction_deg, 59, kAngleTol_deg);
  EXPECT_NEAR(j.dip_deg, 85, kAngleTol_deg);
}

TEST(RockFace, FacetsRealiseTheSeedsJointSets) {
  TempDir dir;
  // The seed's joint sets as strike/dip; the right-hand rule gives dip directions 59, 273, 122.
  test::write_file(dir / "f.yaml",
                   "name: f\nseed: 4\nanchor: {lat_deg: 44.49, lon_deg: -76.23, h_m: 100}\nrock_face:\n"
                   "  length_m: 16\n  grid_m: 0.2\n  joint_sets:\n"
                   "    - {strike_deg: 329, dip_deg: 85}\n    - {strike_deg: 183, dip_deg: 8}\n    - {strike_deg: 32, dip_deg: 78}\n"
                   "targets: {layout: random, count: 4, check_count: 1, size_m: 0.5, min_spacing_m: 2}\n");
  const BuiltScene b = build_scene(load_scene(dir / "f.yaml"));
  EXPECT_EQ(solid_problem(b.ground.mesh), "");
  const double expected[3][2] = {{59, 85}, {273, 8}, {122, 78}};
  std::vector<double> area(3, 0.0);
  for (const auto& f : b.facets) {
    const JointSet o = orientation_of(f.normal);
    EXPECT_NEAR(o.dip_direction_deg, expected[f.joint_set][0], kAngleTol_deg) << "facet " << f.id;
    EXPECT_NEAR(o.dip_deg, expected[f.joint_set][1], kAngleTol_deg) << "facet " << f.id;
    area[static_cast<std::size_t>(f.joint_set)] += f.area_m2;
  }
  // Every set is exposed: the steep ones on the face, the flat one on the floor and bench top.
  for (int s = 0; s < 3; ++s) EXPECT_GT(area[static_cast<std::size_t>(s)], 10.0) << "joint set " << s;

  const auto [labels, ok] = b.ground.mesh.property_map<Mesh::Face_index, int>("f:facet");
  ASSERT_TRUE(ok);
  std::size_t labelled = 0;
  for (auto face : b.ground.mesh.faces()) {
    const int l = labels[face];
    if (l < 0) continue;
    ++labelled;
    const Facet& f = b.facets[static_cast<std::size_t>(l)];
    for (auto v : CGAL::vertices_around_face(b.ground.mesh.halfedge(face), b.ground.mesh)) {
      const auto& p = b.ground.mesh.point(v);
      ASSERT_NEAR(f.normal.dot(Eigen::Vector3d(p.x(), p.y(), p.z()) - f.point), 0.0, kPlaneTol_m) << "facet " << l;
    }
  }
  EXPECT_GT(labelled, b.ground.mesh.number_of_faces() / 2);
  for (const auto& g : b.targets.points) EXPECT_FALSE(std::isnan(g.position.z()));
}

TEST(RockFaceBadInput, EachErrorNamesTheField) {
  TempDir dir;
  auto expect = [&](const std::string& face, std::initializer_list<std::string> parts) {
    test::expect_scene_error(dir, "name: f\nanchor: {lat_deg: 44.49, lon_deg: -76.23, h_m: 100}\nrock_face:\n" + face, parts);
  };
  expect("  joint_sets:\n    - {strike_deg: 10, dip_direction_deg: 100, dip_deg: 40}\n", {"rock_face.joint_sets[0]", "exactly one"});
  expect("  joint_sets:\n    - {dip_direction_deg: 0, dip_deg: 5}\n", {"rock_face.joint_sets", "no joint set"});
  expect("  grid_m: 1.0\n", {"rock_face.grid_m", "cell_m / 4"});
  expect("  face_dip_deg: 95\n", {"rock_face.face_dip_deg", "must be <= 90"});
  expect("  height_m: 0\n", {"rock_face.height_m", "must be > 0"});
}

}  // namespace
}  // namespace pitlab::scenes

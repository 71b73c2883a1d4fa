// The open-pit scene against closed forms that do not use the mesh: frustum volumes of a square
// pit, the Steiner-type area formula for other outlines (checked against the mesh by the divergence
// theorem), and the pit surface height from the support-function definition of mitred offsets.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/core/raster_io.hpp"
#include "scene_test_util.hpp"
#include "pitlab/scenes/open_pit.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/scenes/surface.hpp"

namespace pitlab::scenes {
namespace {
using test::TempDir;

constexpr double kVolumeRelTol = 1e-9;  // the issue's bound; planar meshes agree to rounding
constexpr double kHeightTol_m = 1e-6;   // the issue's bound for DSM samples

OpenPitOptions square_pit(double side) {
  OpenPitOptions o;
  o.floor = {{-side / 2, -side / 2}, {side / 2, -side / 2}, {side / 2, side / 2}, {-side / 2, side / 2}};
  o.benches = 4;
  o.bench_height_m = 12.0;
  o.face_angle_deg = 60.0;
  o.berm_width_m = 6.0;
  return o;
}

OpenPitOptions elliptic_pit() {
  OpenPitOptions o;
  for (int i = 0; i < 28; ++i) {
    const double t = 2 * std::numbers::pi * i / 28;
    o.floor.emplace_back(90 * std::cos(t) * std::cos(0.35) - 55 * std::sin(t) * std::sin(0.35),
                         90 * std::cos(t) * std::sin(0.35) + 55 * std::sin(t) * std::cos(0.35));
  }
  return o;
}

TEST(OpenPit, OffsetOfASquareIsTheLargerSquare) {
  const Ring r = offset_convex({{0, 0}, {2, 0}, {2, 2}, {0, 2}}, 1.0);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_NEAR((r[0] - Eigen::Vector2d(-1, -1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r[2] - Eigen::Vector2d(3, 3)).norm(), 0.0, 1e-12);
}

// A square pit's benches are frusta of similar squares: V = H (a^2 + ab + b^2) / 3 with a and b
// the bottom and top sides (the prismatoid formula, independent of the offset-area formula).
TEST(OpenPit, SquareBenchVolumesAreFrusta) {
  const OpenPitOptions o = square_pit(60.0);
  const double run = o.bench_height_m / std::tan(o.face_angle_deg * std::numbers::pi / 180);
  double total = 0.0;
  for (int k = 1; k <= o.benches; ++k) {
    const double a = 60.0 + 2 * (k - 1) * (run + o.berm_width_m), b = a + 2 * run;
    const double frustum = o.bench_height_m * (a * a + a * b + b * b) / 3;
    EXPECT_NEAR(bench_volume_closed_form(o, k) / frustum, 1.0, kVolumeRelTol) << "bench " << k;
    EXPECT_NEAR(enclosed_volume(open_pit_bench_slice(o, k)) / frustum, 1.0, kVolumeRelTol) << "bench " << k;
    total += frustum;
  }
  EXPECT_NEAR(enclosed_volume(open_pit_cavity(o)) / total, 1.0, kVolumeRelTol);
}

TEST(OpenPit, EllipticPitMeshVolumesEqualClosedForm) {
  const OpenPitOptions o = elliptic_pit();
  for (int k = 1; k <= o.benches; ++k)
    EXPECT_NEAR(enclosed_volume(open_pit_bench_slice(o, k)) / bench_volume_closed_form(o, k), 1.0, kVolumeRelTol) << k;
  EXPECT_NEAR(enclosed_volume(open_pit_cavity(o)) / open_pit_volume_closed_form(o), 1.0, kVolumeRelTol);
  EXPECT_EQ(solid_problem(open_pit_cavity(o)), "");
}

// Height of the pit surface from its definition: the offset of p from the floor outline is the
// largest signed distance of p to an edge line (the support function of mitred offsets).
double pit_height(const OpenPitOptions& o, const Eigen::Vector2d& p) {
  double d = -INFINITY;
  for (std::size_t i = 0; i < o.floor.size(); ++i) {
    const Eigen::Vector2d e = o.floor[(i + 1) % o.floor.size()] - o.floor[i];
    d = std::max(d, Eigen::Vector2d(e.y(), -e.x()).normalized().dot(p - o.floor[i]));
  }
  const double run = o.bench_height_m / std::tan(o.face_angle_deg * std::numbers::pi / 180);
  const double z_floor = -o.benches * o.bench_height_m;
  if (d <= 0) return z_floor;
  for (int k = 0; k < o.benches; ++k) {
    const double bottom = k * (run + o.berm_width_m);
    if (d <= bottom + run) return z_floor + k * o.bench_height_m + (d - bottom) * o.bench_height_m / run;
    if (k + 1 < o.benches && d <= bottom + run + o.berm_width_m) return z_floor + (k + 1) * o.bench_height_m;
  }
  return NAN;  // outside the crest
}

TEST(OpenPit, SolidIsValidAndDsmMatchesThePitSurface) {
  const OpenPitOptions o = elliptic_pit();
  const Mesh m = make_open_pit_solid(o, 3);
  EXPECT_EQ(solid_problem(m), "");
  const SurfaceSampler s(m);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-200, 200);
  int inside = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector2d p = test::draws(u, u, rng);
    const double truth = pit_height(o, p);
    const auto z = s.height(p.x(), p.y());
    ASSERT_TRUE(z.has_value());
    if (std::isnan(truth)) {
      EXPECT_LE(std::abs(*z), o.ground.amplitude_m + 1e-9);  // natural ground, tapered
      continue;
    }
    ++inside;
    EXPECT_NEAR(*z, truth, kHeightTol_m) << p.transpose();
  }
  EXPECT_GT(inside, 500);
  // The crest is exactly at z = 0, and the natural ground meets it without a step: 0.1 m outside,
  // the tapered undulation (amplitude 2 m, smoothstep over the 25 m apron, interpolated on the
  // 10 m ground grid) is a few centimetres at most.
  for (const auto& c : open_pit_crest(o, Frame()).outer) {
    EXPECT_NEAR(*s.height(c.x(), c.y()), 0.0, kHeightTol_m);
    const Eigen::Vector2d out = c + 0.1 * c.normalized();
    EXPECT_NEAR(*s.height(out.x(), out.y()), 0.0, 0.05);
  }
}

TEST(OpenPit, OneKilometrePitHasBoundedTriangleCount) {
  OpenPitOptions o = elliptic_pit();
  o.extent_min_x_m = o.extent_min_y_m = -500;
  o.extent_max_x_m = o.extent_max_y_m = 500;
  const Mesh m = make_open_pit_solid(o, 1);
  EXPECT_EQ(solid_problem(m), "");
  // 10 m ground grid over 1 km^2 (~2 x 10^4 triangles) plus the pit and the skirts.
  EXPECT_LT(m.number_of_faces(), 30000u);
  RecordProperty("triangles_1km", std::to_string(m.number_of_faces()));
}

std::string pit_yaml(const std::string& pit, const std::string& extra = "") {
  return "name: p\nseed: 2\nanchor: {lat_deg: 39.13, lon_deg: 27.58, h_m: 250}\nopen_pit:\n"
         "  outline: {shape: ellipse, semi_axis_x_m: 90, semi_axis_y_m: 55, sides: 28}\n" + pit + extra;
}

TEST(OpenPitScene, BuildsWithTargetsOutsideTheCrestAndOnTheFloor) {
  TempDir dir;
  test::write_file(dir / "p.yaml", pit_yaml("  extent_m: [-400, -350, 400, 350]\n",
                                            "targets: {layout: perimeter+centre, count: 9, check_count: 3}\n"));
  const BuiltScene b = build_scene(load_scene(dir / "p.yaml"));
  ASSERT_EQ(b.volumes.size(), 7u);  // the pit and its 6 benches
  for (const auto& v : b.volumes) EXPECT_NEAR(v.mesh_m3 / v.closed_form_m3.value(), 1.0, kVolumeRelTol) << v.name;
  ASSERT_EQ(b.targets.points.size(), 9u);
  const Gcp& centre = b.targets.points.back();
  EXPECT_NEAR(centre.position.z(), -60.0, 1e-9);  // on the floor, 6 x 10 m down
  for (std::size_t i = 0; i + 1 < b.targets.points.size(); ++i)
    EXPECT_FALSE(b.mask.contains(b.targets.points[i].position.head<2>())) << b.targets.points[i].id;
}

// A rectangular frustum is a prismatoid: V = h (A_bottom + 4 A_mid + A_top) / 6, independent of
// the offset-area formula that feature_volume_closed_form uses.
TEST(FloorFeature, VolumesArePrismatoids) {
  for (const double dz : {5.0, -4.0}) {
    FloorFeature f;
    f.footprint = {{0, 0}, {30, 0}, {30, 20}, {0, 20}};
    f.dz_m = dz;
    f.side_angle_deg = 40.0;
    const double s = std::abs(dz) / std::tan(40.0 * std::numbers::pi / 180);
    const double a_out = 30 * 20, a_in = (30 - 2 * s) * (20 - 2 * s), a_mid = (30 - s) * (20 - s);
    const double prismatoid = std::abs(dz) * (a_out + 4 * a_mid + a_in) / 6;
    EXPECT_NEAR(feature_volume_closed_form(f) / prismatoid, 1.0, kVolumeRelTol);
    const Mesh m = feature_mesh(f, -60.0);
    EXPECT_EQ(solid_problem(m), "");
    EXPECT_NEAR(enclosed_volume(m) / prismatoid, 1.0, kVolumeRelTol);
  }
}

const char* kEpochs = R"(epochs:
  - name: e1
    edits:
      - {type: cut, centre_m: [-45, 0], size_m: [30, 20], depth_m: 5, wall_angle_deg: 60}
      - {type: spoil_heap, centre_m: [45, 0], size_m: [25, 18], height_m: 5, repose_angle_deg: 35}
  - name: e2
    edits:
      - {type: landslide, centre_m: [0, 35], size_m: [16, 10], height_m: 3, repose_angle_deg: 38, displacement_m: [0, -3.5]}
      - {type: bench_cut, benches: [2, 4], azimuth_from_deg: 60, azimuth_to_deg: 120, depth_m: 4}
)";

TEST(OpenPitEpochs, ChangesAreExactAndVisibleInTheDsm) {
  TempDir dir;
  test::write_file(dir / "p.yaml", pit_yaml("  extent_m: [-400, -350, 400, 350]\n", kEpochs));
  const BuiltScene b = build_scene(load_scene(dir / "p.yaml"));
  ASSERT_EQ(b.epochs.size(), 3u);
  const double s_cut = 5 / std::tan(60 * std::numbers::pi / 180), s_heap = 5 / std::tan(35 * std::numbers::pi / 180);
  const double cut = 5 * (600 + 4 * (30 - s_cut) * (20 - s_cut) + (30 - 2 * s_cut) * (20 - 2 * s_cut)) / 6;
  const double heap = 5 * (450 + 4 * (25 - s_heap) * (18 - s_heap) + (25 - 2 * s_heap) * (18 - 2 * s_heap)) / 6;
  const EpochTruth& e1 = b.epochs[1];
  EXPECT_NEAR(e1.excavated_m3 / cut, 1.0, kVolumeRelTol);
  EXPECT_NEAR(e1.deposited_m3 / heap, 1.0, kVolumeRelTol);
  // The whole solids' volumes (~1e8 m^3) change by exactly the edits; their difference carries
  // the rounding of the two sums (~1e-8 m^3).
  EXPECT_NEAR(e1.net_from_mesh_m3, heap - cut, 1e-5);
  // Epoch 2: the landslide moves volume without changing it; the bench cut removes its closed form.
  ASSERT_EQ(b.epochs[2].edits.size(), 2u);
  EXPECT_GT(b.epochs[2].excavated_m3, 1000.0);
  EXPECT_NEAR(b.epochs[2].net_from_mesh_m3 / -b.epochs[2].excavated_m3, 1.0, 1e-9);
  EXPECT_EQ(b.epochs[2].edits[0].displacement_m, Eigen::Vector2d(0, -3.5));

  const double floor = -60.0;
  const SurfaceSampler s0(b.epochs[0].ground.mesh), s1(b.epochs[1].ground.mesh), s2(b.epochs[2].ground.mesh);
  EXPECT_NEAR(*s0.height(-45, 0), floor, kHeightTol_m);
  EXPECT_NEAR(*s1.height(-45, 0), floor - 5, kHeightTol_m);   // cut bottom
  EXPECT_NEAR(*s1.height(45, 0), floor + 5, kHeightTol_m);    // heap top
  EXPECT_NEAR(*s1.height(0, 35), floor + 3, kHeightTol_m);    // landslide block before sliding
  EXPECT_NEAR(*s2.height(0, 35 - 3.5), floor + 3, kHeightTol_m);
  EXPECT_NEAR(*s2.height(0, 35 + 4.5), floor, kHeightTol_m);  // the block's old back edge is bare floor now
  EXPECT_NEAR(*s1.height(0, 35 + 4.5), floor + (5 - 4.5) * std::tan(38 * std::numbers::pi / 180), kHeightTol_m);

  // The map of the works (stable.tif): 0 on the cut (x -60..-30, y -10..10) and within 3 m of
  // its edge, 1 on the floor 6 m beyond it and far from every edit.
  const SceneFiles files = write_scene(b, dir / "out");
  const Raster stable = read_geotiff(dir / "out/epochs/e1/stable.tif");
  auto at = [&](double x, double y) {
    const Eigen::Vector2d cr = stable.transform.col_row({x, y});
    return stable.at(static_cast<int>(cr.x()), static_cast<int>(cr.y()));
  };
  EXPECT_EQ(at(-45, 0), 0.0);
  EXPECT_EQ(at(-62, 0), 0.0);
  EXPECT_EQ(at(-66, 0), 1.0);
  EXPECT_EQ(at(-45, -80), 1.0);
  EXPECT_TRUE(std::filesystem::exists(files.dsm));

  const auto truth = truth_json(b);
  ASSERT_EQ(truth["epochs"].size(), 3u);
  EXPECT_NEAR(truth["epochs"][1]["pit_below_crest_m3"].get<double>() - truth["epochs"][0]["pit_below_crest_m3"].get<double>(),
              cut - heap, 1e-6);
}

TEST(OpenPitEpochsBadInput, EachErrorNamesTheEdit) {
  TempDir dir;
  auto expect = [&](const std::string& epochs, std::initializer_list<std::string> parts) {
    test::expect_scene_error(dir, pit_yaml("", epochs), parts);
  };
  const std::string head = "epochs:\n  - name: e1\n    edits:\n";
  expect(head + "      - {type: cut, centre_m: [80, 0], size_m: [30, 20], depth_m: 5}\n", {"epochs[0].edits[0]", "leaves the pit floor"});
  expect(head + "      - {type: cut, centre_m: [0, 10], size_m: [10, 10], depth_m: 5}\n"
                "      - {type: spoil_heap, centre_m: [5, 10], size_m: [10, 10], height_m: 2}\n",
         {"epochs[0].edits[1]", "overlaps"});
  expect(head + "      - {type: spoil_heap, centre_m: [0, 0], size_m: [10, 10], height_m: 2}\n"
                "targets: {layout: perimeter+centre, count: 8, check_count: 2}\n",
         {"target G", "lies on this spoil_heap"});
  expect(head + "      - {type: spoil_heap, centre_m: [30, 0], size_m: [10, 10], height_m: 9}\n", {"side slopes meet"});
  expect(head + "      - {type: landslide, centre_m: [30, 20], size_m: [10, 8], height_m: 2, displacement_m: [0, 40]}\n",
         {"epochs[0].edits[0]", "after sliding"});
  expect(head + "      - {type: fill, centre_m: [30, 0], size_m: [10, 10], height_m: 2}\n", {"epochs[0].edits[0].type", "unknown edit type"});
  expect(head + "      - {type: cut, centre_m: [30, 0], size_m: [10, 10], depth_m: 2, colour: red}\n", {"epochs[0].edits[0].colour", "unknown key"});
}

// Cutting back the east face of a square pit by c turns each cross-section into a rectangle one c
// wider: over a face whose other sides sit at offsets da..db the removed volume is c H (s + da + db).
TEST(BenchCut, SquarePitCutBackIsAPrism) {
  OpenPitOptions o = square_pit(60.0);
  o.extent_min_x_m = o.extent_min_y_m = -300;
  o.extent_max_x_m = o.extent_max_y_m = 300;
  BenchCut cut{"cut", 1, 2, 3.0, edges_facing(o.floor, 80, 100)};
  ASSERT_EQ(std::count(cut.edges.begin(), cut.edges.end(), true), 1);
  EXPECT_EQ(bench_cut_problem(o, {cut}), "");
  double expected = 0.0;
  const auto levels = bench_levels(o);
  for (int k = 0; k < 2; ++k)
    expected += 3.0 * o.bench_height_m * (60.0 + levels[static_cast<std::size_t>(k)].offset_bottom_m + levels[static_cast<std::size_t>(k)].offset_top_m);
  EXPECT_NEAR(bench_cut_volume_closed_form(o, {}, cut) / expected, 1.0, kVolumeRelTol);
  const Mesh before = make_open_pit_solid(o, 1), after = make_open_pit_solid(o, 1, {}, {cut});
  EXPECT_EQ(solid_problem(after), "");
  EXPECT_NEAR((enclosed_volume(before) - enclosed_volume(after)) / expected, 1.0, 1e-8);
  // The floor grew eastwards by 3 m; the berm above bench 2 is 3 m narrower there.
  const SurfaceSampler s(after);
  EXPECT_NEAR(*s.height(31.5, 0), -48.0, kHeightTol_m);
  EXPECT_EQ(bench_cut_problem(o, {BenchCut{"deep", 1, 2, 7.9, cut.edges}}), "the cuts leave the berm above bench 2 narrower than 0.5 m");
  EXPECT_NE(bench_cut_problem(o, {BenchCut{"top", 3, 4, 1.0, cut.edges}}), "");
}

TEST(OpenPitSceneBadInput, EachErrorNamesTheField) {
  TempDir dir;
  auto expect = [&](const std::string& yaml, std::initializer_list<std::string> parts) {
    test::expect_scene_error(dir, yaml, parts);
  };
  // Semi-axis 90 m; each bench adds 10 / tan(65 deg) + 8 = 12.66 m: bench 5's berm reaches 153 m,
  // the crest 158 m and its 25 m apron 183 m from the centre.
  expect(pit_yaml("  extent_m: [-150, -150, 150, 150]\n"), {"open_pit.extent_m", "bench 5", "does not fit"});
  expect(pit_yaml("  extent_m: [-175, -175, 175, 175]\n"), {"open_pit.extent_m", "bench 6", "apron"});
  expect(pit_yaml("  face_angle_deg: 90\n"), {"open_pit.face_angle_deg", "must be <= 89"});
  expect(pit_yaml("  bench_height_m: -10\n"), {"open_pit.bench_height_m", "must be > 0"});
  expect(pit_yaml("  extent_m: [1, 2, 3]\n"), {"open_pit.extent_m"});
  expect("name: p\nanchor: {lat_deg: 39, lon_deg: 27, h_m: 0}\nopen_pit:\n"
         "  outline: {shape: polygon, vertices_m: [[0, 0], [100, 0], [50, 10], [100, 100], [0, 100]]}\n",
         {"open_pit.outline.vertices_m", "convex"});
  expect("name: p\nanchor: {lat_deg: 39, lon_deg: 27, h_m: 0}\nopen_pit:\n  outline: {shape: star}\n",
         {"open_pit.outline.shape", "unknown outline shape"});
  expect(pit_yaml("", "dsm_resolution_m: 0.01\n"), {"dsm_resolution_m", "cells"});
  expect(pit_yaml("", "pool: {}\n"), {"one kind"});
}

}  // namespace
}  // namespace pitlab::scenes

// Flight planning against hand calculations: GSD, footprint, line spacing and trigger distance
// from the block relations (sim/flight.hpp), seed 000's fixed-wing flight, coverage fractions on
// a rectangle from the overlap pattern, and the attitude convention.
#include <cmath>
#include <numbers>

#include "../core/test_util.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/sim/camera_model.hpp"
#include "pitlab/sim/flight.hpp"

namespace pitlab::sim {
namespace {
using test::TempDir;

// A flat (or tilted) ground plane z = a x + b y over [-1000, 1000]^2, as two triangles.
Mesh plane(double a = 0.0, double b = 0.0) {
  Mesh m;
  auto v = [&](double x, double y) { return m.add_vertex(MeshPoint(x, y, a * x + b * y)); };
  const auto p0 = v(-1000, -1000), p1 = v(1000, -1000), p2 = v(1000, 1000), p3 = v(-1000, 1000);
  m.add_face(p0, p1, p2);
  m.add_face(p0, p2, p3);
  return m;
}

PlanOptions options(double altitude, double forward, double side) {
  PlanOptions o;
  o.altitude_agl_m = altitude;
  o.forward_overlap = forward;
  o.side_overlap = side;
  o.datum_m = 0.0;
  return o;
}

const Ring kRectangle{{-100, -50}, {100, -50}, {100, 50}, {-100, 50}};

TEST(CameraModel, PresetsAndScaledIntrinsics) {
  const SensorModel dji = camera_preset("dji_fc6310s");
  EXPECT_NEAR(dji.pixel_pitch_mm(), 2.41e-3, 1e-12);
  // GSD = h p / f = 100 m x 2.41 um / 8.8 mm.
  EXPECT_NEAR(ground_sample_distance(dji, 100.0), 100 * 2.41e-3 / 8.8, 1e-12);
  const Camera full = intrinsics(dji), small = intrinsics(dji, 0.1);
  EXPECT_EQ(full.width_px, 5472);
  EXPECT_NEAR(full.fx_px, 8.8 / 2.41e-3, 1e-9);
  EXPECT_EQ(small.width_px, 547);
  EXPECT_EQ(small.height_px, 365);
  // The field of view is kept: the image edge is seen at the same angle at both resolutions.
  EXPECT_NEAR((small.width_px / 2.0) / small.fx_px, (full.width_px / 2.0) / full.fx_px, 1e-12);
  EXPECT_NEAR(small.cx_px, 273.0, 1e-12);
  // Seed 003's video camera: 37.5 x 28.6 degrees.
  const Camera video = intrinsics(camera_preset("video_640"));
  EXPECT_NEAR(2 * std::atan(320.0 / video.fx_px) * 180 / std::numbers::pi, 37.5, 1e-9);
  EXPECT_NEAR(2 * std::atan(240.0 / video.fy_px) * 180 / std::numbers::pi, 28.6, 0.05);
  EXPECT_THROW(camera_preset("nikon"), std::invalid_argument);
}

TEST(FlightPlan, BlockRelationsByHand) {
  const Mesh ground = plane();
  const RayCaster caster(ground);
  const FlightPlan p = plan_flight(options(100.0, 0.8, 0.7), {camera_preset("dji_fc6310s"), 0.1}, kRectangle, caster);
  const double swath = 100 * 5472 * 2.41e-3 / 8.8, along = 100 * 3648 * 2.41e-3 / 8.8;  // 149.86 m, 99.90 m
  EXPECT_NEAR(p.swath_m, swath, 1e-9);
  EXPECT_NEAR(p.footprint_along_m, along, 1e-9);
  EXPECT_NEAR(p.line_spacing_m, 0.3 * swath, 1e-9);
  EXPECT_NEAR(p.trigger_distance_m, 0.2 * along, 1e-9);
  // North-running lines over a 200 m wide area at 44.96 m spacing: ceil(200 / 44.96) + 1 = 6.
  EXPECT_EQ(p.lines, 6);
  for (std::size_t i = 1; i < p.shots.size(); ++i)
    if (p.shots[i].line == p.shots[i - 1].line) {
      EXPECT_NEAR((p.shots[i].pose.centre - p.shots[i - 1].pose.centre).norm(), 0.2 * along, 1e-9);
    }
  // A nadir image's footprint on flat ground is swath x along around the nadir point, even at a
  // tenth of the resolution (the field of view is kept).
  const Ring fp = footprint(p.shots[0], p.camera, caster, 0.0);
  const Bounds2 b = bounds_of(fp);
  EXPECT_NEAR(b.max.x() - b.min.x(), swath, 1e-6);
  EXPECT_NEAR(b.max.y() - b.min.y(), along, 1e-6);
  EXPECT_NEAR(p.shots[0].pose.centre.z(), 100.0, 1e-12);
}

// Seed 000: a Canon S100 at 150 m AGL, lines 50 m apart, 60 % overlap, 3.5 cm/px, 1.2 photos/s
// at 50 km/h. 3.5 cm/px needs f = 150 m x 1.86 um / 3.5 cm = 7.97 mm (not the 5.2 mm wide end,
// which gives 5.4 cm/px); then the swath is 139.5 m and 60 % side overlap means 55.8 m between
// lines (the seed's 50 m is 64 %), while 1.2 photos/s at 13.9 m/s is one photo every 11.6 m: 89 %
// forward overlap rather than 60 %.
TEST(FlightPlan, SeedZeroFixedWingNumbers) {
  const Mesh ground = plane();
  const RayCaster caster(ground);
  SensorModel s100 = camera_preset("canon_s100");
  EXPECT_NEAR(ground_sample_distance(s100, 150.0), 0.0537, 5e-4);
  s100.focal_mm = 8.0;
  EXPECT_NEAR(ground_sample_distance(s100, 150.0), 0.035, 5e-4);
  PlanOptions o = options(150.0, 0.6, 0.6);
  o.platform = Platform::FixedWing;
  o.speed_mps = 50 / 3.6;
  o.trigger_rate_hz = 1.2;
  const FlightPlan p = plan_flight(o, {s100, 0.05}, {{-400, -300}, {400, -300}, {400, 300}, {-400, 300}}, caster);
  EXPECT_NEAR(p.swath_m, 139.5, 0.05);
  EXPECT_NEAR(p.line_spacing_m, 55.8, 0.05);
  EXPECT_NEAR(1 - 50.0 / p.swath_m, 0.64, 0.005);
  EXPECT_NEAR(p.trigger_distance_m, 11.57, 0.01);
  EXPECT_NEAR(p.forward_overlap, 0.889, 0.001);
  // The body-fixed camera of a fixed-wing cruising nose-up looks 3 degrees aft.
  EXPECT_NEAR(p.shots[0].pitch_deg, -3.0, 1e-12);
}

// With 60 % forward and 30 % side overlap on flat ground, a point is seen by 2 or 3 images of its
// line (3 with probability (1 - 2 x 0.4) / 0.4 = 1/2) and by 1 or 2 lines (2 with probability
// 0.3 / 0.7), independently: >= 2 images everywhere, >= 3 with 1 - (1/2)(4/7) = 5/7. The area's
// edges shift the fractions by about a footprint's share of the area, hence 0.03.
TEST(FlightPlan, CoverageFractionsOfAnOverlapPattern) {
  const Mesh ground = plane();
  const RayCaster caster(ground);
  const Ring big{{-300, -300}, {300, -300}, {300, 300}, {-300, 300}};
  const FlightPlan p = plan_flight(options(40.0, 0.6, 0.3), {camera_preset("dji_fc6310s"), 0.05}, big, caster);
  const Coverage c = coverage(p, caster, 40000);
  EXPECT_GT(c.samples, 35000);
  EXPECT_NEAR(c.at_least_2, 1.0, 0.01);
  EXPECT_NEAR(c.at_least_3, 5.0 / 7.0, 0.03);
  // Double grid: the crossing lines add their own images.
  PlanOptions o = options(40.0, 0.6, 0.3);
  o.pattern = Pattern::DoubleGrid;
  EXPECT_NEAR(coverage(plan_flight(o, {camera_preset("dji_fc6310s"), 0.05}, big, caster), caster, 20000).at_least_3, 1.0, 0.01);
}

TEST(FlightPlan, AttitudeConvention) {
  const Eigen::Matrix3d n = world_from_camera(0, 0, 0);
  EXPECT_TRUE(n.col(2).isApprox(Eigen::Vector3d(0, 0, -1)));   // looks down
  EXPECT_TRUE((-n.col(1)).isApprox(Eigen::Vector3d(0, 1, 0)));  // image top north
  EXPECT_TRUE(n.col(0).isApprox(Eigen::Vector3d(1, 0, 0)));     // image right east
  EXPECT_NEAR(n.determinant(), 1.0, 1e-12);
  const Eigen::Matrix3d e = world_from_camera(90, 0, 0);
  EXPECT_TRUE((-e.col(1)).isApprox(Eigen::Vector3d(1, 0, 0)));  // image top east
  const Eigen::Matrix3d t = world_from_camera(0, 30, 0);       // tilted 30 degrees towards the image top
  EXPECT_TRUE(t.col(2).isApprox(Eigen::Vector3d(0, 0.5, -std::sqrt(3.0) / 2)));
}

TEST(FlightPlan, TerrainFollowingKeepsTheHeightAboveGround) {
  const Mesh ground = plane(0.05, -0.02);
  const RayCaster caster(ground);
  PlanOptions o = options(30.0, 0.7, 0.6);
  o.terrain_following = true;
  const FlightPlan p = plan_flight(o, {camera_preset("dji_fc6310s"), 0.05}, kRectangle, caster);
  for (const Shot& s : p.shots) EXPECT_NEAR(s.pose.centre.z() - *caster.height(s.pose.centre.x(), s.pose.centre.y()), 30.0, 1e-9);
}

// Seed 003's video mode: frames every speed / fps along the path, at t = k / fps, looking along
// the given direction with the image top up.
TEST(FlightPlan, VideoFramesAlongAPath) {
  const Mesh ground = plane();
  const RayCaster caster(ground);
  const PlanOptions o = parse_plan(ConfigNode::parse(
      "video: {fps: 12, speed_mps: 1.0, path_m: [[0, 0, 2], [10, 0, 2]], look_azimuth_deg: 0, look_elevation_deg: 0}\n", "f.yaml"));
  const FlightPlan p = plan_flight(o, {camera_preset("video_640"), 1.0}, kRectangle, caster);
  ASSERT_EQ(p.shots.size(), 121u);  // 10 m / (1/12 m) + 1
  EXPECT_NEAR(p.shots[12].time_s, 1.0, 1e-12);
  EXPECT_NEAR(p.shots[12].pose.centre.x(), 1.0, 1e-9);
  const Eigen::Matrix3d r = p.shots[5].pose.world_from_cam;
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));   // looks north
  EXPECT_TRUE((-r.col(1)).isApprox(Eigen::Vector3d(0, 0, 1), 1e-12)); // image top up
  EXPECT_EQ(p.shots[0].name, "FRAME_00001.jpg");
}

TEST(FlightPlanBadInput, EachErrorNamesTheField) {
  TempDir dir;
  auto parse = [&](const std::string& yaml) { return parse_plan(ConfigNode::parse(yaml, "flight.yaml")); };
  PITLAB_EXPECT_INPUT_ERROR(parse("altitude_agl_m: 50\nforward_overlap: 0.95\n"), "forward_overlap", "< 0.95");
  PITLAB_EXPECT_INPUT_ERROR(parse("altitude_agl_m: 50\nside_overlap: -0.1\n"), "side_overlap");
  PITLAB_EXPECT_INPUT_ERROR(parse("altitude_agl_m: 0\n"), "altitude_agl_m", "> 0");
  PITLAB_EXPECT_INPUT_ERROR(parse("altitude_agl_m: 50\npattern: spiral\n"), "pattern");
  PITLAB_EXPECT_INPUT_ERROR(parse("altitude_agl_m: 50\nheight: 3\n"), "height", "unknown key");
  PITLAB_EXPECT_INPUT_ERROR(parse("altitude_agl_m: 50\nforward_overlap: 0.6\ntrigger_rate_hz: 1\n"), "not both");
  auto camera = [&](const std::string& yaml) { return parse_camera(ConfigNode::parse(yaml, "flight.yaml")); };
  PITLAB_EXPECT_INPUT_ERROR(camera("preset: nikon\n"), "preset", "unknown camera preset", "dji_fc6310s");
  PITLAB_EXPECT_INPUT_ERROR(camera("width_px: 100\nheight_px: 80\nsensor_width_mm: 5\nfocal_mm: 0\n"), "focal_mm", "> 0");
  PITLAB_EXPECT_INPUT_ERROR(camera("preset: canon_s100\nfocal_mm: 30\n"), "focal_mm", "5.2-26");
  // The altitude is checked against the terrain while planning.
  const Mesh ground = plane(0.1, 0.0);  // rises to 10 m at x = 100
  const RayCaster caster(ground);
  PlanOptions low = parse("altitude_agl_m: 5\ndatum_m: 0\n");
  PITLAB_EXPECT_INPUT_ERROR(plan_flight(low, {camera_preset("dji_fc6310s"), 0.1}, kRectangle, caster), "plan.altitude_agl_m",
                            "below the highest terrain");
}

}  // namespace
}  // namespace pitlab::sim

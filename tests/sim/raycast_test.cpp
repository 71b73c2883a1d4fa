// The ray-cast sampler and the laser scanner against hand values: the depth sigma of a normal
// stereo pair (H^2 / (B f) x sigma_px), the point density of the sampling, and a scanner's range
// noise and shadow behind a wall.
#include <cmath>

#include "../core/test_util.hpp"
#include "pitlab/sim/raycast.hpp"

namespace pitlab::sim {
namespace {

Mesh flat_ground(bool with_wall) {
  Mesh m;
  auto v = [&](double x, double y, double z) { return m.add_vertex(MeshPoint(x, y, z)); };
  const auto a = v(-200, -200, 0), b = v(200, -200, 0), c = v(200, 200, 0), d = v(-200, 200, 0);
  m.add_face(a, b, c);
  m.add_face(a, c, d);
  if (with_wall) {  // a free-standing wall 2 m high across y = 10, x in [-5, 5], facing -y
    const auto w0 = v(-5, 10, 0), w1 = v(5, 10, 0), w2 = v(5, 10, 2), w3 = v(-5, 10, 2);
    m.add_face(w0, w1, w2);
    m.add_face(w0, w2, w3);
  }
  return m;
}

FlightPlan stereo_pair() {
  FlightPlan p;
  p.camera.width_px = 400, p.camera.height_px = 300;
  p.camera.fx_px = p.camera.fy_px = 1000, p.camera.cx_px = 199.5, p.camera.cy_px = 149.5;
  for (const double x : {0.0, 10.0}) {  // 20 m footprints, 50 % overlap
    Shot s;
    s.name = std::string(1, x == 0 ? 'a' : 'b');
    s.pose.world_from_cam = world_from_camera(0, 0, 0);
    s.pose.centre = {x, 0, 50};
    p.shots.push_back(s);
  }
  return p;
}

TEST(Raycast, StereoDepthErrorAndDensityByHand) {
  const Mesh ground = flat_ground(false);
  const RayCaster caster(ground);
  RaycastOptions o;
  o.spacing_px = 1.0;
  o.matching_sigma_px = 0.5;
  const PointCloud c = raycast_cloud(stereo_pair(), caster, o, Frame());
  // Near camera a's nadir the ray is nearly vertical (within 5 degrees):
  // sigma_z = 50^2 / (10 x 1000) x 0.5 = 0.125 m.
  double sum = 0, sum2 = 0;
  int n = 0, dense = 0;
  const auto* tz = c.field("true_z");
  const auto* views = c.field("views");
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d t(c.field("true_x")->values[i], c.field("true_y")->values[i], tz->values[i]);
    EXPECT_NEAR(t.z(), 0.0, 1e-9);
    if (t.x() > 0.5 && t.x() < 4.5 && std::abs(t.y()) < 3) {
      const double dz = c.positions[i].z() - t.z();
      sum += dz, sum2 += dz * dz, ++n;
      EXPECT_EQ(views->values[i], 2.0);
    }
    if (t.x() > 1 && t.x() < 4 && std::abs(t.y()) < 2) ++dense;
  }
  ASSERT_GT(n, 9000);
  const double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sd / 0.125, 1.0, 0.03);  // 9,600 points: 0.7 % standard error
  // One point per pixel at 5 cm GSD: 400 per m^2 (12 m^2 counted).
  EXPECT_NEAR(dense / 12.0, 400.0, 400 * 0.05);
  // Nothing is kept that only one image sees: a sees x <= 10, b x >= 0.
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_LE(c.field("true_x")->values[i], 10.0 + 1e-6);
    EXPECT_GE(c.field("true_x")->values[i], -1e-6);
  }
}

TEST(Raycast, GeoreferencingOffsetIsCommonToTheCloud) {
  const Mesh ground = flat_ground(false);
  const RayCaster caster(ground);
  RaycastOptions o;
  o.spacing_px = 4.0;
  o.matching_sigma_px = 0.0;
  o.control_points = 4;
  Eigen::Vector3d offset;
  const PointCloud c = raycast_cloud(stereo_pair(), caster, o, Frame(), &offset);
  EXPECT_GT(offset.norm(), 0.0);
  EXPECT_LT(offset.norm(), 6 * 0.05 / 2);  // (2.5, 2.5, 5) cm / sqrt(4), a 6-sigma bound
  for (std::size_t i = 0; i < c.size(); i += 97) {
    const Eigen::Vector3d t(c.field("true_x")->values[i], c.field("true_y")->values[i], c.field("true_z")->values[i]);
    EXPECT_TRUE((c.positions[i] - t).isApprox(offset, 1e-9));
  }
}

TEST(LaserScan, RangeNoiseAndShadow) {
  const Mesh ground = flat_ground(true);
  const RayCaster caster(ground);
  ScanOptions o;
  o.station = {0, 0, 1.5};
  o.elevation_from_deg = -40, o.elevation_to_deg = -2, o.step_deg = 0.2;
  o.sigma_angle_deg = 0.0;
  const PointCloud c = laser_scan(caster, o, Frame());
  ASSERT_GT(c.size(), 50000u);
  double sum2 = 0;
  int through_wall = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d t(c.field("true_x")->values[i], c.field("true_y")->values[i], c.field("true_z")->values[i]);
    sum2 += std::pow(c.field("range_m")->values[i] - (t - o.station).norm(), 2);
    // Behind the wall (y > 10, within its angular width) nothing of the ground is seen below the
    // line from the scanner over the wall top.
    through_wall += t.z() == 0.0 && t.y() > 10.5 && std::abs(t.x()) < 4.0 * t.y() / 10 - 0.5;
  }
  EXPECT_EQ(through_wall, 0);
  EXPECT_NEAR(std::sqrt(sum2 / c.size()) / 0.015, 1.0, 0.03);
}

// Check points picked in a ray-cast cloud: the cloud's mean error near each check target minus
// its survey error. A cloud offset by a known vector, points near and far from two targets.
TEST(Raycast, CheckPointsPickedInTheCloud) {
  PointCloud c;
  for (const char* f : {"true_x", "true_y", "true_z"}) c.add_field(f);
  const Eigen::Vector3d offset(0.03, -0.02, 0.05);
  auto add = [&](const Eigen::Vector3d& t, const Eigen::Vector3d& noise) {
    c.positions.push_back(t + offset + noise);
    c.field("true_x")->values.push_back(t.x()), c.field("true_y")->values.push_back(t.y()), c.field("true_z")->values.push_back(t.z());
  };
  // Around C1 at (10, 10): +-1 cm of noise that cancels; a far point with a 1 m error.
  add({10.1, 10, 2}, {0.01, 0, -0.01});
  add({9.9, 10, 2}, {-0.01, 0, 0.01});
  add({30, 30, 0}, {1, 1, 1});
  GcpSet truth, surveyed;
  truth.points = {{"C1", GcpRole::Check, Eigen::Vector3d(10, 10, 2)}, {"C2", GcpRole::Check, Eigen::Vector3d(50, 50, 0)},
                  {"G1", GcpRole::Control, Eigen::Vector3d(30, 30, 0)}};
  surveyed = truth;
  surveyed.points[0].position += Eigen::Vector3d(0.01, 0.01, -0.02);  // the survey's error at C1
  const auto checks = cloud_check_points(c, truth, surveyed, 0.5);
  ASSERT_EQ(checks.size(), 1u);  // C2 has no point within 0.5 m; G1 is a control point
  EXPECT_EQ(checks[0].id, "C1");
  EXPECT_EQ(checks[0].points, 2u);
  EXPECT_NEAR((checks[0].error - (offset - Eigen::Vector3d(0.01, 0.01, -0.02))).norm(), 0.0, 1e-12);
  PointCloud bare;
  bare.positions = {{0, 0, 0}};
  EXPECT_THROW(cloud_check_points(bare, truth, surveyed, 0.5), Error);
}

}  // namespace
}  // namespace pitlab::sim

// Plane fits, orientations and joint sets against known truth: a tilted plane of given dip and dip
// direction; Fisher-distributed poles of known mean and concentration; and the rock-face scene
// (scenes/rock_face.yaml: seed 003's joint sets 329/85, 183/8, 32/78) scanned by the ray-cast
// laser scanner, whose joint sets must be recovered within seed 003's 2 degrees at dense sites.
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/estimators/m3c2.hpp"
#include "pitlab/estimators/planes.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/sim/raycast.hpp"

namespace pitlab::estimators {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// A plane through the origin with the given orientation, sampled on a 6 m disc (random, isotropic
// noise of sigma per axis).
PointCloud tilted_plane(const PlaneOrientation& o, double sigma, std::uint64_t seed) {
  const Eigen::Vector3d n = upward_normal(o);
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> a(-3.0, 3.0);
  std::normal_distribution<double> noise(0.0, sigma);
  PointCloud c;
  while (c.size() < 40000) {
    const double s = a(rng), t = a(rng);
    if (s * s + t * t > 9) continue;
    c.positions.push_back(s * u + t * v + test::draws(noise, noise, noise, rng));
  }
  return c;
}

TEST(PlaneFits, TiltedPlaneGivesItsDipAndDipDirection) {
  for (const PlaneOrientation truth : {PlaneOrientation{120, 35}, PlaneOrientation{301, 82}, PlaneOrientation{10, 4}}) {
    const PointCloud c = tilted_plane(truth, 0.001, 1);
    const std::vector<Eigen::Vector3d> centres(c.positions.begin(), c.positions.begin() + 200);
    const auto fits = fit_planes(c, centres, {0.3, 10});
    for (const auto& f : fits) {
      if (f.centroid.norm() > 2.6) continue;  // discs that overhang the sampled edge are still planes, but fewer
      ASSERT_TRUE(f.ok());
      // A PCA normal of N points with noise sigma along it, spread over a disc of radius R (in-plane
      // variance R^2 / 4 per axis), tilts by sigma / (sqrt(N) R / 2) per axis: 0.019 degrees for
      // 1 mm over 400 points in 0.3 m. Six of those bound each of the 600 fits (the angle is
      // Rayleigh: P(> 6 s) = 1.5e-8); the dip direction is the normal's azimuth, 1 / sin(dip) wider.
      const double s_deg = 0.001 / (std::sqrt(static_cast<double>(f.count)) * 0.3 / 2) / kDeg;
      EXPECT_LT(angle_between_planes_deg(f.normal, upward_normal(truth)), 6 * s_deg);
      EXPECT_NEAR(f.orientation.dip_deg, truth.dip_deg, 6 * s_deg);
      if (truth.dip_deg > 10) {  // the dip direction of a near-flat plane is ill-defined by 1 / sin(dip)
        EXPECT_NEAR(std::remainder(f.orientation.dip_direction_deg - truth.dip_direction_deg, 360.0), 0.0,
                    6 * s_deg / std::sin(truth.dip_deg * kDeg));
      }
      EXPECT_NEAR(f.rms_m, 0.001, 2e-4);  // the noise along the normal
      EXPECT_GT(f.planarity, 0.8);  // s2 / s1 of a random disc sample scatters by ~5 %
      EXPECT_LT(f.linearity, 0.2);
    }
  }
  // M3C2 normals through the same PCA, on discs of the same 0.3 m radius (about 400 points: 1,415
  // per m^2 over 0.283 m^2): within 6 sigmas too, taken at 350 points (6 x 0.020 degrees).
  const PlaneOrientation truth{200, 50};
  const PointCloud c = tilted_plane(truth, 0.001, 2);
  M3C2Options o;
  o.normal_scales_m = {0.6};
  const std::vector<Eigen::Vector3d> core(c.positions.begin(), c.positions.begin() + 100);
  for (const auto& r : m3c2(c, c, core, o))
    if (r.status == M3C2Status::Ok) {
      EXPECT_LT(angle_between_planes_deg(r.normal, upward_normal(truth)), 0.12);
    }
}

TEST(PlaneFits, TooFewPointsOrALineGiveNoPlane) {
  PointCloud line;
  for (int i = 0; i < 100; ++i) line.positions.emplace_back(0.01 * i, 0.0, 0.0);
  const std::vector<Eigen::Vector3d> centres{{0.5, 0, 0}, {50, 0, 0}};
  const auto fits = fit_planes(line, centres, {0.2, 10});
  EXPECT_FALSE(fits[0].ok());
  EXPECT_EQ(fits[0].count, 39u);  // 0.31 .. 0.69
  EXPECT_FALSE(fits[1].ok());
  EXPECT_EQ(fits[1].count, 0u);
  PITLAB_EXPECT_INPUT_ERROR(fit_planes(line, centres, {-1, 10}), "radius must be > 0");
  PITLAB_EXPECT_INPUT_ERROR(fit_planes(line, centres, {0.2, 2}), "at least 3 points");
}

TEST(PlaneFits, SeedColourMapHueIsStrikeSaturationIsDip) {
  // Strike 0 (dip direction 90), dip 90: pure red; strike 120: pure green; strike 240: blue.
  EXPECT_EQ(orientation_colour({90, 90}), (Rgb8{255, 0, 0}));
  EXPECT_EQ(orientation_colour({210, 90}), (Rgb8{0, 255, 0}));
  EXPECT_EQ(orientation_colour({330, 90}), (Rgb8{0, 0, 255}));
  // Strike 60 (yellow) at dip 45: half saturation, L = 0.5 -> (0.75, 0.75, 0.25).
  EXPECT_EQ(orientation_colour({150, 45}), (Rgb8{191, 191, 64}));
  EXPECT_EQ(orientation_colour({0, 0}), (Rgb8{128, 128, 128}));  // horizontal: grey
}

// Poles drawn from Fisher distributions of known mean and kappa (the inverse of the CDF of cos
// theta: 1 + ln(1 - u (1 - exp(-2 kappa))) / kappa), half of them flipped (axial data), plus 10 %
// uniform background.
TEST(JointSets, RecoverFisherMeansAndConcentrations) {
  const std::vector<std::pair<PlaneOrientation, double>> truth = {{{59, 85}, 150.0}, {{273, 8}, 300.0}, {{122, 78}, 80.0}};
  const std::vector<std::size_t> counts = {3000, 2000, 1500};
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> poles;
  for (std::size_t s = 0; s < truth.size(); ++s) {
    const Eigen::Vector3d m = upward_normal(truth[s].first), a = m.unitOrthogonal(), b = m.cross(a);
    const double kappa = truth[s].second;
    for (std::size_t i = 0; i < counts[s]; ++i) {
      const double ct = 1 + std::log(1 - u(rng) * (1 - std::exp(-2 * kappa))) / kappa, phi = 2 * std::numbers::pi * u(rng);
      const double st = std::sqrt(std::max(0.0, 1 - ct * ct));
      Eigen::Vector3d p = ct * m + st * (std::cos(phi) * a + std::sin(phi) * b);
      poles.push_back(u(rng) < 0.5 ? p : -p);
    }
  }
  for (int i = 0; i < 650; ++i) {
    const double z = 2 * u(rng) - 1, phi = 2 * std::numbers::pi * u(rng);
    poles.emplace_back(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
  }
  JointSetOptions o;
  o.cone_deg = 15;
  const JointSetResult r = joint_sets(poles, o);
  ASSERT_EQ(r.sets.size(), 3u);
  ASSERT_EQ(r.membership.size(), poles.size());
  for (std::size_t s = 0; s < truth.size(); ++s) {
    const JointSetEstimate& e = r.sets[s];  // sorted by count, as the truth is
    const double err = angle_between_planes_deg(e.mean_normal, upward_normal(truth[s].first));
    // The mean of N poles of kappa scatters by ~ 81 / sqrt(N kappa) degrees: 0.1-0.3 here.
    EXPECT_LT(err, 0.5) << "set " << s;
    EXPECT_GT(e.alpha95_deg, 0.0);
    EXPECT_LT(e.alpha95_deg, 1.0);
    // The cone truncates the tails (15 degrees is 2.4-4.3 angular sd) and background poles fall in
    // it: kappa within 25 %.
    EXPECT_NEAR(e.kappa / truth[s].second, 1.0, 0.25) << "set " << s;
  }
  PITLAB_EXPECT_INPUT_ERROR(joint_sets(poles, {0.0, 0.05, 8, 4000}), "cone");
}

// The rock face scanned from 5 m in front of its foot at 0.3 degree steps (~1500 points per m^2 on
// the face, above seed 003's 900-1000 at its best sites), planes fitted at seed 003's 22.5 cm.
TEST(JointSets, RockFaceScanRecoversTheSeedsJointSets) {
  const scenes::BuiltScene b = scenes::build_scene(scenes::load_scene(std::filesystem::path(PITLAB_SOURCE_DIR) / "scenes/rock_face.yaml"));
  const RayCaster caster(b.ground.mesh);
  sim::ScanOptions so;
  const double x0 = 5.0;
  so.station = {x0, 0.0, *caster.height(x0, 0.0) + 1.6};
  so.azimuth_from_deg = 200, so.azimuth_to_deg = 340;  // the face lies west (azimuth 270)
  so.elevation_from_deg = -40, so.elevation_to_deg = 60;
  so.step_deg = 0.3;
  so.sigma_range_m = 0.005;
  const PointCloud scan = sim::laser_scan(caster, so, b.frame);
  ASSERT_GT(scan.size(), 50000u);
  const auto centres = core_points(scan, CoreLayout::Subsample, 0.15);
  const auto fits = fit_planes(scan, centres, {0.225, 20});
  // Fits straddling a crease between facets are no joint's plane: keep the planar ones.
  std::vector<Eigen::Vector3d> poles;
  for (const auto& f : fits)
    if (f.ok() && f.planarity > 0.9) poles.push_back(f.normal);
  ASSERT_GT(poles.size(), 1000u);
  const JointSetResult r = joint_sets(poles, {});
  ASSERT_GE(r.sets.size(), 3u);
  for (std::size_t t = 0; t < b.spec.rock_face.joint_sets.size(); ++t) {
    const Eigen::Vector3d truth = upward_normal(b.spec.rock_face.joint_sets[t]);
    double best = 90;
    const JointSetEstimate* match = nullptr;
    for (const auto& e : r.sets)
      if (const double a = angle_between_planes_deg(e.mean_normal, truth); a < best) best = a, match = &e;
    // Seed 003 Table 2: at most 2 degrees at its dense sites (0.09-0.10 points per cm^2).
    EXPECT_LT(best, 2.0) << "joint set " << t;
    // A row of seed 003's Table 2: truth strike/dip, estimate strike/dip, poles, angular difference.
    const PlaneOrientation& o = b.spec.rock_face.joint_sets[t];
    if (match)
      std::cout << "joint set " << t << ": truth " << o.strike_deg() << "/" << o.dip_deg << ", estimate " << match->orientation.strike_deg()
                << "/" << match->orientation.dip_deg << ", " << match->count << " fits, alpha95 " << match->alpha95_deg << ", angular error "
                << best << " deg\n";
  }
}

}  // namespace
}  // namespace pitlab::estimators

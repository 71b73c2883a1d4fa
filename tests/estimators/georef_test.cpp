// Georeferencing on a synthetic block whose truth is known: 18 nadir cameras at 50 m over pit-like
// relief, a free network that is the truth moved by a known similarity (scale 0.2, 40 degrees, a
// 1 km shift), 8 control and 4 check targets observed with 0.3 px marking noise and surveyed with
// RTK noise (2 cm horizontal, 4 cm vertical, seed 002's network RTK). Both methods must undo the
// similarity and put the check points (compared with their true positions) within the errors the
// inputs explain: the targets' intersection (0.3 px at 50 m / 900 px = 1.7 cm per ray, over ~6
// rays: 0.7 cm horizontally, and x H / B = 5 worse vertically: 3.5 cm) and the datum from 8 GCPs
// (2 / sqrt 8 = 0.7 cm, 4 / sqrt 8 = 1.4 cm): per axis ~1.2 cm horizontal and ~3.8 cm vertical.
// Bounds at 3 sigma on the check-point RMSE: RMSE_H < 3 sqrt(2) 1.2 = 5 cm, RMSE_V < 11 cm.
#include <map>
#include <random>

#include "../core/test_util.hpp"
#include "synthetic_block.hpp"
#include "pitlab/estimators/georef.hpp"

namespace pitlab::estimators {
namespace {

struct Block {
  BundleProblem truth, free;
  GcpSet gcps;                 // surveyed (noisy), in the truth's frame
  std::vector<Eigen::Vector3d> true_targets;
  std::vector<TargetObservation> observations;
  Similarity3 free_from_truth;
};

Block make_block(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> px(0.0, 0.3), h(0.0, 0.02), v(0.0, 0.04);
  std::uniform_real_distribution<double> ux(-30, 80), uy(-30, 60), uz(-8, 8);
  Block b;
  Camera& c = b.truth.camera;
  c = test::pinhole(1000, 750, 900);
  b.truth.poses = test::nadir_lines(3, 6, 10.0, 16.0, 50.0);
  for (int i = 0; i < 300; ++i) b.truth.points.push_back(test::draws(ux, uy, uz, rng));
  for (std::size_t pt = 0; pt < b.truth.points.size(); ++pt)
    for (std::size_t im = 0; im < b.truth.poses.size(); ++im)
      if (const auto q = c.project(b.truth.poses[im].cam_from_world_point(b.truth.points[pt])); q && c.in_image(*q))
        b.truth.observations.push_back({static_cast<int>(im), static_cast<int>(pt), *q});
  for (int t = 0; t < 12; ++t) {
    const Eigen::Vector3d x(-10 + (t % 4) * 20.0 + 3 * (t / 4), (t / 4) * 16.0 + 1, uz(rng) * 0.5);
    b.true_targets.push_back(x);
    const GcpRole role = t % 3 == 2 ? GcpRole::Check : GcpRole::Control;
    std::string id(1, role == GcpRole::Check ? 'C' : 'G');
    id += std::to_string(t);
    b.gcps.points.push_back({id, role, x + test::draws(h, h, v, rng), Eigen::Vector3d(0.02, 0.02, 0.04)});
    for (std::size_t im = 0; im < b.truth.poses.size(); ++im)
      if (const auto q = c.project(b.truth.poses[im].cam_from_world_point(x)); q && c.in_image(*q))
        b.observations.push_back({b.gcps.points.back().id, static_cast<int>(im), *q + test::draws(px, px, rng), *q, 1.0});
  }
  b.free_from_truth = {0.2, Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.1, -0.2, 1).normalized()).toRotationMatrix(), {1000, -400, 30}};
  b.free = b.truth;
  for (auto& p : b.free.poses) p.centre = b.free_from_truth * p.centre, p.world_from_cam = b.free_from_truth.rotation * p.world_from_cam;
  for (auto& x : b.free.points) x = b.free_from_truth * x;
  return b;
}

void expect_checks_within_noise(const Block& b, const GeorefResult& r) {
  int checks = 0;
  double h = 0.0, v = 0.0;
  for (const auto& t : r.targets) {
    if (t.role != GcpRole::Check) continue;
    ++checks;
    const Eigen::Vector3d e = t.estimated - b.true_targets[static_cast<std::size_t>(std::stoi(t.id.substr(1)))];
    h += e.head<2>().squaredNorm(), v += e.z() * e.z();
  }
  ASSERT_EQ(checks, 4);
  EXPECT_LT(std::sqrt(h / checks), 0.05);
  EXPECT_LT(std::sqrt(v / checks), 0.11);
}

TEST(Georef, HelmertUndoesTheFreeNetworksSimilarity) {
  const Block b = make_block(1);
  const GeorefResult r = georeference(b.free, b.gcps, b.observations);
  EXPECT_NEAR(r.helmert.dst_from_src.scale, 5.0, 5.0 * 1e-3);  // 1 / 0.2; 8 GCPs at 2-4 cm over ~90 m
  EXPECT_TRUE(r.rejected.empty());
  expect_checks_within_noise(b, r);
  for (std::size_t i = 0; i < r.model.poses.size(); ++i) EXPECT_LT((r.model.poses[i].centre - b.truth.poses[i].centre).norm(), 0.1);
}

TEST(Georef, GcpBundleAdjustmentKeepsTheChecksWithinNoise) {
  const Block b = make_block(2);
  GeorefOptions o;
  o.method = GeorefMethod::GcpBundle;
  const GeorefResult r = georeference(b.free, b.gcps, b.observations, o);
  EXPECT_EQ(r.model.points.size(), b.free.points.size());  // the GCP points were for the adjustment only
  expect_checks_within_noise(b, r);
}

// Seed 002's blunder case: one control point surveyed 30 cm off among 8 with RTK noise is found by
// data snooping and dropped; the checks stay within the noise.
TEST(Georef, SnoopingDropsA30cmGcpBlunder) {
  Block b = make_block(3);
  b.gcps.points[4].position.x() += 0.30;  // G4, a control point
  const GeorefResult r = georeference(b.free, b.gcps, b.observations);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0], "G4");
  expect_checks_within_noise(b, r);
}

// A wide target search can take a texture saddle or a neighbouring target for the target (seed
// 001's 3 m GPS frame): one measurement of every target moved 40 px (0.9 m at 50 m / 900 px) is
// left out by the triangulation, so the checks stay within the noise; with every measurement used
// (checked once) the checks' RMSE is 23 cm / 90 cm and C2 1.3 m off.
TEST(Georef, AWrongTargetMeasurementIsLeftOut) {
  Block b = make_block(7);
  std::map<std::string, bool> moved;
  for (auto& ob : b.observations)
    if (!moved[ob.id]) ob.pixel += Eigen::Vector2d(40, -25), moved[ob.id] = true;
  expect_checks_within_noise(b, georeference(b.free, b.gcps, b.observations));
  std::vector<Observation2D> views;
  for (const auto& ob : b.observations)
    if (ob.id == "C2") views.push_back({ob.image, 0, ob.pixel});
  ASSERT_GE(views.size(), 4u);
  const auto robust = triangulate_views(b.truth.camera, b.truth.poses, views);
  ASSERT_TRUE(robust);
  EXPECT_LT((*robust - b.true_targets[2]).norm(), 0.05);  // 0.3 px noise over ~6 rays at 50 m: ~1-4 cm
}

// GCP-BA's stated datum (bundle.hpp datum_covariance) against the truth over independent surveys
// of one block: tie points observed and targets marked with 0.1 px noise (the default pool's
// reprojection RMSE is 0.12 px), GCPs surveyed with 2 / 4 cm and the cameras' RTK positions drawn
// with 2.5 / 5 cm, each prior at its stated sigma. The truth is each draw's actual datum error:
// the small-angle similarity of the adjusted tie points' errors (adjusted - true) about their
// centroid, fitted here. Both ways of weighing the images: at 1 px (the default: 10 times the
// noise, so the estimate is not the best-weighted one and its covariance is the sandwich; the
// plain inverse at the a-posteriori sigma gave 1.05-1.36 here, tilts 1.27 / 1.36, scale 1.31), and
// adjusted again at the a-posteriori sigma. Over 100 draws the RMS of error / stated sigma
// estimates 1 with a sd of 1 / sqrt(200) = 7 %: [0.8, 1.25] is about three of them. The stated
// height sigma must be below the control's alone (4 / sqrt 8 = 1.4 cm): the cameras' RTK heights
// add to it.
TEST(Georef, GcpBundleStatesItsDatumSigmaAsTheSurveysScatter) {
  const Block base = make_block(11);
  const char* names[] = {"omega_x", "omega_y", "omega_z", "t_x", "t_y", "t_z", "ln_scale"};
  // The tie points seen in at least 2 images (the rest fix nothing, and the datum leaves them out).
  std::vector<int> views(base.truth.points.size(), 0);
  for (const auto& ob : base.truth.observations) ++views[static_cast<std::size_t>(ob.point)];
  const auto tied = static_cast<int>(std::count_if(views.begin(), views.end(), [](int v) { return v >= 2; }));
  ASSERT_GT(tied, 150);
  for (const bool reweight : {false, true}) {
    std::mt19937_64 rng(12);
    std::normal_distribution<double> px(0.0, 0.1), gh(0.0, 0.02), gv(0.0, 0.04), ch(0.0, 0.025), cv(0.0, 0.05);
    constexpr int kDraws = 100;
    Eigen::Matrix<double, 7, 1> sum_sq = Eigen::Matrix<double, 7, 1>::Zero();
    double stated_z = 0.0, image_sigma = 0.0;
    for (int draw = 0; draw < kDraws; ++draw) {
      Block b = base;
      for (auto& ob : b.free.observations) ob.pixel += test::draws(px, px, rng);
      for (std::size_t k = 0; k < b.gcps.points.size(); ++k) b.gcps.points[k].position = b.true_targets[k] + test::draws(gh, gh, gv, rng);
      for (auto& ob : b.observations) ob.pixel = ob.predicted + test::draws(px, px, rng);
      GeorefOptions o;
      o.method = GeorefMethod::GcpBundle;
      o.reweight_images = reweight;
      for (std::size_t i = 0; i < b.truth.poses.size(); ++i)
        o.centre_priors.push_back({static_cast<int>(i), b.truth.poses[i].centre + test::draws(ch, ch, cv, rng), {0.025, 0.025, 0.05}});
      const GeorefResult r = georeference(b.free, b.gcps, b.observations, o);
      ASSERT_TRUE(r.datum) << "draw " << draw;
      const DatumCovariance& d = *r.datum;
      ASSERT_EQ(d.points, tied);
      // The a-posteriori sigma of one image coordinate: the noise's 0.1 px, more where pixels weigh
      // little against the priors, whose pull the residuals then take up (0.124 px at 1 px).
      EXPECT_NEAR(d.image_sigma_px, reweight ? 0.1 : 0.12, reweight ? 0.015 : 0.03);
      // The weight the final adjustment used: 1 px, or the first (1 px) adjustment's a-posteriori sigma.
      EXPECT_NEAR(r.image_sigma_px, reweight ? 0.12 : 1.0, 0.03);
      Eigen::Matrix<double, 7, 7> n = Eigen::Matrix<double, 7, 7>::Zero();
      Eigen::Matrix<double, 7, 1> rhs = Eigen::Matrix<double, 7, 1>::Zero();
      for (std::size_t i = 0; i < b.truth.points.size(); ++i) {
        if (views[i] < 2) continue;
        const Eigen::Vector3d dx = r.model.points[i] - b.truth.points[i];
        const Eigen::Vector3d c = r.model.points[i] - d.centre_m;
        Eigen::Matrix<double, 3, 7> a;
        a << 0, c.z(), -c.y(), 1, 0, 0, c.x(), -c.z(), 0, c.x(), 0, 1, 0, c.y(), c.y(), -c.x(), 0, 0, 0, 1, c.z();
        n += a.transpose() * a, rhs += a.transpose() * dx;
      }
      const Eigen::Matrix<double, 7, 1> error = n.ldlt().solve(rhs);
      for (int k = 0; k < 7; ++k) sum_sq(k) += error(k) * error(k) / d.covariance(k, k);
      stated_z += std::sqrt(d.covariance(5, 5)) / kDraws;
      image_sigma += d.image_sigma_px / kDraws;
    }
    const char* mode = reweight ? "reweighted" : "at 1 px";
    for (int k = 0; k < 7; ++k) {
      const double rms = std::sqrt(sum_sq(k) / kDraws);
      std::printf("%s: %s: RMS(error / sigma) %.3f\n", mode, names[k], rms);
      EXPECT_GT(rms, 0.8) << mode << ", " << names[k] << ": the stated sigma is too wide";
      EXPECT_LT(rms, 1.25) << mode << ", " << names[k] << ": the stated sigma is too narrow";
    }
    std::printf("%s: image sigma %.4g px, stated t_z sigma %.4f m (the control alone: %.4f m)\n", mode, image_sigma, stated_z, 0.04 / std::sqrt(8.0));
    EXPECT_LT(stated_z, 0.04 / std::sqrt(8.0)) << mode << ": the RTK camera priors' share is missing from the stated datum";
  }
}

TEST(Georef, TooFewObservedControlPointsAreNamed) {
  Block b = make_block(4);
  std::erase_if(b.observations, [](const TargetObservation& o) { return o.id != "G0" && o.id != "G1" && o.id[0] == 'G'; });
  try {
    georeference(b.free, b.gcps, b.observations);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("got 2"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("G3"));
  }
  Block c = make_block(5);
  c.observations.front().id = "G99";  // a target the survey does not have
  try {
    georeference(c.free, c.gcps, c.observations);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("G99"));
  }
  c = make_block(6);
  std::erase_if(c.observations, [](const TargetObservation& o) { return o.id == "C2"; });
  EXPECT_EQ(georeference(c.free, c.gcps, c.observations).unobserved, (std::vector<std::string>{"C2"}));
}

}  // namespace
}  // namespace pitlab::estimators

// The mine-volume method of seed 000 end to end on known truth: two epochs of a terraced pit (the
// second with its floor excavated by 5 m over 11 % of the area), sampled independently with 3 cm
// noise, the second misregistered by a known 1.2 degree + 2.2 m error; trimmed ICP on a subsample,
// the transform applied to the whole cloud, both gridded (TIN), differenced inside the crest, and
// the volume compared with the scene's closed form.
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "epoch_clouds.hpp"
#include "pitlab/estimators/dem.hpp"
#include "pitlab/estimators/icp.hpp"
#include "pitlab/estimators/volume.hpp"
#include "pitlab/sim/raycast.hpp"

namespace pitlab::estimators {
namespace {

constexpr double kDeg = std::numbers::pi / 180;
// The bounds for trimmed ICP at 2-5 cm noise.
constexpr double kTranslationTol_m = 0.01;
constexpr double kRotationTol_deg = 0.002;

// How far the estimate is from undoing the error: the residual transform's rotation angle and
// its displacement at the centre of the sampled area (the origin) and at its farthest corner.
struct Residual {
  double rotation_deg, centre_m, corner_m;
};
Residual residual(const Similarity3& ref_from_mov, const Similarity3& mov_from_ref) {
  const Similarity3 e = ref_from_mov * mov_from_ref;
  const Eigen::Vector3d corner(test::kSampledHalfX_m, test::kSampledHalfY_m, 0);
  return {Eigen::AngleAxisd(e.rotation).angle() / kDeg, e.translation.norm(), (e * corner - corner).norm()};
}

// 4 points / m^2 over 400 m x 320 m: 512,000 points per epoch.
constexpr double kDensity = 4.0;
// Seed 000 estimates on 1 % of a 15-20 million point cloud, 150-200 thousand points; 20 % of
// these clouds is about the same sample (more points constrain the rotation better: its sigma is
// ~0.002 degrees at 20,000 points and ~0.0008 degrees at 100,000).
IcpOptions seed_sample() {
  IcpOptions o;
  o.sample_fraction = 0.2;
  return o;
}

class PitEpochs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new scenes::BuiltScene(test::pit_two_epochs());
    ref_ = new PointCloud(test::sample_surface(scene_->epochs[0].ground.mesh, scene_->frame, kDensity, 0.03, 11));
    mov_ = new PointCloud(test::sample_surface(scene_->epochs[1].ground.mesh, scene_->frame, kDensity, 0.03, 12));
    transform_cloud(test::epoch_misregistration(), *mov_);
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete ref_;
    delete mov_;
  }
  static scenes::BuiltScene* scene_;
  static PointCloud *ref_, *mov_;
};
scenes::BuiltScene* PitEpochs::scene_ = nullptr;
PointCloud* PitEpochs::ref_ = nullptr;
PointCloud* PitEpochs::mov_ = nullptr;

TEST_F(PitEpochs, TrimmedPointToPlaneRecoversTheMisregistration) {
  const IcpResult r = icp(*ref_, *mov_, seed_sample());
  ASSERT_TRUE(r.converged) << r.status;
  const Residual e = residual(r.ref_from_mov, test::epoch_misregistration());
  EXPECT_LT(e.rotation_deg, kRotationTol_deg);
  EXPECT_LT(e.centre_m, kTranslationTol_m);
  EXPECT_LT(e.corner_m, 2 * kTranslationTol_m);  // 0.002 degrees over 256 m is 9 mm
  // The excavated floor (11 % of the points) is rejected, nearly all the rest kept (the last
  // stage keeps pairs within 3 robust sigmas: 99.7 % of normal noise), and the inliers fit at the
  // noise level (point-to-plane: the noise of both clouds, sqrt(2) x 3 cm, along the normal).
  EXPECT_GT(r.inlier_fraction, 0.8);
  EXPECT_LT(r.inlier_fraction, 0.89);
  EXPECT_LT(r.inlier_rmse_m, 0.05);
  EXPECT_GT(r.overlap, 0.85);
  // The sigmas. The points' noise is independent, but the point-to-plane residuals are not: at
  // the benches' edges a plane fits neither face, and those misfits run along the edges. The
  // residuals' variogram sees it (a long range, about 1 % of their variance), and the correlated
  // sigmas (measured: t 2.2 / 1.8 / 1.0 mm, kappa 0.0022 deg) hold the actual error (2.0 mm at
  // the centre, 0.0018 deg) where the independent ones (0.7 / 0.6 / 0.2 mm, 0.0008 deg) are 3-10
  // times too small. Bounds: the error within 3 sigmas (the norms of the sigma vectors).
  EXPECT_TRUE(r.correlation.modelled) << r.correlation.note;
  EXPECT_LT(e.centre_m, 3 * r.sigma_translation_m.norm());
  EXPECT_LT(e.rotation_deg, 3 * r.sigma_rotation_deg.norm());
  EXPECT_LT(r.sigma_translation_m.maxCoeff(), 5e-3);
  EXPECT_LT(r.sigma_translation_independent_m.maxCoeff(), 1e-3);
  EXPECT_GT(r.sigma_translation_m.minCoeff(), 0.0);
  // The log shows the descent: the first iteration's rmse is the misregistration's.
  ASSERT_GE(r.log.size(), 3u);
  EXPECT_GT(r.log.front().rmse_m, 10 * r.log.back().rmse_m);
  std::size_t in_histogram = 0;
  for (auto n : r.residuals.counts) in_histogram += n;
  EXPECT_EQ(in_histogram, r.moving_sample);
  const RigidParameters p = rigid_parameters(r.ref_from_mov);
  EXPECT_LT((rigid_transform(p).matrix() - r.ref_from_mov.matrix()).norm(), 1e-12);
}

// Without trimming the 5 m deep floor drags the fit down: the "visibly fails".
TEST_F(PitEpochs, UntrimmedIcpIsPulledByTheExcavation) {
  IcpOptions o = seed_sample();
  o.overlap = 1.0;
  const IcpResult r = icp(*ref_, *mov_, o);
  const Residual e = residual(r.ref_from_mov, test::epoch_misregistration());
  EXPECT_GT(e.centre_m, 0.1) << "untrimmed ICP should be biased by the 11 % of points 5 m lower";
}

TEST_F(PitEpochs, FixedOverlapAndDistanceScheduleAlsoRecoverIt) {
  IcpOptions o = seed_sample();
  o.overlap = 0.8;
  o.max_distance_m = {10.0, 1.0, 0.2};
  const IcpResult r = icp(*ref_, *mov_, o);
  ASSERT_TRUE(r.converged) << r.status;
  const Residual e = residual(r.ref_from_mov, test::epoch_misregistration());
  EXPECT_LT(e.rotation_deg, kRotationTol_deg);
  EXPECT_LT(e.centre_m, kTranslationTol_m);
  EXPECT_EQ(r.log.back().stage, 2);
}

TEST_F(PitEpochs, StableAreaOutsideTheCrestIsEnough) {
  IcpOptions o = seed_sample();
  o.stable_area = Polygon{scene_->frame, {{-200, -160}, {200, -160}, {200, 160}, {-200, 160}}, {scene_->mask.outer}};
  const IcpResult r = icp(*ref_, *mov_, o);
  ASSERT_TRUE(r.converged) << r.status;
  const Residual e = residual(r.ref_from_mov, test::epoch_misregistration());
  EXPECT_LT(e.rotation_deg, 5 * kRotationTol_deg);  // the gently undulating ground constrains less than the pit
  EXPECT_LT(e.centre_m, 2 * kTranslationTol_m);
}

// The same stable ground as a raster (cells > 0 stable: a map of the works as scenes write
// stable.tif), 2 m cells outside the crest: the same result within the tolerances above; a raster
// in another frame is refused.
TEST_F(PitEpochs, StableGroundAsARasterMask) {
  IcpOptions o = seed_sample();
  Raster mask = Raster::filled(200, 160, {-200, 160, 2, -2}, scene_->frame, 0.0);
  const Raster inside = mask_fractions(mask, scene_->mask);
  for (std::size_t i = 0; i < mask.values.size(); ++i) mask.values[i] = inside.values[i] > 0 ? 0.0 : 1.0;
  o.stable_mask = mask;
  const IcpResult r = icp(*ref_, *mov_, o);
  ASSERT_TRUE(r.converged) << r.status;
  const Residual e = residual(r.ref_from_mov, test::epoch_misregistration());
  EXPECT_LT(e.rotation_deg, 5 * kRotationTol_deg);
  EXPECT_LT(e.centre_m, 2 * kTranslationTol_m);
  o.stable_mask->frame = Frame::enu({10, 10, 0});
  EXPECT_THROW(icp(*ref_, *mov_, o), InputError);
}

// Seed 000's whole method: the aligned epochs gridded at 0.25 m and differenced inside the crest
// give the excavated volume (about 72,000 m^3) within the 0.5 %. Error budget at these
// densities: ICP's 1-2 mm vertical error over the 68,000 m^2 crest area is ~0.1 %; the TIN
// cutting the cut's top and bottom breaklines errs by opposite signs (< 0.05 %); the 3 cm point
// noise averages to ~2 m^3.
TEST_F(PitEpochs, AlignedDifferenceGivesTheExcavatedVolume) {
  const IcpResult r = icp(*ref_, *mov_, seed_sample());
  ASSERT_TRUE(r.converged) << r.status;
  PointCloud aligned = *mov_;
  transform_cloud(r.ref_from_mov, aligned);
  DemOptions d;
  d.resolution_m = 0.25;
  const Dem before = grid_dem(*ref_, d), after = grid_dem(aligned, d);
  VolumeOptions v;
  v.mask = scene_->mask;
  v.sigma_before_m = v.sigma_after_m = 0.03;
  const VolumeResult vol = volume(dem_difference(after.heights, before.heights), v);
  const double truth = scene_->epochs[1].excavated_m3;
  ASSERT_GT(truth, 50000.0);
  EXPECT_NEAR(-vol.net_m3 / truth, 1.0, 0.005);
  // The gross cut also holds the noise's negative half over the unchanged 54,000 m^2: about
  // 0.4 x 4 cm per m^2, 1.5 % of the truth, balanced by an equal fill.
  EXPECT_GT(vol.cut_m3 / truth, 1.0);
  EXPECT_LT(vol.cut_m3 / truth, 1.03);
  EXPECT_NEAR(vol.cut_m3 - vol.fill_m3, -vol.net_m3, 1e-6);
  EXPECT_LT(vol.nodata_area_m2, 1e-3 * vol.mask_area_m2);
  EXPECT_NEAR(vol.mask_area_m2 / scene_->mask.area(), 1.0, 1e-9);
  // Thresholded at LoD = 1.96 x sqrt(2) x 3 cm = 8.3 cm: the 5 m cut is all significant, the noise
  // mostly not, so the thresholded net is within 1 % too and its cells cover about the floor.
  EXPECT_NEAR(-vol.lod_net_m3 / truth, 1.0, 0.01);
  EXPECT_NEAR(vol.mean_lod_m, 1.96 * std::sqrt(2.0) * 0.03, 1e-9);
  std::printf("volume: truth %.1f, net %.1f (%.3f %%), lod net %.1f, random sigma %.1f m3\n", truth, vol.net_m3,
              100 * (-vol.net_m3 / truth - 1), vol.lod_net_m3, vol.sigma.random_m3);
}

// Without ICP the 2.2 m + 1.2 degree misregistration swamps the change: the reason the seed aligns first.
TEST_F(PitEpochs, MisregisteredEpochsGiveAWrongVolume) {
  DemOptions d;
  d.resolution_m = 0.5;
  const Dem before = grid_dem(*ref_, d), after = grid_dem(*mov_, d);
  VolumeOptions v;
  v.mask = scene_->mask;
  const VolumeResult vol = volume(dem_difference(after.heights, before.heights), v);
  EXPECT_GT(std::abs(-vol.net_m3 / scene_->epochs[1].excavated_m3 - 1.0), 0.2);
}

// Issue 28: two laser scans of the pit (scenes/pit_floor_cut.yaml's first epoch) from one station
// on its south rim (0, -150, 2 m; 0.27 degree steps, 295,000 points each, 15 mm range noise,
// independent noise), the second turned by 1 degree about a tilted axis through its centroid and
// shifted by (1.4, -1.2, 0.6) m. Seen from one station the terraced pit turns about its vertical
// almost freely: trimmed ICP as it was (no gross phase, no acceleration) keeps the 60-65 % of
// pairs that already agree, slides by about 1e-3 degrees an iteration and stops unconverged at
// 100 (kappa -0.11 of the true -0.94 degrees). The default (a gross phase of untrimmed pairs
// within a shrinking cap, Anderson acceleration) converges in 53 iterations, 2 mm RMS from the
// truth over the scan. Bounds: the rotation within 0.005 degrees (2 cm at the scan's 250 m
// reach) and the centroid within 5 mm, about three times the errors measured (0.0015 degrees,
// 1.9 mm), and at most 80 iterations.
TEST(PitScans, OneStationPairADegreeApartConvergesWithTheDefaults) {
  const scenes::BuiltScene scene = test::pit_two_epochs();
  const RayCaster ground(scene.epochs[0].ground.mesh);
  sim::ScanOptions so;
  so.station = {0, -150, 2};
  so.step_deg = 0.27;
  const PointCloud ref = sim::laser_scan(ground, so, scene.frame);
  so.seed = 2;
  PointCloud mov = sim::laser_scan(ground, so, scene.frame);
  ASSERT_GT(mov.size(), 250000u);
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& p : mov.positions) m += p;
  m /= static_cast<double>(mov.size());
  const Eigen::Matrix3d r = Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d(0.2, -0.3, 1.0).normalized()).toRotationMatrix();
  const Similarity3 mov_from_ref = Similarity3::rigid(r, m + Eigen::Vector3d(1.4, -1.2, 0.6) - r * m);
  transform_cloud(mov_from_ref, mov);

  IcpOptions before;
  before.gross_phase = false, before.anderson_memory = 0;
  const IcpResult plain = icp(ref, mov, before);
  EXPECT_FALSE(plain.converged);
  const IcpResult r_default = icp(ref, mov, {});
  ASSERT_TRUE(r_default.converged) << r_default.status;
  const Similarity3 e = r_default.ref_from_mov * mov_from_ref;
  const double rot = Eigen::AngleAxisd(e.rotation).angle() / kDeg, centre = (e * m - m).norm();
  std::printf("  plain: %d iterations, converged %d; default: %d iterations (%d accelerations rejected), rotation error %.5f deg, "
              "centroid %.4f m\n", plain.iterations, plain.converged, r_default.iterations, r_default.accelerations_rejected, rot, centre);
  EXPECT_LT(rot, 0.005);
  EXPECT_LT(centre, 0.005);
  EXPECT_LE(r_default.iterations, 80);
}

}  // namespace
}  // namespace pitlab::estimators

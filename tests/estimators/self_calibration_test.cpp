// Self-calibration in bundle adjustment on synthetic blocks with known intrinsics: a 3 x 6 block
// at 50 m over nearly flat ground (+-0.3 m), 0.5 px noise, RTK-like centre priors (3 cm) as the
// gauge, the focal length started 3 % off and the radial distortion at zero.
//
// Why two geometries: over flat ground a nadir block cannot separate the focal length from the
// flying height (f' = f (1 + e) with the ground moved by e H fits the images as well; Kraus,
// Photogrammetry vol. 1, and the drift seen on the rendered pool flight), so it is not asserted
// beyond being worse; obliques (every other image pitched 25 degrees, alternating directions)
// break the correlation, the standard cure. Measured: nadir 159 % off (diverged), oblique 0.10 %.
// Tolerances: the focal length within 0.2 % alone; with k1 and k2 free within 0.5 % (the radial
// terms absorb part of a scale change across the image: measured 0.28 %); k1 within 0.005 of
// -0.08 and k2 of 0.01 (measured -0.0802, 0.0103).
#include <random>

#include "../core/test_util.hpp"
#include "synthetic_block.hpp"
#include "pitlab/estimators/bundle.hpp"

namespace pitlab::estimators {
namespace {

BundleProblem block(bool obliques, const Distortion& distortion, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> px_noise(0.0, 0.5), gnss(0.0, 0.03);
  std::uniform_real_distribution<double> ux(-40, 80), uy(-40, 60), uz(-0.3, 0.3);
  BundleProblem truth;
  Camera& c = truth.camera;
  c = test::pinhole(1000, 750, 900);
  c.distortion = distortion;
  truth.poses = test::nadir_lines(3, 6, 10.0, 18.0, 50.0);
  for (int line = 0; line < 3; ++line)
    for (int k = 1; k < 6 && obliques; k += 2) {
      Pose& p = truth.poses[static_cast<std::size_t>(line * 6 + k)];
      const double pitch = (line % 2 ? 25.0 : -25.0) * 3.14159265358979 / 180;
      p.world_from_cam = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).toRotationMatrix() * p.world_from_cam;
    }
  for (int i = 0; i < 1500; ++i) truth.points.push_back(test::draws(ux, uy, uz, rng));
  for (std::size_t pt = 0; pt < truth.points.size(); ++pt)
    for (std::size_t im = 0; im < truth.poses.size(); ++im) {
      const auto px = c.project(truth.poses[im].cam_from_world_point(truth.points[pt]));
      if (px && c.in_image(*px))
        truth.observations.push_back({static_cast<int>(im), static_cast<int>(pt), *px + test::draws(px_noise, px_noise, rng)});
    }
  for (std::size_t im = 0; im < truth.poses.size(); ++im)
    truth.centre_priors.push_back({static_cast<int>(im), truth.poses[im].centre + test::draws(gnss, gnss, gnss, rng),
                                   Eigen::Vector3d::Constant(0.03)});
  return truth;
}

BundleProblem perturbed(BundleProblem p) {
  p.camera.fx_px *= 1.03, p.camera.fy_px *= 1.03;
  p.camera.distortion = {};
  for (auto& x : p.points) x.z() += 0.5;
  return p;
}

TEST(SelfCalibration, ObliquesRecoverTheFocalLengthThatANadirBlockCannot) {
  const Distortion none;
  BundleOptions o;
  o.fixed_images = {};
  o.refine_focal = true;
  BundleProblem nadir = perturbed(block(false, none, 1)), oblique = perturbed(block(true, none, 1));
  bundle_adjust(nadir, o);
  bundle_adjust(oblique, o);
  const double e_nadir = std::abs(nadir.camera.fx_px / 900 - 1), e_oblique = std::abs(oblique.camera.fx_px / 900 - 1);
  RecordProperty("focal_error_nadir", std::to_string(e_nadir));
  RecordProperty("focal_error_oblique", std::to_string(e_oblique));
  EXPECT_LT(e_oblique, 0.002);
  EXPECT_LT(std::abs(oblique.camera.fy_px / 900 - 1), 0.002);
  EXPECT_GT(e_nadir, 2 * e_oblique);
}

TEST(SelfCalibration, RadialDistortionIsRecoveredFromZero) {
  Distortion d;
  d.k1 = -0.08, d.k2 = 0.01;
  BundleOptions o;
  o.fixed_images = {};
  o.refine_focal = o.refine_radial = true;
  BundleProblem p = perturbed(block(true, d, 2));
  bundle_adjust(p, o);
  EXPECT_NEAR(p.camera.distortion.k1, -0.08, 0.005);
  EXPECT_NEAR(p.camera.distortion.k2, 0.01, 0.005);
  EXPECT_LT(std::abs(p.camera.fx_px / 900 - 1), 0.005);
  EXPECT_LT(reprojection_rmse(p), 0.75);  // the noise, 0.707 px per observation
}

}  // namespace
}  // namespace pitlab::estimators

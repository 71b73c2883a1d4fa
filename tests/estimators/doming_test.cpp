// Doming (James & Robson 2014, ESPL 39) on synthetic blocks, found by validation's detector: a
// 5 x 12 nadir block at 50 m (1000 x 750 px, f 900 px: 81 % / 64 % overlap) over nearly flat
// ground (+-0.2 m), 0.5 px noise, three GCPs at 1 cm, the focal length started 2 % off and the
// radial distortion at zero, self-calibrated (f, k1, k2) against a true lens with k3 as well (a
// richer model than the estimated one, as real lenses are). Truth: the points' known heights.
// Geometries: the parallel lines alone; cross-hatched (the block flown again along y); obliques
// (every other image pitched 20 degrees, alternating directions by line).
#include <Eigen/Geometry>
#include <random>

#include "../core/test_util.hpp"
#include "synthetic_block.hpp"
#include "pitlab/estimators/bundle.hpp"
#include "pitlab/validation/doming.hpp"

namespace pitlab::estimators {
namespace {

enum class Geometry { Parallel, CrossHatched, Oblique };

struct Outcome {
  validation::DomeFit fit;
  double k1 = 0, k2 = 0, focal = 0;
};

Outcome fly(Geometry g, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> px_noise(0.0, 0.5);
  std::uniform_real_distribution<double> ux(-10, 98), uy(-10, 90), uz(-0.2, 0.2);
  BundleProblem truth;
  Camera& c = truth.camera;
  c = test::pinhole(1000, 750, 900);
  c.distortion.k1 = -0.08, c.distortion.k2 = 0.01, c.distortion.k3 = 0.004;
  truth.poses = test::nadir_lines(5, 12, 8.0, 20.0, 50.0);
  if (g == Geometry::CrossHatched) {
    // The same block flown again along y: lines 20 m apart along x, 8 m between exposures.
    for (int line = 0; line < 5; ++line)
      for (int k = 0; k < 10; ++k) {
        Pose p;
        p.world_from_cam = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                           (Eigen::Matrix3d() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();
        p.centre = {4.0 + line * 20.0, k * 8.0, 50.0};
        truth.poses.push_back(p);
      }
  }
  if (g == Geometry::Oblique)
    for (std::size_t i = 1; i < truth.poses.size(); i += 2) {
      const double pitch = ((i / 12) % 2 ? 20.0 : -20.0) * M_PI / 180;
      truth.poses[i].world_from_cam = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).toRotationMatrix() * truth.poses[i].world_from_cam;
    }
  for (int i = 0; i < 3000; ++i) truth.points.push_back(test::draws(ux, uy, uz, rng));
  for (std::size_t pt = 0; pt < truth.points.size(); ++pt)
    for (std::size_t im = 0; im < truth.poses.size(); ++im) {
      const auto px = c.project(truth.poses[im].cam_from_world_point(truth.points[pt]));
      if (px && c.in_image(*px))
        truth.observations.push_back({static_cast<int>(im), static_cast<int>(pt), *px + test::draws(px_noise, px_noise, rng)});
    }
  // Three GCPs near three corners, surveyed to 1 cm.
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(88, 0), Eigen::Vector2d(44, 80)}) {
    std::size_t best = 0;
    for (std::size_t pt = 1; pt < truth.points.size(); ++pt)
      if ((truth.points[pt].head<2>() - corner).norm() < (truth.points[best].head<2>() - corner).norm()) best = pt;
    truth.point_priors.push_back({static_cast<int>(best), truth.points[best], Eigen::Vector3d::Constant(0.01)});
  }
  BundleProblem p = truth;
  p.camera.fx_px *= 1.02, p.camera.fy_px *= 1.02;
  p.camera.distortion = {};
  BundleOptions o;
  o.fixed_images = {};
  o.refine_focal = o.refine_radial = true;
  o.max_iterations = 200;
  bundle_adjust(p, o);
  Outcome out;
  out.k1 = p.camera.distortion.k1, out.k2 = p.camera.distortion.k2, out.focal = p.camera.fx_px;
  std::vector<validation::DomeSample> s;
  for (std::size_t pt = 0; pt < truth.points.size(); pt += 10)
    if (truth.points[pt].x() > 0 && truth.points[pt].x() < 88 && truth.points[pt].y() > 0 && truth.points[pt].y() < 80)
      s.push_back({truth.points[pt].head<2>(), p.points[pt].z() - truth.points[pt].z()});
  out.fit = validation::fit_dome(s);
  return out;
}

// The dome appears with parallel nadir lines and goes with obliques. Measured (seed 3): parallel
// -0.568 +- 0.008 m (a bowl: k1 came out -0.091 for -0.080, the focal length 1.8 % long),
// cross-hatched 0.062 +- 0.006 m (nine times smaller, still significant: every image is still
// nadir, and the two directions only break the correlation in part), obliques 0.010 +- 0.008 m,
// p = 0.19 (k1 -0.0803). The bounds: the parallel dome over 0.2 m and 10 sigma; cross-hatching
// at least 4 times smaller; the oblique block's dome not significant at 1 % and under 3 cm (the
// points' own noise, 2.4 cm RMS, sets the scale).
TEST(Doming, ParallelNadirLinesDomeCrossHatchingReducesItObliquesRemoveIt) {
  const Outcome parallel = fly(Geometry::Parallel, 3), cross = fly(Geometry::CrossHatched, 3), oblique = fly(Geometry::Oblique, 3);
  for (const auto& [name, o] : {std::pair{"parallel", &parallel}, std::pair{"cross_hatched", &cross}, std::pair{"oblique", &oblique}})
    RecordProperty(std::string("dome_m_") + name, std::to_string(o->fit.dome_height_m));
  EXPECT_TRUE(parallel.fit.significant);
  EXPECT_GT(std::abs(parallel.fit.dome_height_m), 0.2);
  EXPECT_GT(std::abs(parallel.fit.dome_height_m), 10 * parallel.fit.dome_height_sigma_m);
  EXPECT_LT(std::abs(cross.fit.dome_height_m), std::abs(parallel.fit.dome_height_m) / 4);
  EXPECT_FALSE(oblique.fit.significant) << "p = " << oblique.fit.p_value;
  EXPECT_LT(std::abs(oblique.fit.dome_height_m), 0.03);
  // The mechanism: the parallel block's radial distortion is wrong, the oblique block's right.
  EXPECT_GT(std::abs(parallel.k1 + 0.08), 5 * std::abs(oblique.k1 + 0.08));
}

}  // namespace
}  // namespace pitlab::estimators

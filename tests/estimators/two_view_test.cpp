// Two-view geometry on synthetic projections: the recovered relative pose against the true one, and
// triangulated points against the true points (in the model's unit-baseline scale), with the depth
// tolerance of the normal case D^2 / (B f) sigma.
#include <algorithm>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/estimators/two_view.hpp"

namespace pitlab::estimators {
namespace {

Camera test_camera() {
  Camera c;
  c.width_px = 640, c.height_px = 480, c.fx_px = c.fy_px = 800, c.cx_px = 319.5, c.cy_px = 239.5;
  return c;
}

// Camera axes of a nadir view with the image top north: x east, y south, z down.
Pose nadir(const Eigen::Vector3d& c) {
  Pose p;
  p.world_from_cam << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  p.centre = c;
  return p;
}

TEST(TwoView, RecoversRelativePoseAndStructure) {
  const Camera cam = test_camera();
  const Pose a = nadir({0, 0, 50}), b = nadir({10, 0, 50});
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> ux(-15, 25), uy(-15, 15), uz(-15, 15);  // a pit-like relief
  std::normal_distribution<double> noise(0.0, 0.5);
  Features fa, fb;
  PairMatches pair;
  std::vector<Eigen::Vector3d> truth;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d p = test::draws(ux, uy, uz, rng);
    const auto xa = cam.project(a.cam_from_world_point(p)), xb = cam.project(b.cam_from_world_point(p));
    if (!cam.in_image(*xa) || !cam.in_image(*xb)) continue;
    fa.xy.push_back((*xa + test::draws(noise, noise, rng)).cast<float>());
    fb.xy.push_back((*xb + test::draws(noise, noise, rng)).cast<float>());
    const int idx = static_cast<int>(fa.xy.size()) - 1;
    pair.matches.emplace_back(idx, idx);
    truth.push_back(p);
  }
  ASSERT_GT(truth.size(), 200u);
  const auto m = two_view_model(cam, fa, fb, pair);
  ASSERT_TRUE(m.has_value());
  // In camera a's frame the baseline points along +x (east); no relative rotation. The linear
  // 8-point estimate is not the maximum-likelihood one (bundle adjustment refines it): with
  // 0.5 px noise it is good to about 0.15 degrees here, hence 0.005 rad and 0.01 of the baseline.
  EXPECT_LT((m->b.centre - Eigen::Vector3d(1, 0, 0)).norm(), 0.01);
  EXPECT_LT(Eigen::AngleAxisd(m->b.world_from_cam).angle(), 0.005);
  EXPECT_GT(m->median_angle_deg, 8.0);  // 10 m base at 50 m: about 11 degrees
  // Points in a's frame over the 10 m baseline; depth sigma 50^2 / (10 x 800) x 0.5 = 0.16 m, i.e.
  // 0.016 model units: the median error stays within 2 sigma of it plus what the relative
  // pose's own error adds: a rotation error d (rad) shifts every disparity by f d, which moves a
  // point at depth Z by Z^2 / B d, 25 d at the median depth of 5 baselines (0.0016 rad in clang's
  // build, where other last bits pick other RANSAC samples, gives a median of 0.037; gcc's 0.0020
  // gives 0.017: the direction of the error matters too).
  const double rotation_err = Eigen::AngleAxisd(m->b.world_from_cam).angle();
  std::vector<double> err;
  for (std::size_t k = 0; k < m->points.size(); ++k) {
    const Eigen::Vector3d t = a.cam_from_world_point(truth[static_cast<std::size_t>(m->matches[k].first)]) / 10.0;
    err.push_back((m->points[k] - t).norm());
  }
  std::nth_element(err.begin(), err.begin() + static_cast<long>(err.size() / 2), err.end());
  EXPECT_LT(err[err.size() / 2], 0.032 + 25 * rotation_err) << "rotation error " << rotation_err;
  EXPECT_GE(m->points.size(), 0.95 * truth.size());
}

TEST(TwoView, TriangulationChecksRejectNarrowAnglesAndPointsBehind) {
  const Camera cam = test_camera();
  const Pose a = nadir({0, 0, 50}), b = nadir({10, 0, 50}), close = nadir({0.05, 0, 50});
  const Eigen::Vector3d p(2, 3, 0);
  const Eigen::Vector2d xa = *cam.project(a.cam_from_world_point(p)), xb = *cam.project(b.cam_from_world_point(p));
  const auto q = triangulate(cam, a, b, xa, xb);
  ASSERT_TRUE(q.has_value());
  EXPECT_LT((*q - p).norm(), 1e-6);
  EXPECT_FALSE(triangulate(cam, a, close, xa, *cam.project(close.cam_from_world_point(p))).has_value());  // 0.06 degrees
  EXPECT_FALSE(triangulate(cam, a, b, xa, xb + Eigen::Vector2d(0, 10)).has_value());                     // reprojection
}

}  // namespace
}  // namespace pitlab::estimators

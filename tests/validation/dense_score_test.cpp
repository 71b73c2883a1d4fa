// The benchmark scores of a dense cloud (validation/dense_score.hpp) on a synthetic scene whose
// answer follows from its construction: a 10 x 10 m flat square, half of it covered by a 0.1 m
// grid of points of which every tenth is lifted 1 m off the surface; a 60-degree face beside it
// without points; a downward face no camera can see. One camera 50 m above, wide enough for all.
#include <gtest/gtest.h>

#include <cmath>

#include "../core/test_util.hpp"
#include "pitlab/validation/dense_score.hpp"

namespace pitlab::validation {
namespace {

Mesh scene() {
  Mesh m;
  auto v = [&](double x, double y, double z) { return m.add_vertex(MeshPoint(x, y, z)); };
  const auto a = v(0, 0, 0), b = v(10, 0, 0), c = v(10, 10, 0), d = v(0, 10, 0);
  m.add_face(a, b, c);
  m.add_face(a, c, d);
  // Rising 8.66 m over 5 m towards +x: slope 60 degrees, normal (-0.866, 0, 0.5), 50 m^2.
  m.add_face(v(20, 0, 0), v(25, 0, 5 * std::sqrt(3.0)), v(20, 10, 0));
  // Facing down (normal -z), 12.5 m^2: the camera above cannot see it.
  m.add_face(v(30, 0, -5), v(30, 5, -5), v(35, 0, -5));
  return m;
}

TEST(DenseScore, AccuracyCompletenessAndFScoreOfAKnownCloud) {
  const Mesh m = scene();
  const RayCaster rc(m);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 100; ++j) points.emplace_back(0.1 * i, 0.1 * j, (i * 100 + j) % 10 == 0 ? 1.0 : 0.0);
  Camera cam;
  cam.width_px = 1000, cam.height_px = 1000, cam.fx_px = cam.fy_px = 400, cam.cx_px = cam.cy_px = 499.5;
  const Pose above = Pose::look_at({15, 5, 50}, {15, 5, 0}, {0, 1, 0});
  DenseScoreOptions o;
  o.tau_m = {0.2, 2.0};
  o.sample_spacing_m = 0.1;
  o.min_views = 1;
  const DenseScore s = score_dense(points, m, rc, cam, {above}, o);
  EXPECT_EQ(s.points, 5000u);
  // Samples: area / spacing^2 = 10,000 flat + 5,000 steep seen, 1,250 unseen (to within one each).
  EXPECT_NEAR(static_cast<double>(s.samples), 15000, 2);
  EXPECT_NEAR(static_cast<double>(s.samples_unseen), 1250, 1);
  ASSERT_EQ(s.classes.size(), 3u);
  const DenseScoreClass &flat = s.classes[0], &slopes = s.classes[1], &steep = s.classes[2];
  EXPECT_EQ(flat.points, 5000u);
  EXPECT_EQ(slopes.samples, 0u);
  EXPECT_NEAR(static_cast<double>(steep.samples), 5000, 1);
  // tau 0.2 m: the lifted tenth is 1 m off (accuracy 0.9 exactly); the points reach the samples
  // with x < 4.9 + 0.2 m, 51 % of the square (sampling noise: sd 0.5 %, tolerance 4 sd).
  EXPECT_DOUBLE_EQ(s.at[0].accuracy, 0.9);
  EXPECT_NEAR(flat.at[0].completeness, 0.51, 0.02);
  EXPECT_NEAR(s.at[0].completeness, 0.51 * 10000 / 15000, 0.015);
  EXPECT_NEAR(flat.at[0].f_score, 2 * 0.9 * 0.51 / 1.41, 0.015);
  EXPECT_EQ(steep.at[0].completeness, 0.0);
  EXPECT_TRUE(std::isnan(steep.at[0].accuracy));  // no point lies nearest to the face
  // tau 2 m: every point is within; the flat samples up to x = 6.9 m are reached.
  EXPECT_DOUBLE_EQ(s.at[1].accuracy, 1.0);
  EXPECT_NEAR(flat.at[1].completeness, 0.69, 0.02);

  // Bad options and inputs name the problem.
  DenseScoreOptions bad = o;
  bad.tau_m = {0.0};
  PITLAB_EXPECT_INPUT_ERROR(score_dense(points, m, rc, cam, {above}, bad), "tau must be > 0");
  bad = o;
  bad.tau_m.clear();
  PITLAB_EXPECT_INPUT_ERROR(score_dense(points, m, rc, cam, {above}, bad), "no threshold");
  PITLAB_EXPECT_INPUT_ERROR(score_dense({}, m, rc, cam, {above}, o), "no point");
  bad = o;
  bad.min_views = 2;  // one camera only
  PITLAB_EXPECT_INPUT_ERROR(score_dense(points, m, rc, cam, {above}, bad), "no sample", "2 images");
  bad = o;
  bad.sample_spacing_m = 1e-4;
  PITLAB_EXPECT_INPUT_ERROR(score_dense(points, m, rc, cam, {above}, bad), "50 million");
}

}  // namespace
}  // namespace pitlab::validation

// Target discs on creased ground: a mesh is planar per triangle, so a disc laid in the mean tangent
// plane of two triangles must be raised above the crease between them, or the ground cuts it.
// Truth: the V-shaped ground z = s |x| (a valley along y) has, at a disc centred on its crease, a
// tangent normal straight up (heights 0.5 m either side are equal) and the ground at the disc's rim
// x = +-r rises s r above that plane: the lift is s r exactly (the rings sample x = +-r). A ridge
// z = -s |x| lies below the plane everywhere (no lift); a plane tilted by s needs no lift either
// and its normal is (-s, 0, 1) normalised.
#include <gtest/gtest.h>

#include <cmath>

#include "pitlab/scenes/targets.hpp"

namespace pitlab::scenes {
namespace {

// Two half-planes z = k |x| (k > 0 a valley, k < 0 a ridge) or the plane z = k x (tilted), over
// x, y in [-5, 5], as 4 triangles.
Mesh ground(double k, bool tilted) {
  Mesh m;
  auto z = [&](double x) { return tilted ? k * x : k * std::abs(x); };
  const auto a = m.add_vertex({-5, -5, z(-5)}), b = m.add_vertex({0, -5, z(0)}), c = m.add_vertex({5, -5, z(5)});
  const auto d = m.add_vertex({-5, 5, z(-5)}), e = m.add_vertex({0, 5, z(0)}), f = m.add_vertex({5, 5, z(5)});
  m.add_face(a, b, e), m.add_face(a, e, d), m.add_face(b, c, f), m.add_face(b, f, e);
  return m;
}

constexpr double kTol = 1e-9;  // ray casts of planar triangles: exact to rounding

TEST(TargetDisc, IsRaisedAboveAValleyCreaseByItsSlopeTimesItsRadius) {
  const Mesh m = ground(0.05, false);
  const SurfaceSampler s(m);
  const auto d = target_disc(s, {0.0, 0.0}, 0.3);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(d->normal.z(), 1.0, kTol);
  EXPECT_NEAR(d->centre.z(), 0.05 * 0.3, kTol);  // 15 mm: a 2 mm disc would show a sliver
}

TEST(TargetDisc, SitsOnARidgeAndOnAPlaneWithoutLift) {
  const Mesh ridge = ground(-0.05, false), plane = ground(0.1, true);
  const SurfaceSampler sr(ridge), sp(plane);
  const auto r = target_disc(sr, {0.0, 1.0}, 0.3), p = target_disc(sp, {1.0, 1.0}, 0.3);
  ASSERT_TRUE(r.has_value() && p.has_value());
  EXPECT_NEAR(r->centre.z(), 0.0, kTol);
  EXPECT_NEAR(p->centre.z(), 0.1, kTol);
  EXPECT_NEAR(p->normal.x(), -0.1 / std::sqrt(1.01), kTol);
  EXPECT_NEAR(p->normal.y(), 0.0, kTol);
  EXPECT_FALSE(target_disc(sp, {9.0, 0.0}, 0.3).has_value());  // off the mesh
}

}  // namespace
}  // namespace pitlab::scenes

// Distances to a true surface (validation/surface.hpp) against closed forms on a plane.
#include <gtest/gtest.h>

#include "pitlab/validation/surface.hpp"

namespace pitlab::validation {
namespace {

// The plane z = 0 over [0, 1]^2, its faces counter-clockwise seen from above (normal +z).
Mesh unit_square() {
  Mesh m;
  const auto a = m.add_vertex(MeshPoint(0, 0, 0)), b = m.add_vertex(MeshPoint(1, 0, 0)), c = m.add_vertex(MeshPoint(1, 1, 0)),
             d = m.add_vertex(MeshPoint(0, 1, 0));
  m.add_face(a, b, c);
  m.add_face(a, c, d);
  return m;
}

TEST(Surface, NearestPointAndSignOnAPlane) {
  const Mesh m = unit_square();
  const RayCaster rc(m);
  EXPECT_NEAR(rc.nearest({0.3, 0.2, 1.5}).signed_distance, 1.5, 1e-12);   // above (normal +z)
  EXPECT_NEAR(rc.nearest({0.3, 0.2, -0.7}).signed_distance, -0.7, 1e-12); // below
  const auto off = rc.nearest({2.0, 0.5, 0.0});                             // beyond the edge x = 1
  EXPECT_NEAR(off.signed_distance, 1.0, 1e-12);
  EXPECT_TRUE(off.point.isApprox(Eigen::Vector3d(1.0, 0.5, 0.0), 1e-12));
}

TEST(Surface, DistancesAfterAKnownSimilarity) {
  // The plane z = 0 over [0, 1]^2; points at heights 0.1 and -0.2, moved by a similarity that
  // doubles them and lifts them 0.5: distances 0.7 and 0.1.
  const Mesh m = unit_square();
  const RayCaster rc(m);
  Similarity3 T;
  T.scale = 2.0;
  T.translation = {0.0, 0.0, 0.5};
  const auto dist = surface_distances({{0.2, 0.2, 0.1}, {0.3, 0.1, -0.2}}, rc, T);
  ASSERT_EQ(dist.size(), 2u);
  EXPECT_NEAR(dist[0], 0.7, 1e-12);
  EXPECT_NEAR(dist[1], 0.1, 1e-12);
}

}  // namespace
}  // namespace pitlab::validation

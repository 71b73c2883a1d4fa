// Polygon area, containment and validity against hand-computed shapes.
#include "pitlab/core/point_cloud.hpp"
#include "pitlab/core/polygon.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {

TEST(Polygon, AreaAndContainment) {
  Polygon p;
  p.outer = {{0, 0}, {4, 0}, {4, 3}, {0, 3}};  // 12 m^2
  p.holes = {{{1, 1}, {2, 1}, {2, 2}}};         // triangle of 0.5 m^2
  EXPECT_DOUBLE_EQ(p.area(), 11.5);
  EXPECT_TRUE(p.contains({3.5, 2.5}));
  EXPECT_FALSE(p.contains({1.8, 1.2}));  // inside the hole
  EXPECT_FALSE(p.contains({5, 1}));
  EXPECT_EQ(p.problem(), "");
  // Clockwise orientation gives the same area.
  Polygon cw;
  cw.outer = {{0, 0}, {0, 3}, {4, 3}, {4, 0}};
  EXPECT_DOUBLE_EQ(cw.area(), 12.0);
}

TEST(Polygon, Problems) {
  Polygon bow;
  bow.outer = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  EXPECT_THAT(bow.problem(), ::testing::HasSubstr("self-intersecting"));
  Polygon flat;
  flat.outer = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_THAT(flat.problem(), ::testing::HasSubstr("zero area"));
  Polygon nan;
  nan.outer = {{0, 0}, {1, 0}, {std::nan(""), 1}};
  EXPECT_THAT(nan.problem(), ::testing::HasSubstr("not finite"));
}

TEST(PointCloud, SelectCopiesOnlyTheSelection) {
  PointCloud c;
  c.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  c.colors = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  c.add_field("s").values = {10, 11, 12, 13};
  const std::vector<std::size_t> idx = {3, 1};
  const PointCloud s = c.select(idx);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.positions[0], Eigen::Vector3d(3, 3, 3));
  EXPECT_EQ(s.colors[1], (Rgb8{1, 1, 1}));
  EXPECT_EQ(s.field("s")->values, (std::vector<double>{13, 11}));
  EXPECT_FALSE(s.has_normals());
  const Bounds3 b = c.bounds();
  EXPECT_EQ(b.min, Eigen::Vector3d::Zero());
  EXPECT_EQ(b.max, Eigen::Vector3d::Constant(3));
  c.normals.resize(2);
  EXPECT_THROW(c.check(), Error);
}

}  // namespace
}  // namespace pitlab

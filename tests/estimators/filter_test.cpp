// The statistical outlier filter and clipping on a cloud whose outliers are known by
// construction: a noisy plane sampled at random plus planted blunders (a mismatched pair's
// two points 57 m below it, as a sparse reconstruction makes them, and isolated far points).
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/estimators/filter.hpp"

namespace pitlab::estimators {
namespace {

TEST(OutlierFilter, RemovesThePlantedBlundersAndAlmostNoSurface) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  PointCloud c;
  const std::size_t surface = 20000;
  for (std::size_t i = 0; i < surface; ++i) c.positions.push_back(test::draws(u, u, noise, rng));
  const std::vector<Eigen::Vector3d> blunders{{5, 5, -57}, {5.02, 5.01, -57.01}, {12, 3, 9}, {30, 30, 0}, {-8, 10, 2}};
  for (const auto& b : blunders) c.positions.push_back(b);
  const OutlierResult r = statistical_outliers(c, {8, 3.0});
  for (std::size_t b = 0; b < blunders.size(); ++b)
    EXPECT_FALSE(std::binary_search(r.kept.begin(), r.kept.end(), surface + b)) << "blunder " << b << " kept";
  // Surface points removed: the sparsest corners of a random sample; under 1 % of it.
  EXPECT_LT(r.removed - blunders.size(), surface / 100);
  EXPECT_TRUE(std::is_sorted(r.kept.begin(), r.kept.end()));
  EXPECT_EQ(r.kept.size() + r.removed, c.size());
  // Mean distance to the 8 nearest of a Poisson process of density rho = 50 / m^2: the j-th
  // neighbour lies on average at Gamma(j + 1/2) / (Gamma(j) sqrt(pi rho)), whose mean over j = 1..8
  // is 1.972 / 12.53 = 0.157 m; the five blunders add about 132 m / 20005 = 0.007 m. The plane's
  // border (neighbours only on one side) adds a little; 0.01 m covers it.
  EXPECT_NEAR(r.mean_m, 0.164, 0.01);
}

TEST(OutlierFilter, SmallCloudsAndBadInput) {
  PointCloud c;
  c.positions = {{0, 0, 0}, {1, 0, 0}, {100, 0, 0}};
  EXPECT_EQ(statistical_outliers(c, {8, 3.0}).kept.size(), 3u);  // no statistics for 3 points
  PITLAB_EXPECT_INPUT_ERROR(statistical_outliers(c, {0, 3.0}), "neighbours");
  PITLAB_EXPECT_INPUT_ERROR(statistical_outliers(c, {8, -1.0}), "n_sigma");
  c.positions[1].x() = std::nan("");
  PITLAB_EXPECT_INPUT_ERROR(statistical_outliers(c, {2, 3.0}), "point 1", "non-finite");
}

TEST(Clip, KeepsThePointsInsideThePolygon) {
  PointCloud c;
  c.frame = Frame::enu({47.5, 19.0, 100.0});
  c.positions = {{0.5, 0.5, 0}, {1.5, 0.5, 0}, {0.2, 0.9, 5}, {-0.1, 0.5, 0}};
  const Polygon square{c.frame, {{0, 0}, {1, 0}, {1, 1}, {0, 1}}, {}};
  EXPECT_EQ(inside(c, square), (std::vector<std::size_t>{0, 2}));
  const Polygon elsewhere{Frame::utm(34, true), {{0, 0}, {1, 0}, {1, 1}, {0, 1}}, {}};
  PITLAB_EXPECT_INPUT_ERROR(inside(c, elsewhere), "UTM");
}

}  // namespace
}  // namespace pitlab::estimators

namespace pitlab::estimators {
namespace {

// Thresholds on a cloud's own values (pitlab filter --keep): five sparse points with their track
// lengths and reprojection errors, one a blunder 100 m below; the survivors counted by hand.
TEST(FieldConditions, KeepThePointsThatSatisfyEveryCondition) {
  PointCloud c;
  for (int i = 0; i < 5; ++i) c.positions.emplace_back(i, 0, i == 3 ? -100.0 : 1.0);
  c.add_field("track_length").values = {2, 3, 5, 7, 3};
  c.add_field("reprojection_error_px").values = {0.5, 2.5, 0.9, 0.4, std::nan("")};
  const auto keep = [&](std::vector<std::string> texts) {
    std::vector<FieldCondition> conditions;
    for (const auto& t : texts) conditions.push_back(parse_field_condition(t));
    return satisfying(c, conditions);
  };
  EXPECT_EQ(keep({"track_length>=3"}), (std::vector<std::size_t>{1, 2, 3, 4}));
  EXPECT_EQ(keep({"track_length >= 3", "reprojection_error_px < 2"}), (std::vector<std::size_t>{2, 3}));  // NaN fails "<"
  EXPECT_EQ(keep({"z>-50", "track_length>=3", "reprojection_error_px<2"}), (std::vector<std::size_t>{2}));
  EXPECT_EQ(keep({"track_length==3"}), (std::vector<std::size_t>{1, 4}));
  EXPECT_EQ(keep({"reprojection_error_px!=0.5"}), (std::vector<std::size_t>{1, 2, 3, 4}));
  EXPECT_EQ(keep({"x<=1"}), (std::vector<std::size_t>{0, 1}));
  EXPECT_THROW(keep({"views>2"}), InputError);
  EXPECT_THROW(parse_field_condition("track_length"), InputError);
  EXPECT_THROW(parse_field_condition("track_length>three"), InputError);
  EXPECT_THROW(parse_field_condition(">3"), InputError);
  EXPECT_THROW(parse_field_condition("z<1e999"), InputError);
  // A normal's component is a field only where the cloud has normals: a wall's point (nz 0) and
  // four level ones; nz > 0.26 keeps the surface sloping less than 75 degrees.
  EXPECT_THROW(keep({"nz>0.26"}), InputError);
  c.normals = {{0, 0, 1}, {0, 0, 1}, {1, 0, 0}, {0, 0, 1}, {0, 0.6f, 0.8f}};
  EXPECT_EQ(keep({"nz>0.26"}), (std::vector<std::size_t>{0, 1, 3, 4}));
  EXPECT_EQ(keep({"nx>0.5", "ny<0.1"}), (std::vector<std::size_t>{2}));
}

}  // namespace
}  // namespace pitlab::estimators

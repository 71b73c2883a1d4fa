// Dense matching's input checks (its accuracy is tested end to end on rendered images in
// tests/cli/study_test.cpp: RenderedQuickPoolStudyAgainstTheTruth).
#include <opencv2/imgcodecs.hpp>

#include "../core/test_util.hpp"
#include "pitlab/estimators/dense.hpp"

namespace pitlab::estimators {
namespace {

TEST(Dense, BadInputNamesTheProblem) {
  Camera cam;
  cam.width_px = 100, cam.height_px = 80, cam.fx_px = cam.fy_px = 100, cam.cx_px = 49.5, cam.cy_px = 39.5;
  Pose a, b;
  b.centre = {1, 0, 0};
  PITLAB_EXPECT_INPUT_ERROR(densify(cam, {{"a.jpg", "a", a}}, {}), "at least 2");
  PITLAB_EXPECT_INPUT_ERROR(densify(cam, {{"/nonexistent/a.jpg", "a", a}, {"/nonexistent/b.jpg", "b", b}}, {}), "/nonexistent/a.jpg",
                            "not found");
  DenseOptions o;
  o.block_size = 4;
  PITLAB_EXPECT_INPUT_ERROR(densify(cam, {{"a.jpg", "a", a}, {"b.jpg", "b", b}}, {}, o), "block_size");
  o = {};
  o.upsample = 8;
  EXPECT_THAT(o.problem(), ::testing::HasSubstr("upsample"));
  o = {};
  o.min_base_to_depth = 0.7;
  EXPECT_THAT(o.problem(), ::testing::HasSubstr("base_to_depth"));
  o = {};
  o.partners = 0;
  EXPECT_THAT(o.problem(), ::testing::HasSubstr("partners must be 1 to 4"));
  EXPECT_TRUE(DenseOptions{}.problem().empty());
}

TEST(Dense, NoPairWithoutSharedSparsePoints) {
  // Two images that exist but share no sparse point: no pair, an error saying why.
  test::TempDir dir;
  for (const char* n : {"a.png", "b.png"}) test::write_file(dir / n, "not read before pairing");
  Camera cam;
  cam.width_px = 100, cam.height_px = 80, cam.fx_px = cam.fy_px = 100, cam.cx_px = 49.5, cam.cy_px = 39.5;
  Pose a, b;
  b.centre = {1, 0, 0};
  PITLAB_EXPECT_INPUT_ERROR(densify(cam, {{dir / "a.png", "a", a}, {dir / "b.png", "b", b}}, {}), "no image has a neighbour");
}

TEST(Dense, TexturelessImagesGiveEmptyDepthMapsAndAnError) {
  // Two nadir views 1 m apart at 10 m over ground that 30 sparse points mark, but uniform grey
  // images (a scene with no texture to match): SGM matches nothing, and densify says so.
  test::TempDir dir;
  Camera cam;
  cam.width_px = 160, cam.height_px = 120, cam.fx_px = cam.fy_px = 150, cam.cx_px = 79.5, cam.cy_px = 59.5;
  const Pose a = Pose::look_at({0, 0, 10}, {0, 0, 0}, {0, 1, 0}), b = Pose::look_at({1, 0, 10}, {1, 0, 0}, {0, 1, 0});
  std::vector<Eigen::Vector3d> sparse;
  for (int k = 0; k < 30; ++k) sparse.push_back({-2.0 + 0.15 * k, 0.1 * (k % 7) - 0.3, 0.0});
  for (const char* n : {"a.png", "b.png"}) cv::imwrite((dir / n).string(), cv::Mat(120, 160, CV_8UC3, cv::Scalar(128, 128, 128)));
  PITLAB_EXPECT_INPUT_ERROR(densify(cam, {{dir / "a.png", "a", a}, {dir / "b.png", "b", b}}, sparse), "every depth map is empty", "texture");
}

TEST(Dense, CoverageCountsHolesAndTheirRegions) {
  // Points every 5 cm over [0, 10]^2 but for two gaps: [2, 3) x [2, 3) (100 cells of 10 cm) and
  // [6, 6.3) x [6, 6.2) (6 cells); the area is the square itself: 10,000 cells.
  PointCloud c;
  for (int j = 0; j < 200; ++j)
    for (int i = 0; i < 200; ++i) {
      const double x = (i + 0.5) * 0.05, y = (j + 0.5) * 0.05;
      if ((x >= 2 && x < 3 && y >= 2 && y < 3) || (x >= 6 && x < 6.3 && y >= 6 && y < 6.2)) continue;
      c.positions.push_back({x, y, 0.0});
    }
  Polygon area;
  area.outer = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  const Coverage cov = coverage_of(c, area, 0.1);
  EXPECT_EQ(cov.cells, 10000u);
  EXPECT_EQ(cov.covered, 10000u - 106u);
  EXPECT_NEAR(cov.fraction, 0.9894, 1e-12);
  EXPECT_EQ(cov.hole_regions, 2u);
  EXPECT_NEAR(cov.largest_hole_m2, 1.0, 1e-9);
  EXPECT_EQ(cov.counts.at(25, 100 - 1 - 25), 0.0);  // row 0 is the north edge: y = 2.55 is row 74
  EXPECT_EQ(cov.counts.at(5, 5), 4.0);               // four points per covered cell
  // Cells outside a triangle are not counted.
  area.outer = {{0, 0}, {10, 0}, {0, 10}};
  EXPECT_NEAR(static_cast<double>(coverage_of(c, area, 0.1).cells), 5000.0, 100.0);
  PITLAB_EXPECT_INPUT_ERROR(coverage_of(c, area, 0.0), "cell size");
}

}  // namespace
}  // namespace pitlab::estimators

// Dense matching's input checks (its accuracy is tested end to end on rendered images in
// tests/cli/study_test.cpp: RenderedQuickPoolStudyAgainstTheTruth).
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

}  // namespace
}  // namespace pitlab::estimators

// Export of a reconstruction in COLMAP's text format, read back by core/colmap_io: poses, camera
// (with the half-pixel convention shift undone) and tracks must survive exactly (to the printed
// precision: 12 significant digits for poses). And, when Debian's colmap is installed, COLMAP
// itself must parse the model (model_converter to its binary format).
#include <cstdlib>
#include <random>

#include "../core/test_util.hpp"
#include "pitlab/core/colmap_io.hpp"
#include "pitlab/estimators/model_io.hpp"

namespace pitlab::estimators {
namespace {

Reconstruction small_model() {
  Reconstruction r;
  Camera c;
  c.width_px = 640, c.height_px = 480, c.fx_px = 800, c.fy_px = 801, c.cx_px = 319.5, c.cy_px = 239.5;
  c.distortion.k1 = -0.05, c.distortion.k2 = 0.01, c.distortion.p1 = 1e-4, c.distortion.p2 = -2e-4;
  r.camera = c;
  Component comp;
  SfmResult& m = comp.model;
  m.camera = c;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int i = 0; i < 4; ++i) {
    r.images.push_back({"img" + std::to_string(i) + ".jpg", "img" + std::to_string(i) + ".jpg", std::nullopt});
    Pose p;
    p.world_from_cam = Eigen::AngleAxisd(3.0 + 0.01 * i, Eigen::Vector3d(0.1, 1, 0.2).normalized()).toRotationMatrix();
    p.centre = {i * 5.0, 1.0, 40.0};
    m.poses.push_back(p);
    comp.images.push_back(i);
  }
  for (int k = 0; k < 30; ++k) {
    m.points.emplace_back(u(rng), u(rng), u(rng) * 0.2);
    for (int i = 0; i < 4; ++i)
      if ((k + i) % 3 != 0) m.observations.push_back({i, k, Eigen::Vector2d(100 + k, 50 + 7 * i)});
  }
  r.components.push_back(comp);
  return r;
}

TEST(ColmapExport, RoundTripsPosesCameraAndTracks) {
  test::TempDir dir;
  const Reconstruction r = small_model();
  const SfmResult& m = r.components.front().model;
  PointCloud cloud;
  cloud.positions = m.points;
  cloud.colors.assign(m.points.size(), Rgb8{10, 20, 30});
  cloud.add_field("reprojection_error_px").values.assign(m.points.size(), 0.25);
  write_colmap_text(dir / "colmap", r, r.components.front(), &cloud);
  const ColmapModel back = read_colmap_text(dir / "colmap");
  ASSERT_EQ(back.cameras.size(), 1u);
  const Camera& c = back.cameras.at(1);
  EXPECT_DOUBLE_EQ(c.cx_px, 319.5);
  EXPECT_DOUBLE_EQ(c.fy_px, 801);
  EXPECT_DOUBLE_EQ(c.distortion.k1, -0.05);
  EXPECT_DOUBLE_EQ(c.distortion.p2, -2e-4);
  ASSERT_EQ(back.images.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(back.images[i].name, r.images[i].name);
    EXPECT_LT((back.images[i].pose.centre - m.poses[i]->centre).norm(), 1e-9);
    EXPECT_LT((back.images[i].pose.world_from_cam - m.poses[i]->world_from_cam).norm(), 1e-9);
    EXPECT_EQ(back.images[i].points2d, m.image_observations()[i]);
    EXPECT_EQ(back.images[i].triangulated, back.images[i].points2d);
  }
  ASSERT_EQ(back.points.size(), m.points.size());
  const auto lengths = m.track_lengths();
  for (std::size_t p = 0; p < m.points.size(); ++p) {
    EXPECT_EQ(back.points[p].track_length, lengths[p]);
    EXPECT_LT((back.points[p].position - m.points[p]).norm(), 1e-5);  // printed to micrometres
  }
  // Debian's colmap (scripts/install-deps --peers) parses it.
  if (std::system("colmap help >/dev/null 2>&1") == 0) {
    std::filesystem::create_directories(dir / "bin");
    const std::string cmd = "colmap model_converter --input_path " + (dir / "colmap").string() + " --output_path " + (dir / "bin").string() +
                            " --output_type BIN >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    EXPECT_TRUE(std::filesystem::exists(dir / "bin/images.bin"));
  }
}

TEST(ColmapImport, MalformedLinesAndModelsAreNamed) {
  test::TempDir dir;
  test::write_file(dir / "cameras.txt", "# c\n1 FISHEYE 640 480 1 2 3\n");
  test::write_file(dir / "images.txt", "");
  try {
    read_colmap_text(dir.path());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("cameras.txt:2"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("FISHEYE"));
  }
  test::write_file(dir / "cameras.txt", "1 PINHOLE 640 480 800 800 320 240\n");
  test::write_file(dir / "images.txt", "1 1 0 0 0 0 0 x 1 a.jpg\n\n");
  EXPECT_THROW(read_colmap_text(dir.path()), InputError);
  test::write_file(dir / "images.txt", "1 1 0 0 0 0 0 0 2 a.jpg\n\n");
  EXPECT_THROW(read_colmap_text(dir.path()), InputError);  // camera 2 missing
}

// A model whose parts do not fit together is refused at the line that breaks it (issue 28): a
// quaternion that is no rotation, a 2D point naming a 3D point points3D.txt lacks, a track naming
// an image or a 2D point that does not exist, ids given twice.
TEST(ColmapImport, InconsistentModelsAreRefused) {
  test::TempDir dir;
  test::write_file(dir / "cameras.txt", "1 PINHOLE 640 480 800 800 320 240\n");
  const std::string img1 = "1 1 0 0 0 0 0 0 1 a.jpg\n10 20 7 30 40 -1\n";
  const std::string img2 = "2 0.7071068 0 0.7071068 0 1 0 0 1 b.jpg\n11 21 7\n";
  test::write_file(dir / "images.txt", img1 + img2);
  test::write_file(dir / "points3D.txt", "7 1 2 3 255 0 0 0.5 1 0 2 0\n");
  const ColmapModel ok = read_colmap_text(dir.path());  // the consistent model reads
  ASSERT_EQ(ok.points.size(), 1u);
  EXPECT_EQ(ok.points[0].track_length, 2);
  auto refused = [&](const std::string& images, const std::string& points, std::vector<std::string> parts) {
    test::write_file(dir / "images.txt", images);
    test::write_file(dir / "points3D.txt", points);
    try {
      read_colmap_text(dir.path());
      ADD_FAILURE() << "accepted: " << parts.front();
    } catch (const InputError& e) {
      for (const auto& p : parts) EXPECT_THAT(e.what(), ::testing::HasSubstr(p));
    }
  };
  const std::string pts = "7 1 2 3 255 0 0 0.5 1 0 2 0\n";
  refused("1 0 0 0 0 0 0 0 1 a.jpg\n10 20 7\n" + img2, pts, {"images.txt:1", "norm 0, not 1"});
  refused("1 2 0 0 0 0 0 0 1 a.jpg\n10 20 7\n" + img2, pts, {"images.txt:1", "norm 2"});
  refused(img1 + "2 1 0 0 0 1 0 0 1 b.jpg\n11 21 8\n", pts, {"images.txt:4", "3D point 8, which points3D.txt lacks"});
  refused(img1 + img2, "7 1 2 3 255 0 0 0.5 1 0 3 0\n", {"points3D.txt:1", "image 3, which images.txt lacks"});
  refused(img1 + img2, "7 1 2 3 255 0 0 0.5 1 0 2 5\n", {"points3D.txt:1", "2D point 5 of image 2, which has 1"});
  refused(img1 + img2, pts + pts, {"points3D.txt:2", "duplicate point id 7"});
  refused(img1 + img1, pts, {"images.txt:3", "duplicate image id 1 (first on line 1)"});
  test::write_file(dir / "cameras.txt", "1 PINHOLE 640 480 800 800 320 240\n1 PINHOLE 640 480 800 800 320 240\n");
  refused(img1 + img2, pts, {"cameras.txt:2", "duplicate camera id 1"});
}

}  // namespace
}  // namespace pitlab::estimators

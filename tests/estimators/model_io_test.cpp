// Export of a reconstruction in COLMAP's text format, read back by core/colmap_io: poses, camera
// (with the half-pixel convention shift undone) and tracks must survive exactly (to the printed
// precision: 12 significant digits for poses). And, when Debian's colmap is installed, COLMAP
// itself must parse the model (model_converter to its binary format).
#include <cstdlib>
#include <random>

#include "../core/test_util.hpp"
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pitlab/core/bundler_io.hpp"
#include "pitlab/core/colmap_io.hpp"
#include "pitlab/core/opensfm_io.hpp"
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
    m.points.push_back(test::draws(u, u, u, rng).cwiseProduct(Eigen::Vector3d(1.0, 1.0, 0.2)));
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


// Bundler's bundle.out written here from the format's own definitions (the Bundler manual: a
// camera is P = R X + t looking down -z with y up; a point's image position is f (1 + k1 |p|^2 +
// k2 |p|^4) p with p = -P / P_z, from the image's centre, y up), not by pitlab's code, for three
// cameras whose pitlab poses are known, and a fourth not reconstructed (all zeros). Imported,
// the poses must be the known ones and pitlab's camera model must reproduce every image position
// (to 1e-6 px: the file is printed to 12 digits).
TEST(BundlerImport, PosesAndImagePositionsFollowBundlersConventions) {
  test::TempDir dir;
  const int w = 640, h = 480;
  const double f = 812.5, k1 = -0.08, k2 = 0.012;
  std::vector<Pose> truth;
  for (int i = 0; i < 3; ++i) {
    Pose p;  // cameras 40 m up looking down, turned a little
    p.world_from_cam = Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                       Eigen::AngleAxisd(3.1, Eigen::Vector3d(1, 0.05 * i, 0).normalized()).toRotationMatrix();
    p.centre = {i * 6.0, 1.0 - i, 40.0};
    truth.push_back(p);
  }
  std::vector<Eigen::Vector3d> points;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-8, 8);
  for (int k = 0; k < 25; ++k) points.push_back(test::draws(u, u, u, rng).cwiseProduct(Eigen::Vector3d(1.0, 1.0, 0.3)) + Eigen::Vector3d(6, 0, 0));
  std::string bundle = fmt::format("# Bundle file v0.3\n{} {}\n", 4, points.size());
  std::vector<Eigen::Matrix3d> Rb;
  std::vector<Eigen::Vector3d> tb;
  for (const Pose& p : truth) {
    // Bundler's axes: x right, y up, z backwards (pitlab's y and z negated).
    const Eigen::Matrix3d R = Eigen::Vector3d(1, -1, -1).asDiagonal() * p.world_from_cam.transpose();
    const Eigen::Vector3d t = -R * p.centre;
    Rb.push_back(R), tb.push_back(t);
    bundle += fmt::format("{:.12g} {:.12g} {:.12g}\n", f, k1, k2);
    for (int r = 0; r < 3; ++r) bundle += fmt::format("{:.12g} {:.12g} {:.12g}\n", R(r, 0), R(r, 1), R(r, 2));
    bundle += fmt::format("{:.12g} {:.12g} {:.12g}\n", t.x(), t.y(), t.z());
  }
  bundle += "0 0 0\n0 0 0\n0 0 0\n0 0 0\n0 0 0\n";  // camera 3: not reconstructed
  std::size_t views = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    std::string list;
    int n = 0;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d P = Rb[static_cast<std::size_t>(i)] * points[k] + tb[static_cast<std::size_t>(i)];
      const Eigen::Vector2d q = -P.head<2>() / P.z();
      const double r2 = q.squaredNorm();
      const Eigen::Vector2d xy = f * (1 + k1 * r2 + k2 * r2 * r2) * q;
      if (std::abs(xy.x()) > 0.5 * w - 1 || std::abs(xy.y()) > 0.5 * h - 1) continue;
      list += fmt::format(" {} {} {:.12g} {:.12g}", i, 100 + k, xy.x(), xy.y());
      ++n;
    }
    views += static_cast<std::size_t>(n);
    bundle += fmt::format("{:.12g} {:.12g} {:.12g}\n10 20 30\n{}{}\n", points[k].x(), points[k].y(), points[k].z(), n, list);
  }
  ASSERT_GT(views, 40u);
  test::write_file(dir / "bundle.out", bundle);
  test::write_file(dir / "list.txt", "images/a.jpg 0 812.5\n./images/b.jpg\nc.jpg\nd.jpg\n");
  std::vector<ImageInput> images;
  for (const char* name : {"a.jpg", "b.jpg", "c.jpg", "d.jpg"}) {
    cv::imwrite((dir / name).string(), cv::Mat(h, w, CV_8UC1, cv::Scalar(128)));
    images.push_back({dir / name, name, std::nullopt});
  }
  const Reconstruction rec = reconstruction_from_bundler(dir / "bundle.out", dir / "list.txt", images, Frame{});
  const SfmResult& m = rec.components.front().model;
  ASSERT_EQ(m.registered(), 3u);
  ASSERT_EQ(rec.unregistered, std::vector<int>{3});
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT((m.poses[i]->centre - truth[i].centre).norm(), 1e-9);
    EXPECT_LT((m.poses[i]->world_from_cam - truth[i].world_from_cam).norm(), 1e-9);
  }
  EXPECT_EQ(m.observations.size(), views);
  EXPECT_LT(m.reprojection_rmse_px, 1e-6);
  EXPECT_DOUBLE_EQ(m.camera.cx_px, 319.5);  // the geometric centre of 640 pixels 0..639
  EXPECT_DOUBLE_EQ(m.camera.distortion.k1, k1);

  // What is refused, named by file and line.
  auto refused = [&](const std::string& text, const std::string& list, std::vector<std::string> parts) {
    test::write_file(dir / "x.out", text);
    test::write_file(dir / "x.txt", list);
    try {
      read_bundler(dir / "x.out", dir / "x.txt");
      ADD_FAILURE() << "accepted: " << parts.front();
    } catch (const InputError& e) {
      for (const auto& p : parts) EXPECT_THAT(e.what(), ::testing::HasSubstr(p));
    }
  };
  const std::string cam = "800 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 0\n";
  refused("# Bundle file v0.2\n1 0\n" + cam, "a.jpg\n", {"x.out:1", "v0.3"});
  refused("# Bundle file v0.3\n1 1\n" + cam, "a.jpg\n", {"x.out", "says 1 points, the file holds 0"});
  refused("# Bundle file v0.3\n1 0\n800 0 0\n1 0 0\n0 1 0\n0 0 2\n0 0 0\n", "a.jpg\n", {"x.out:3", "rotation is not one"});
  refused("# Bundle file v0.3\n1 1\n" + cam + "1 2 3\n1 2 3\n1 1 0 5 6\n", "a.jpg\n", {"x.out:10", "view camera 1"});
  refused("# Bundle file v0.3\n1 1\n" + cam + "1 2 nan\n", "a.jpg\n", {"x.out:8", "'nan' is not a finite number"});
  refused("# Bundle file v0.3\n1 0\n" + cam, "a.jpg\nb.jpg\n", {"x.txt", "2 images listed, 1 cameras"});
  refused("# Bundle file v0.3\n2 0\n" + cam + cam, "a.jpg\nsub/a.jpg\n", {"x.txt:2", "'a.jpg' is listed twice"});
  refused("# Bundle file v0.3\n2 1\n" + cam + "0 0 0\n0 0 0\n0 0 0\n0 0 0\n0 0 0\n1 2 3\n1 2 3\n1 1 0 5 6\n", "a.jpg\nb.jpg\n",
          {"x.out:15", "camera 1, which was not reconstructed"});
  refused("# Bundle file v0.3\n1 0\n" + cam + "7\n", "a.jpg\n", {"x.out:8", "more numbers"});
  // Two focal lengths: pitlab models one camera.
  std::string two = bundle;
  two.replace(two.find(fmt::format("{:.12g} {:.12g}", f, k1), 40), 5, "820.5");
  test::write_file(dir / "two.out", two);
  EXPECT_THROW(reconstruction_from_bundler(dir / "two.out", dir / "list.txt", images, Frame{}), InputError);
}


// OpenSfM's reconstruction.json and tracks.csv written here from OpenSfM's documented definitions
// (opensfm.org "Geometric models": x_cam = R X + t with R from the axis-angle `rotation`; the
// brown camera's normalised projection focal_x (x_d) + c_x with OpenCV's radial and tangential
// terms; normalised image coordinates n = (u + 0.5 - w / 2) / max(w, h)), for three shots whose
// pitlab poses are known: imported, the poses are the known ones and pitlab's camera reproduces
// every tracked position (1e-6 px). A track of a point or shot the reconstruction lacks is dropped.
TEST(OpenSfmImport, PosesCameraAndTracksFollowOpenSfmsConventions) {
  test::TempDir dir;
  const int w = 640, h = 480;
  const double size = 640, fx = 0.9, fy = 0.901, c_x = 0.004, c_y = -0.003, k1 = -0.06, k2 = 0.01, k3 = 0.001, p1 = 2e-4, p2 = -1e-4;
  std::vector<Pose> truth;
  nlohmann::json shots = nlohmann::json::object();
  for (int i = 0; i < 3; ++i) {
    Pose p;
    p.world_from_cam = Eigen::AngleAxisd(0.2 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                       Eigen::AngleAxisd(3.0, Eigen::Vector3d(1, 0.1 * i, 0).normalized()).toRotationMatrix();
    p.centre = {i * 7.0, 2.0 - i, 50.0};
    truth.push_back(p);
    const Eigen::Matrix3d R = p.world_from_cam.transpose();
    const Eigen::AngleAxisd aa(R);
    const Eigen::Vector3d r = aa.angle() * aa.axis(), t = -R * p.centre;
    shots[fmt::format("s{}.jpg", i)] = {{"camera", "v2 dji fc6310s"}, {"rotation", {r.x(), r.y(), r.z()}}, {"translation", {t.x(), t.y(), t.z()}}};
  }
  nlohmann::json points = nlohmann::json::object();
  std::string tracks = "OPENSFM_TRACKS_VERSION_v2\n";
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-10, 10);
  std::size_t kept = 0;
  for (int k = 0; k < 30; ++k) {
    const Eigen::Vector3d X = test::draws(u, u, u, rng).cwiseProduct(Eigen::Vector3d(1.0, 1.0, 0.2)) + Eigen::Vector3d(7, 0, 0);
    points[std::to_string(100 + k)] = {{"coordinates", {X.x(), X.y(), X.z()}}, {"color", {200, 100, 50}}};
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d xc = truth[static_cast<std::size_t>(i)].world_from_cam.transpose() * (X - truth[static_cast<std::size_t>(i)].centre);
      const double x = xc.x() / xc.z(), y = xc.y() / xc.z(), r2 = x * x + y * y, radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
      const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
      const double nx = fx * xd + c_x, ny = fy * yd + c_y;
      if (std::abs(nx) > 0.45 || std::abs(ny) > 0.33) continue;
      tracks += fmt::format("s{}.jpg\t{}\t{}\t{:.15g}\t{:.15g}\t0.004\t200\t100\t50\t-1\t-1\n", i, 100 + k, k, nx, ny);
      ++kept;
    }
  }
  tracks += "s9.jpg\t100\t0\t0.1\t0.1\t0.004\t1\t2\t3\t-1\t-1\n";  // a shot the reconstruction lacks
  tracks += "s0.jpg\t999\t0\t0.1\t0.1\t0.004\t1\t2\t3\t-1\t-1\n";  // a point it lacks
  ASSERT_GT(kept, 40u);
  const nlohmann::json doc = nlohmann::json::array(
      {{{"cameras", {{"v2 dji fc6310s", {{"projection_type", "brown"}, {"width", w}, {"height", h}, {"focal_x", fx}, {"focal_y", fy}, {"c_x", c_x},
                                          {"c_y", c_y}, {"k1", k1}, {"k2", k2}, {"k3", k3}, {"p1", p1}, {"p2", p2}}}}},
        {"shots", shots}, {"points", points}, {"reference_lla", {{"latitude", 47.5}, {"longitude", 19.04}, {"altitude", 110.0}}}},
       {{"cameras", nlohmann::json::object()}, {"shots", nlohmann::json::object()}}});
  test::write_file(dir / "reconstruction.json", doc.dump());
  test::write_file(dir / "tracks.csv", tracks);
  std::vector<ImageInput> images;
  for (const char* name : {"s0.jpg", "s1.jpg", "s2.jpg"}) {
    cv::imwrite((dir / name).string(), cv::Mat(h, w, CV_8UC1, cv::Scalar(128)));
    images.push_back({dir / name, name, std::nullopt});
  }
  OpenSfmModel m;
  const Reconstruction rec = reconstruction_from_opensfm(dir / "reconstruction.json", dir / "tracks.csv", images, Frame{}, &m);
  EXPECT_EQ(m.reconstructions, 2u);
  ASSERT_TRUE(m.reference.has_value());
  EXPECT_DOUBLE_EQ(m.reference->lat_deg, 47.5);
  const SfmResult& model = rec.components.front().model;
  ASSERT_EQ(model.registered(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT((model.poses[i]->centre - truth[i].centre).norm(), 1e-9);
    EXPECT_LT((model.poses[i]->world_from_cam - truth[i].world_from_cam).norm(), 1e-9);
  }
  EXPECT_EQ(model.observations.size(), kept);
  EXPECT_LT(model.reprojection_rmse_px, 1e-6);
  EXPECT_NEAR(model.camera.cx_px, c_x * size + 319.5, 1e-12);
  EXPECT_NEAR(model.camera.fy_px, fy * size, 1e-12);

  auto refused = [&](const nlohmann::json& j, std::vector<std::string> parts) {
    test::write_file(dir / "x.json", j.dump());
    try {
      read_opensfm(dir / "x.json");
      ADD_FAILURE() << "accepted: " << parts.front();
    } catch (const InputError& e) {
      for (const auto& p : parts) EXPECT_THAT(e.what(), ::testing::HasSubstr(p));
    }
  };
  const nlohmann::json cam = {{"c", {{"projection_type", "perspective"}, {"width", 640}, {"height", 480}, {"focal", 0.9}}}};
  const nlohmann::json shot = {{"camera", "c"}, {"rotation", {0, 0, 0}}, {"translation", {0, 0, 0}}};
  refused(nlohmann::json::object(), {"x.json", "list of reconstructions"});
  refused(nlohmann::json::array({{{"cameras", {{"c", {{"projection_type", "fisheye"}, {"width", 640}, {"height", 480}, {"focal", 0.9}}}}}, {"shots", nlohmann::json::object()}}}),
          {"[0].cameras.c.projection_type", "fisheye"});
  refused(nlohmann::json::array({{{"cameras", cam}, {"shots", {{"a.jpg", {{"camera", "d"}, {"rotation", {0, 0, 0}}, {"translation", {0, 0, 0}}}}}}}}),
          {"[0].shots.a.jpg.camera", "'d' is not among the cameras"});
  refused(nlohmann::json::array({{{"cameras", cam}, {"shots", {{"a.jpg", {{"camera", "c"}, {"rotation", {0, 0}}, {"translation", {0, 0, 0}}}}}}}}),
          {"[0].shots.a.jpg.rotation", "3 numbers"});
  refused(nlohmann::json::array({{{"cameras", {{"c", {{"width", 640}, {"height", 480}}}}}, {"shots", nlohmann::json::object()}}}), {"[0].cameras.c.focal", "missing"});
  refused(nlohmann::json::array({{{"cameras", cam}, {"shots", {{"a.jpg", shot}}}, {"points", {{"1", {{"coordinates", {1, 2, "x"}}}}}}}}),
          {"[0].points.1.coordinates", "finite"});
  test::write_file(dir / "bad_tracks.csv", "s0.jpg 100 0 0.1 0.1\n");
  EXPECT_THROW(read_opensfm(dir / "reconstruction.json", dir / "bad_tracks.csv"), InputError);
}

}  // namespace
}  // namespace pitlab::estimators

// `pitlab study` on the rendered quick pool study (scenes/studies/pool_quick.yaml), apart from the
// ray-cast studies: it shares the renders of flights/pool_quick.yaml with the reconstruction
// tests (tests/estimators/reconstruction_render_test.cpp) through the test cache, and runs one at a
// time with them (ctest RESOURCE_LOCK pool_quick_cache), so the flight is rendered once per build.
#include <algorithm>
#include <sstream>
#include <map>
#include <Eigen/Geometry>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../core/test_util.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/raster_io.hpp"
#include "run_pitlab.hpp"

namespace pitlab {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;
using test::pitlab;
using test::read_json_file;
using test::Result;
using test::TempDir;
using ::testing::HasSubstr;

const fs::path kSource = PITLAB_SOURCE_DIR;

// Copies the render cache's files that `to` lacks (the cache is content-addressed: a file of the
// same name is the same render).
void share_renders(const fs::path& from, const fs::path& to) {
  if (!fs::is_directory(from)) return;
  fs::create_directories(to);
  for (const auto& e : fs::directory_iterator(from))
    if (e.is_regular_file() && !fs::exists(to / e.path().filename())) fs::copy_file(e.path(), to / e.path().filename());
}

// The rendered chain end to end on the quick pool flight (21 POV-Ray images at 8.2 cm GSD, SfM
// with RTK priors, GCP-constrained BA, dense matching, TIN, volume): the check points recomputed
// here from the estimated and true target files; the dense points on the pool floor against the
// floor's closed form (1.2 m deep at x = -12.5 m to 2.0 m at x = +12.5 m, a plane: z = -1.6 -
// 0.032 x); the volume against 500 m^3. Tolerances: the measured values with about 1.5x margin
// (docs/studies.md): check RMSE_V 0.14 GSD (bound 0.5), floor RMS 0.83 GSD (issue 6's bound: 1 GSD),
// interior floor cells covered 99 % (bound 95 %), dense points 0.60 GSD RMS from the scene mesh
// after a similarity fit (bound 1 GSD), 94 % of the extent's 10 cm cells (bound 90 %), volume
// -2.0 % (bound 3 %: holes along the walls at this GSD, which the TIN leaves unfilled).
TEST(Study, RenderedQuickPoolStudyAgainstTheTruth) {
  TempDir dir;
  const fs::path out = dir / "pq";
  const fs::path shared = fs::path(PITLAB_TEST_CACHE) / "pool_quick/flight/cache/render";
  share_renders(shared, out / "flight/cache/render");
  const Result r = pitlab(dir, "--log-level warn study " + (kSource / "scenes/studies/pool_quick.yaml").string() + " -o " + out.string());
  share_renders(out / "flight/cache/render", shared);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json rep = read_json_file(out / "report/report.json");
  const double gsd = rep["gsd_m"].get<double>();

  const GcpSet truth = read_gcp_csv(out / "flight/truth/targets.csv");
  const GcpSet est = read_gcp_csv(out / "georef/targets_estimated.csv");
  double ss = 0.0;
  int n = 0;
  for (const auto& g : est.points)
    if (const Gcp* t = truth.find(g.id); t && t->role == GcpRole::Check) ss += std::pow(g.position.z() - t->position.z(), 2), ++n;
  ASSERT_EQ(n, 3);  // scenes/pool.yaml: 3 check points
  const double rmse_v = std::sqrt(ss / n);
  EXPECT_NEAR(rep["check"]["rmse_v_m"].get<double>(), rmse_v, 1e-9);
  EXPECT_LT(rmse_v, 0.5 * gsd);
  EXPECT_LT(rep["reconstruction"]["reprojection_rmse_px"].get<double>(), 0.5);
  EXPECT_EQ(rep["reconstruction"]["registered_images"].get<int>(), 21);
  // GCP-BA's datum from its own covariance: 21 RTK camera heights at 5 cm join the 5 GCPs' (5 cm:
  // 2.2 cm alone); the images weighed at 1 px (the default), their a-posteriori sigma below 0.5 px.
  const json georef = read_json_file(out / "georef/georef.json");
  EXPECT_NEAR(georef["control_datum_sigma_m"][2].get<double>(), 0.05 / std::sqrt(5.0), 1e-12);
  EXPECT_LT(georef["datum_sigma_m"][2].get<double>(), 0.8 * georef["control_datum_sigma_m"][2].get<double>());
  EXPECT_GT(georef["datum_sigma_m"][2].get<double>(), 0.05 / std::sqrt(5.0 + 21.0) * 0.5);
  EXPECT_EQ(georef["datum"]["adjusted_with_image_sigma_px"].get<double>(), 1.0);
  EXPECT_LT(georef["datum"]["image_sigma_px"].get<double>(), 0.5);
  EXPECT_EQ(rep["georef"]["datum_sigma_m"], georef["datum_sigma_m"]);
  // The datum's truth: the block's error similarity from the true onto the adjusted camera centres,
  // fitted here by Eigen's Umeyama (not the report's pose code) and written about the datum's
  // centre; the report's numbers to 1e-6 m / 1e-3 arcsec / 1e-3 ppm (the two fits' rounding), and
  // the vertical error within 4 of its stated sigmas (one run: a loose, failing-when-wrong bound).
  {
    auto centres = [](const json& j) {
      std::map<std::string, Eigen::Vector3d> c;
      for (const auto& im : j["images"])
        if (im.contains("centre_m"))
          c[im["name"].get<std::string>()] = Eigen::Vector3d(im["centre_m"][0].get<double>(), im["centre_m"][1].get<double>(), im["centre_m"][2].get<double>());
      return c;
    };
    const auto adjusted = centres(read_json_file(out / "georef/model/reconstruction.json"));
    const auto truth_c = centres(read_json_file(out / "flight/truth/poses.json"));
    Eigen::Matrix3Xd from(3, 21), to(3, 21);
    Eigen::Index k = 0;
    for (const auto& [name, x] : truth_c)
      if (adjusted.count(name) && k < 21) from.col(k) = x, to.col(k++) = adjusted.at(name);
    ASSERT_EQ(k, 21);
    // (fitted adjusted -> true, as a check of the adjusted block would be, then inverted)
    const Eigen::Matrix4d m = Eigen::umeyama(to, from, true).inverse();
    const double s = std::cbrt(m.block<3, 3>(0, 0).determinant());
    const Eigen::AngleAxisd rot(m.block<3, 3>(0, 0) / s);
    const Eigen::Vector3d c(georef["datum"]["centre_m"][0].get<double>(), georef["datum"]["centre_m"][1].get<double>(),
                            georef["datum"]["centre_m"][2].get<double>());
    const Eigen::Vector3d t = m.block<3, 3>(0, 0) * c + m.block<3, 1>(0, 3) - c;
    const json& dt = rep["georef"]["datum_truth"];
    ASSERT_TRUE(dt.contains("error")) << rep["georef"].dump();
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(dt["error"]["translation_m"][i].get<double>(), t(i), 1e-6) << i;
      EXPECT_NEAR(dt["error"]["rotation_arcsec"][i].get<double>(), (rot.angle() * rot.axis())(i) * 206264.806, 1e-3) << i;
    }
    EXPECT_NEAR(dt["error"]["scale_ppm"].get<double>(), 1e6 * std::log(s), 1e-3);
    EXPECT_LT(std::abs(t.z()), 4.0 * georef["datum_sigma_m"][2].get<double>());
    EXPECT_NEAR(dt["error_sigmas"]["tz"].get<double>(), t.z() / georef["datum_sigma_m"][2].get<double>(), 1e-4);
  }

  const PointCloud dense = read_cloud(out / "dense/dense.ply");
  struct Floor {
    std::size_t n = 0;
    double rms_m = 0.0, covered = 0.0;
  };
  auto floor_of = [](const PointCloud& c) {
    Floor f;
    double ss = 0.0;
    std::vector<char> cell(240 * 115, 0);  // 10 cm cells of the floor 0.5 m inside the walls
    for (const auto& p : c.positions) {
      if (!(std::abs(p.x()) < 12.0 && std::abs(p.y()) < 5.75)) continue;
      ss += std::pow(p.z() - (-1.6 - 0.032 * p.x()), 2), ++f.n;
      cell[static_cast<std::size_t>((p.y() + 5.75) * 10) * 240 + static_cast<std::size_t>((p.x() + 12.0) * 10)] = 1;
    }
    f.rms_m = std::sqrt(ss / static_cast<double>(std::max<std::size_t>(f.n, 1)));
    f.covered = static_cast<double>(std::count(cell.begin(), cell.end(), 1)) / static_cast<double>(cell.size());
    return f;
  };
  const Floor floor = floor_of(dense);
  ASSERT_GT(floor.n, 10000u);
  EXPECT_LT(floor.rms_m, gsd);
  EXPECT_GT(floor.covered, 0.95);
  // Each image matched with its neighbours on both sides along the line (--partners 2, step 1 as in
  // scenes/studies/pool_quick.yaml): about twice the depth maps, every image still paired, the
  // floor as near its plane (the same bound) and at least as covered (to 0.2 %, a few cells). Run
  // from the study's folder: the model's image paths are relative to it, as in the study's stages.
  const std::string densify2 = "cd " + out.string() + " && " PITLAB_EXE " --log-level warn densify georef/model --step 1 --partners 2 -o " + (dir / "d2").string();
  ASSERT_EQ(std::system(densify2.c_str()), 0);
  const json d2 = read_json_file(dir / "d2/dense.json");
  EXPECT_EQ(d2["images_paired"].get<int>(), 21);
  EXPECT_GT(d2["pairs"].size(), 30u);
  const Floor floor2 = floor_of(read_cloud(dir / "d2/dense.ply"));
  EXPECT_LT(floor2.rms_m, gsd);
  EXPECT_GE(floor2.covered, floor.covered - 0.002);
  // One partner over an area 4 x the flown extent (at most a quarter of it can be covered): the run
  // succeeds and warns, naming the remedy.
  test::write_file(dir / "wide.csv", "x,y\n-35,-22.5\n35,-22.5\n35,22.5\n-35,22.5\n");
  const std::string wide = "cd " + out.string() + " && " PITLAB_EXE " densify georef/model --step 4 --area " + (dir / "wide.csv").string() +
                           " -o " + (dir / "d3").string() + " 2>" + (dir / "d3.err").string() + " >/dev/null";
  ASSERT_EQ(std::system(wide.c_str()), 0);
  EXPECT_THAT(test::read_file(dir / "d3.err"), HasSubstr("--partners 2"));
  EXPECT_EQ(rep["dense"]["points"].get<std::size_t>(), dense.size());
  // The report's own measure against the scene mesh after a similarity fit (issue 6: below 1 GSD).
  EXPECT_LT(rep["dense"]["surface_error"]["aligned"]["rmse_gsd"].get<double>(), 1.0);
  EXPECT_GT(rep["dense"]["coverage"]["fraction"].get<double>(), 0.9);

  // The orthomosaic shows every checkerboard target where the truth puts it: at 0.2 m from the
  // centre along the diagonals (the 1 m target's quadrants are 0.5 m), opposite quadrants alike
  // and neighbouring ones differing by more than 100 grey levels.
  const cv::Mat ortho = cv::imread((out / "ortho/ortho.tif").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(ortho.empty());
  const Raster dsm = read_geotiff(out / "dsm/dsm.tif");
  ASSERT_EQ(ortho.cols, dsm.width);
  auto grey = [&](const Eigen::Vector3d& p, double dx, double dy) {
    const Eigen::Vector2d cr = dsm.transform.col_row(Eigen::Vector2d(p.x() + dx, p.y() + dy));
    const cv::Vec3b c = ortho.at<cv::Vec3b>(static_cast<int>(cr.y()), static_cast<int>(cr.x()));
    return (c[0] + c[1] + c[2]) / 3.0;
  };
  for (const auto& t : truth.points) {
    const double diag = grey(t.position, 0.2, 0.2) + grey(t.position, -0.2, -0.2), anti = grey(t.position, 0.2, -0.2) + grey(t.position, -0.2, 0.2);
    EXPECT_GT(std::abs(diag - anti) / 2.0, 100.0) << t.id;
  }

  EXPECT_NEAR(rep["volume"]["truth_m3"].get<double>(), 500.0, 1e-9);
  EXPECT_LT(std::abs(rep["volume"]["error_pct"].get<double>()), 3.0);
  const std::string html = test::read_file(out / "report/report.html");
  for (const char* id : {"reconstruction", "targets", "dsm", "volume"}) EXPECT_THAT(html, HasSubstr(fmt::format("<section id=\"{}\">", id)));

  // The same flight with an imported model (method colmap): here pitlab's own model in COLMAP's
  // text format, so that the import and the stages after it can be checked without COLMAP
  // installed (the real COLMAP's model goes the same way: scripts/colmap-model,
  // scenes/studies/pool_quick_colmap.yaml), moved into an arbitrary frame S (scale 2, 30 degrees
  // about z, 100 m away) as another tool's free network would be. Its report must come out as the
  // first one did: the same images, the same reprojection error (recomputed from the imported
  // observations, in pixels whatever the frame), check points and dense cloud within the bounds above.
  const double s_scale = 2.0;
  const Eigen::Matrix3d s_rot = Eigen::AngleAxisd(30.0 * 3.14159265358979 / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d s_t(100.0, -50.0, 20.0);
  const fs::path model = dir / "model_in_s";
  fs::create_directories(model);
  fs::copy_file(out / "reconstruct/colmap/cameras.txt", model / "cameras.txt");
  {
    std::istringstream in(test::read_file(out / "reconstruct/colmap/images.txt"));
    std::string text, line;
    bool image_line = true;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') {
        text += line + "\n";
        continue;
      }
      if (image_line) {
        std::istringstream ls(line);
        int id, cam;
        double qw, qx, qy, qz, tx, ty, tz;
        std::string name;
        ls >> id >> qw >> qx >> qy >> qz >> tx >> ty >> tz >> cam >> name;
        // X_c = R X + t with X = S^-1(X'), scaled by s: R' = R R_s^T, t' = s t - R' t_s.
        const Eigen::Matrix3d r = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix() * s_rot.transpose();
        const Eigen::Vector3d t = s_scale * Eigen::Vector3d(tx, ty, tz) - r * s_t;
        const Eigen::Quaterniond q(r);
        text += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {} {}\n", id, q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z(), cam, name);
      } else {
        text += line + "\n";
      }
      image_line = !image_line;
    }
    test::write_file(model / "images.txt", text);
    std::istringstream pin(test::read_file(out / "reconstruct/colmap/points3D.txt"));
    std::string ptext;
    while (std::getline(pin, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      long id;
      Eigen::Vector3d x;
      ls >> id >> x.x() >> x.y() >> x.z();
      std::string rest;
      std::getline(ls, rest);
      const Eigen::Vector3d y = s_scale * (s_rot * x) + s_t;
      ptext += fmt::format("{} {:.17g} {:.17g} {:.17g}{}\n", id, y.x(), y.y(), y.z(), rest);
    }
    test::write_file(model / "points3D.txt", ptext);
  }
  // The first study's dense cloud, taken into S's frame as a fused cloud of that model would be:
  // S after the inverse of the similarity of its model's camera centres onto the georeferenced ones.
  const json rj1 = read_json_file(out / "reconstruct/reconstruction.json"), gj1 = read_json_file(out / "georef/model/reconstruction.json");
  std::map<std::string, Eigen::Vector3d> c1;
  for (const auto& im : rj1["images"])
    if (im.contains("centre_m"))
      c1[im["name"].get<std::string>()] = Eigen::Vector3d(im["centre_m"][0].get<double>(), im["centre_m"][1].get<double>(), im["centre_m"][2].get<double>());
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(c1.size())), dst(3, static_cast<Eigen::Index>(c1.size()));
  Eigen::Index k = 0;
  for (const auto& im : gj1["images"])
    if (im.contains("centre_m") && c1.count(im["name"].get<std::string>()))
      src.col(k) = c1[im["name"].get<std::string>()],
      dst.col(k++) = Eigen::Vector3d(im["centre_m"][0].get<double>(), im["centre_m"][1].get<double>(), im["centre_m"][2].get<double>());
  ASSERT_EQ(k, 21);
  const Eigen::Matrix4d to_model = Eigen::umeyama(dst, src, true);
  PointCloud fused = dense;
  for (auto& p : fused.positions) p = s_scale * (s_rot * (to_model.block<3, 3>(0, 0) * p + to_model.block<3, 1>(0, 3))) + s_t;
  fused.normals.clear();
  fused.frame = Frame{};
  write_cloud(dir / "fused.ply", fused);

  auto imported_study = [&](const std::string& name, const std::string& dense_key) {
    const fs::path o = dir / name;
    share_renders(shared, o / "flight/cache/render");
    test::write_file(dir / (name + ".yaml"), fmt::format("name: {}\nscene: {}\nflight: {}\nsimulation: render\n"
                                                         "reconstruction: {{method: colmap, model: {}, fused: {}}}\ndense: {}\n"
                                                         "volume: {{truth: pool_below_deck, plane_z_m: 0.0}}\n",
                                                         name, (kSource / "scenes/pool.yaml").string(), (kSource / "flights/pool_quick.yaml").string(),
                                                         model.string(), (dir / "fused.ply").string(), dense_key));
    const Result rr = pitlab(dir, "--log-level warn study " + (dir / (name + ".yaml")).string() + " -o " + o.string());
    EXPECT_EQ(rr.code, 0) << rr.out << rr.err;
    return read_json_file(o / "report/report.json");
  };
  const json rep2 = imported_study("pq_imported", "{step_px: 1}");
  EXPECT_EQ(rep2["reconstruction"]["method"], "COLMAP (imported)");  // the format: the study says which tool made it
  EXPECT_EQ(rep2["reconstruction"]["registered_images"].get<int>(), 21);
  EXPECT_NEAR(rep2["reconstruction"]["reprojection_rmse_px"].get<double>(), rep["reconstruction"]["reprojection_rmse_px"].get<double>(), 1e-3);
  EXPECT_LT(rep2["check"]["rmse_v_m"].get<double>(), 0.5 * gsd);
  EXPECT_LT(rep2["dense"]["surface_error"]["aligned"]["rmse_gsd"].get<double>(), 1.0);
  // Its fused cloud instead of pitlab's dense matching (dense: imported): georef moved it back
  // onto the first study's dense cloud (to the two georeferencing runs' difference, millimetres).
  const json rep3 = imported_study("pq_fused", "imported");
  EXPECT_EQ(rep3["dense"]["points"].get<std::size_t>(), dense.size());
  const PointCloud back = read_cloud(dir / "pq_fused/georef/model/fused.ply");
  ASSERT_EQ(back.size(), dense.size());
  double moved = 0.0;
  for (std::size_t i = 0; i < back.size(); ++i) moved += (back.positions[i] - dense.positions[i]).squaredNorm();
  EXPECT_LT(std::sqrt(moved / static_cast<double>(back.size())), 0.01);
  EXPECT_LT(rep3["dense"]["surface_error"]["aligned"]["rmse_gsd"].get<double>(), 1.0);

  // Any tool's georeferenced cloud (method cloud): the first study's dense cloud in UTM, which the
  // study takes back into the scene's frame (GeographicLib) and judges as it judged it there.
  ASSERT_EQ(pitlab(dir, "convert " + (out / "dense/dense.ply").string() + " " + (dir / "dense_utm.ply").string() + " --to UTM34N").code, 0);
  test::write_file(dir / "pq_cloud.yaml", fmt::format("name: pq_cloud\nscene: {}\nflight: {}\nsimulation: render\n"
                                                      "reconstruction: {{method: cloud, cloud: {}}}\nvolume: {{truth: pool_below_deck, plane_z_m: 0.0}}\n",
                                                      (kSource / "scenes/pool.yaml").string(), (kSource / "flights/pool_quick.yaml").string(),
                                                      (dir / "dense_utm.ply").string()));
  share_renders(shared, dir / "pq_cloud/flight/cache/render");
  const Result r4 = pitlab(dir, "--log-level warn study " + (dir / "pq_cloud.yaml").string() + " -o " + (dir / "pq_cloud").string());
  ASSERT_EQ(r4.code, 0) << r4.out << r4.err;
  const json rep4 = read_json_file(dir / "pq_cloud/report/report.json");
  EXPECT_EQ(rep4["reconstruction"]["method"], "imported cloud");
  EXPECT_EQ(rep4["reconstruction"]["source_frame"], "UTM34N");
  EXPECT_NEAR(rep4["dense"]["surface_error"]["georeferenced"]["rmse_m"].get<double>(),
              rep["dense"]["surface_error"]["georeferenced"]["rmse_m"].get<double>(), 1e-4);
  EXPECT_NEAR(rep4["volume"]["error_pct"].get<double>(), rep["volume"]["error_pct"].get<double>(), 0.05);
}

}  // namespace
}  // namespace pitlab

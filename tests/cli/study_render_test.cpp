// `pitlab study` on the rendered quick pool study (scenes/studies/pool_quick.yaml), apart from the
// ray-cast studies: it shares the renders of flights/pool_quick.yaml with the reconstruction
// tests (tests/estimators/reconstruction_render_test.cpp) through the test cache, and runs one at a
// time with them (ctest RESOURCE_LOCK pool_quick_cache), so the flight is rendered once per build.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "../core/test_util.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/gcp_io.hpp"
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

  const PointCloud dense = read_cloud(out / "dense/dense.ply");
  double fs2 = 0.0;
  std::size_t fn = 0;
  std::vector<char> cell(240 * 115, 0);  // 10 cm cells of the floor 0.5 m inside the walls
  for (const auto& p : dense.positions) {
    if (!(std::abs(p.x()) < 12.0 && std::abs(p.y()) < 5.75)) continue;
    fs2 += std::pow(p.z() - (-1.6 - 0.032 * p.x()), 2), ++fn;
    cell[static_cast<std::size_t>((p.y() + 5.75) * 10) * 240 + static_cast<std::size_t>((p.x() + 12.0) * 10)] = 1;
  }
  ASSERT_GT(fn, 10000u);
  EXPECT_LT(std::sqrt(fs2 / static_cast<double>(fn)), gsd);
  EXPECT_GT(static_cast<double>(std::count(cell.begin(), cell.end(), 1)) / static_cast<double>(cell.size()), 0.95);
  EXPECT_EQ(rep["dense"]["points"].get<std::size_t>(), dense.size());
  // The report's own measure against the scene mesh after a similarity fit (issue 6: below 1 GSD).
  EXPECT_LT(rep["dense"]["surface_error"]["aligned"]["rmse_gsd"].get<double>(), 1.0);
  EXPECT_GT(rep["dense"]["coverage"]["fraction"].get<double>(), 0.9);

  EXPECT_NEAR(rep["volume"]["truth_m3"].get<double>(), 500.0, 1e-9);
  EXPECT_LT(std::abs(rep["volume"]["error_pct"].get<double>()), 3.0);
  const std::string html = test::read_file(out / "report/report.html");
  for (const char* id : {"reconstruction", "targets", "dsm", "volume"}) EXPECT_THAT(html, HasSubstr(fmt::format("<section id=\"{}\">", id)));

  // The same flight with an imported model (method colmap): here pitlab's own model in COLMAP's
  // text format, so that the import and the stages after it can be checked without COLMAP
  // installed; the real COLMAP's model goes the same way (scripts/colmap-model,
  // scenes/studies/pool_quick_colmap.yaml). Its report must come out as the first one did: the
  // same images, the same reprojection error (recomputed from the imported observations), check
  // points and dense cloud within the tolerances above.
  const fs::path out2 = dir / "pqc";
  share_renders(shared, out2 / "flight/cache/render");
  test::write_file(dir / "pqc.yaml", fmt::format("name: pool_quick_imported\nscene: {}\nflight: {}\nsimulation: render\n"
                                                 "reconstruction: {{method: colmap, model: {}}}\ndense: {{step_px: 1}}\n"
                                                 "volume: {{truth: pool_below_deck, plane_z_m: 0.0}}\n",
                                                 (kSource / "scenes/pool.yaml").string(), (kSource / "flights/pool_quick.yaml").string(),
                                                 (out / "reconstruct/colmap").string()));
  const Result r2 = pitlab(dir, "--log-level warn study " + (dir / "pqc.yaml").string() + " -o " + out2.string());
  ASSERT_EQ(r2.code, 0) << r2.out << r2.err;
  const json rep2 = read_json_file(out2 / "report/report.json");
  EXPECT_EQ(rep2["reconstruction"]["method"], "COLMAP (imported)");  // the format: the study says which tool made it
  EXPECT_EQ(rep2["reconstruction"]["registered_images"].get<int>(), 21);
  EXPECT_NEAR(rep2["reconstruction"]["reprojection_rmse_px"].get<double>(), rep["reconstruction"]["reprojection_rmse_px"].get<double>(), 1e-3);
  EXPECT_LT(rep2["check"]["rmse_v_m"].get<double>(), 0.5 * gsd);
  EXPECT_LT(rep2["dense"]["surface_error"]["aligned"]["rmse_gsd"].get<double>(), 1.0);
}

}  // namespace
}  // namespace pitlab

// `pitlab study` end to end on the fast pool study (scenes/studies/pool_raycast.yaml): the report's
// numbers checked against the truth by computations of this test (the closed-form pool volume, the
// scene's truth DSM and the ray-cast points' true positions, read from the files), the stage cache
// and --from, a deliberately degraded config failing its gates, `pitlab compare`, and bad studies.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>
#include <tuple>

#include "../core/test_util.hpp"
#include "run_pitlab.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/raster_io.hpp"

namespace pitlab {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;
using test::TempDir;
using ::testing::HasSubstr;

const fs::path kSource = PITLAB_SOURCE_DIR;

using test::pitlab;
using test::Result;

using test::read_json_file;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// A study file in `dir` on the shipped pool scene and quick flight, with `extra` appended.
fs::path write_study(const TempDir& dir, const std::string& name, const std::string& extra) {
  const fs::path p = dir / (name + ".yaml");
  test::write_file(p, fmt::format("name: {}\nscene: {}\nflight: {}\nsimulation: raycast\n{}", name, (kSource / "scenes/pool.yaml").string(),
                                  (kSource / "flights/pool_quick.yaml").string(), extra));
  return p;
}

TEST(Study, FastPoolStudyAgainstTheTruthCachedAndForced) {
  TempDir dir;
  const fs::path out = dir / "pool";
  const Result r = pitlab(dir, "study " + (kSource / "scenes/studies/pool_raycast.yaml").string() + " -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("report:  " + (out / "report/report.html").string()));
  const json rep = read_json_file(out / "report/report.json");
  EXPECT_EQ(rep["schema"], "pitlab.report");
  EXPECT_EQ(rep["schema_version"], 1);

  // The volume: the truth is the closed form of the pool (25 x 12.5 m, floor from 1.2 to 2.0 m
  // deep: a trapezoid in section); the estimate is recomputed here from the DSM GeoTIFF as the
  // sum over its cells (all inside the scene's extent: the DSM is gridded like the truth DSM) of
  // the depth below the deck plane, net. Tolerance 1 %: the ray-cast error model's georeferencing
  // draw moves the cloud 3 mm up (0.45 % of the volume) and the TIN smears the walls (0.1 %).
  const double truth = 25.0 * 12.5 * (1.2 + 2.0) / 2.0;
  EXPECT_NEAR(rep["volume"]["truth_m3"].get<double>(), truth, 1e-9);
  const Raster dsm = read_geotiff(out / "dsm/dsm.tif");
  double depth = 0.0;
  for (double z : dsm.values)
    if (!std::isnan(z)) depth -= z * dsm.transform.cell_area();
  EXPECT_NEAR(rep["volume"]["estimate_m3"].get<double>(), depth, 1e-6 * truth);
  EXPECT_NEAR(depth / truth, 1.0, 0.01);
  EXPECT_NEAR(rep["volume"]["error_pct"].get<double>(), 100.0 * (depth - truth) / truth, 1e-6);
  // Its stated uncertainty: the datum sigma of the pool's 5 control points surveyed at 5 cm
  // vertical (flights/pool_quick.yaml's gcp_survey), 0.05 / sqrt(5) m, over the DSM's valid
  // area; no per-cell sigma is given, so the whole sigma is that systematic part.
  double area = 0.0;
  for (double z : dsm.values) area += std::isnan(z) ? 0.0 : dsm.transform.cell_area();
  const json& u = rep["volume"]["uncertainty"];
  EXPECT_NEAR(u["systematic_sigma_m"].get<double>(), 0.05 / std::sqrt(5.0), 1e-9);
  EXPECT_NEAR(u["systematic_m3"].get<double>(), area * 0.05 / std::sqrt(5.0), 1e-6 * truth);
  EXPECT_NEAR(rep["volume"]["sigma_m3"].get<double>(), u["systematic_m3"].get<double>(), 1e-9);
  EXPECT_EQ(u["truth_within_95"].get<bool>(), std::abs(depth - truth) <= 1.96 * u["sigma_m3"].get<double>());
  EXPECT_NEAR(read_json_file(out / "flight/georef.json")["datum_sigma_m"][0].get<double>(), 0.025 / std::sqrt(5.0), 1e-12);

  // The DSM against the scene's truth DSM (same cells): the median error recomputed here, and
  // below a tenth of the GSD (the depth noise averages out; the bias is the georeferencing draw).
  const Raster tdsm = read_geotiff(out / "scene/dsm.tif");
  ASSERT_EQ(tdsm.values.size(), dsm.values.size());
  std::vector<double> dz;
  for (std::size_t i = 0; i < dsm.values.size(); ++i)
    if (!std::isnan(dsm.values[i]) && !std::isnan(tdsm.values[i])) dz.push_back(dsm.values[i] - tdsm.values[i]);
  ASSERT_FALSE(dz.empty());
  std::nth_element(dz.begin(), dz.begin() + static_cast<std::ptrdiff_t>((dz.size() + 1) / 2 - 1), dz.end());
  const double median = dz[(dz.size() + 1) / 2 - 1];
  const double gsd = rep["gsd_m"].get<double>();
  EXPECT_NEAR(gsd, 0.0822, 0.0005);  // flights/pool_quick.yaml: 8.2 cm/px as rendered
  EXPECT_NEAR(rep["dsm"]["error"]["median_m"].get<double>(), median, 1e-9);
  EXPECT_LT(std::abs(median), 0.1 * gsd);
  EXPECT_GT(rep["dsm"]["coverage_fraction"].get<double>(), 0.999);  // the clipped cloud stops at the extent's edge

  // The cloud's vertical point error from the true positions the ray caster stored per point
  // (the cloud as gridded: clipped to the scene's extent).
  const PointCloud cloud = read_cloud(out / "cloud/cloud.ply");
  const auto* tz = cloud.field("true_z");
  ASSERT_NE(tz, nullptr);
  double ss = 0.0;
  for (std::size_t i = 0; i < cloud.size(); ++i) ss += std::pow(cloud.positions[i].z() - tz->values[i], 2);
  const double rmse_v = std::sqrt(ss / static_cast<double>(cloud.size()));
  EXPECT_NEAR(rep["cloud"]["error"]["rmse_v_m"].get<double>(), rmse_v, 1e-9);
  EXPECT_EQ(rep["cloud"]["points"].get<std::size_t>(), cloud.size());

  // Report, tables, gates, manifests.
  const std::string html = test::read_file(out / "report/report.html");
  for (const char* id : {"summary", "flight", "cloud", "dsm", "volume", "stages", "config"})
    EXPECT_THAT(html, HasSubstr(fmt::format("<section id=\"{}\">", id))) << id;
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_THAT(test::read_file(out / "report/stages.csv"), HasSubstr("volume,false,"));
  const std::string junit = test::read_file(out / "report/gates.xml");
  EXPECT_THAT(junit, HasSubstr("tests=\"4\""));
  EXPECT_EQ(junit.find("<failure"), std::string::npos);
  const json m = read_json_file(out / "flight/manifest.json");
  EXPECT_EQ(m["status"], "ok");
  EXPECT_EQ(m["command"], "pitlab fly config/scene.yaml config/flight.yaml -o flight --raycast");
  EXPECT_EQ(rep["stages"].size(), 5u);

  // Re-run: every stage unchanged; --from dsm re-runs dsm and volume only.
  const Result again = pitlab(dir, "study " + (kSource / "scenes/studies/pool_raycast.yaml").string() + " -o " + out.string());
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(count(again.out, "unchanged, skipped"), 5u) << again.out;
  const Result from = pitlab(dir, "study " + (kSource / "scenes/studies/pool_raycast.yaml").string() + " -o " + out.string() + " --from dsm");
  ASSERT_EQ(from.code, 0) << from.err;
  EXPECT_EQ(count(from.out, "unchanged, skipped"), 3u) << from.out;
  EXPECT_THAT(from.out, HasSubstr("[4/6] dsm: pitlab dem"));
  EXPECT_NEAR(read_json_file(out / "report/report.json")["volume"]["estimate_m3"].get<double>(), depth, 1e-9 * truth);

  // compare: the same report twice, labelled; and what compare refuses.
  const Result cmp = pitlab(dir, "compare " + (out / "report/report.json").string() + " " + (out / "report/report.json").string() +
                                     " --label a --label b -o " + (dir / "cmp").string());
  ASSERT_EQ(cmp.code, 0) << cmp.err;
  EXPECT_THAT(cmp.out, HasSubstr("volume error"));
  EXPECT_THAT(test::read_file(dir / "cmp/comparison.csv"),
              HasSubstr(fmt::format("volume error (volume.error_pct),%,{:.4f},{:.4f}", rep["volume"]["error_pct"].get<double>(),
                                    rep["volume"]["error_pct"].get<double>())));
  test::write_file(dir / "newer.json", R"({"schema": "pitlab.report", "schema_version": 2})");
  const Result newer = pitlab(dir, "--log-level warn compare " + (dir / "newer.json").string());
  EXPECT_EQ(newer.code, 1);
  EXPECT_THAT(newer.err, HasSubstr("newer than this pitlab reads"));
  const Result other = pitlab(dir, "--log-level warn compare " + (out / "volume/volume.json").string());
  EXPECT_EQ(other.code, 1);
  EXPECT_THAT(other.err, HasSubstr("not a pitlab report"));
}

// Two epochs of the terraced pit (scenes/pit_floor_cut.yaml, floor excavated 5 m: 67,179.5 m^3
// in closed form), each ray-cast from its own flight with its own noise and georeferencing draw
// (here from 200 m at half the shipped study's resolution: 124,000 points per epoch, 1 m DSM cells), ICP, the
// DoD inside the pit's crest. The volume is recomputed here from the two DSM GeoTIFFs over the
// cells whose centres lie inside the crest polygon (the boundary cells, which the estimator
// weighs by their exact inside fraction, lie on the unchanged ground: 0.1 %). Tolerances: volume
// 1 % (measured +0.64 %), vertical misregistration after ICP 1 cm (measured 2.6 mm; the draw before
// it is 2.2 mm, so this checks that ICP does not make it worse by more than a few millimetres).
// The open pit's two-epoch study (scenes/studies/open_pit_two_epochs_raycast.yaml: cut, spoil heap,
// landslide, bench cut) made small: a 400 m x 360 m scene flown at 240 m (1 m point spacing).
// Checked against the truth independently of the report's own code: the DoD net recomputed from
// the two DSMs, its truth as the sum of the epochs' closed-form changes, M3C2 on the cut's floor
// against the scene's 5 m depth, and the seed 002 claim that the internal test flags far more
// than the external one.
TEST(Study, TwoEpochOpenPitStudyAlignsDifferencesAndComparesClouds) {
  TempDir dir;
  const fs::path study = dir / "pit.yaml";
  std::string yaml = test::read_file(kSource / "scenes/studies/open_pit_two_epochs_raycast.yaml");
  yaml = std::regex_replace(yaml, std::regex("scene: \\.\\./open_pit.yaml"), "scene: " + (kSource / "scenes/open_pit.yaml").string());
  yaml = std::regex_replace(yaml, std::regex("flight: \\.\\./\\.\\./flights/pit_raycast.yaml"), "flight: " + (kSource / "flights/pit_raycast.yaml").string());
  yaml = std::regex_replace(yaml, std::regex("set: \\{flight.plan.area: mask\\}"),
                            "set: {flight.plan.area: mask, flight.plan.altitude_agl_m: 240, scene.open_pit.extent_m: [-200, -180, 200, 180]}");
  yaml = std::regex_replace(yaml, std::regex("dsm: \\{method: tin\\}"), "dsm: {method: tin, resolution_m: 1.0}");
  yaml = std::regex_replace(yaml, std::regex("normal_scale_m: 3.0"), "normal_scale_m: 4.0");
  yaml = std::regex_replace(yaml, std::regex("projection_scale_m: 2.0"), "projection_scale_m: 3.0");
  yaml = std::regex_replace(yaml, std::regex("core_spacing_m: 2.0"), "core_spacing_m: 3.0");
  ASSERT_THAT(yaml, HasSubstr("altitude_agl_m: 240"));
  ASSERT_THAT(yaml, HasSubstr("normal_scale_m: 4.0"));
  test::write_file(study, yaml);
  const fs::path out = dir / "pit";
  const Result r = pitlab(dir, "--log-level warn study " + study.string() + " -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json rep = read_json_file(out / "report/report.json");

  // The truth: epochs are cumulative, so the change since the first survey is the sum of every
  // later epoch's closed-form net change.
  const json truth = read_json_file(out / "scene/truth.json");
  double truth_net = 0;
  for (std::size_t e = 1; e < truth["epochs"].size(); ++e) truth_net += truth["epochs"][e]["net_change_m3"].get<double>();
  EXPECT_NEAR(rep["volume"]["truth_m3"].get<double>(), truth_net, 1e-6);
  const Raster a = read_geotiff(out / "dsm/dsm.tif"), b = read_geotiff(out / "dsm_epoch/dsm.tif");
  ASSERT_EQ(a.values.size(), b.values.size());
  const json mask = read_json_file(out / "scene/mask.geojson");
  Polygon crest;
  for (const auto& v : mask["geometry"]["coordinates"][0]) crest.outer.emplace_back(v[0].get<double>(), v[1].get<double>());
  crest.outer.pop_back();  // GeoJSON repeats the first vertex
  // The study takes the mean DoD of the unchanged ground inside the crest (the scene's map of the
  // works, stable.tif) off every cell (volume: {stable: unchanged, correct_bias: true}).
  // Unchanged ground farther than the default buffer of two cells from the works (volume
  // --stable-buffer): a cell is left out where any cell within two cells' distance is worked.
  const Raster works = read_geotiff(out / "scene/epochs/epoch_2/stable.tif");
  auto unchanged = [&](int col, int row) {
    const Eigen::Vector2d cr = works.transform.col_row(a.transform.cell_center(col, row));
    const int c = static_cast<int>(cr.x()), r = static_cast<int>(cr.y());
    return c >= 0 && r >= 0 && c < works.width && r < works.height && works.at(c, r) > 0;
  };
  double net = 0.0, area = 0.0, stable_sum = 0.0, stable_n = 0.0;
  for (int row = 0; row < a.height; ++row)
    for (int col = 0; col < a.width; ++col) {
      const Eigen::Vector2d xy = a.transform.cell_center(col, row);
      if (!crest.contains(xy) || std::isnan(a.at(col, row)) || std::isnan(b.at(col, row))) continue;
      const double dz = b.at(col, row) - a.at(col, row);
      net += dz * a.transform.cell_area(), area += a.transform.cell_area();
      bool stable = unchanged(col, row);
      for (int dr = -2; dr <= 2 && stable; ++dr)
        for (int dc = -2; dc <= 2 && stable; ++dc)
          if (dc * dc + dr * dr <= 4 && col + dc >= 0 && row + dr >= 0 && col + dc < a.width && row + dr < a.height && !unchanged(col + dc, row + dr))
            stable = false;
      if (stable) stable_sum += dz, stable_n += 1;
    }
  ASSERT_GT(stable_n, 0.5 * area / a.transform.cell_area());
  // The study counts only stable cells wholly inside the crest (cell centres here: the crest's
  // edge cells differ): the offsets agree within 0.5 mm (3 % of a typical 1 cm offset), and the
  // net checked with the study's own offset.
  const double offset = -read_json_file(out / "volume/volume.json")["stable_ground"]["bias_correction_m"].get<double>();
  EXPECT_NEAR(offset, stable_sum / stable_n, 5e-4);
  net -= offset * area;
  EXPECT_NEAR(rep["volume"]["estimate_m3"].get<double>(), net, 0.002 * std::abs(net));
  // A net of -7,400 m^3 over 61,000 m^2: 5 % is 6 mm of height over the pit, at 1 m cells.
  EXPECT_NEAR(net / truth_net, 1.0, 0.05);
  EXPECT_TRUE(rep["icp"]["converged"].get<bool>());
  EXPECT_LT(rep["icp"]["registration_error_v_m"].get<double>(), 0.01);
  // The six parameters against the truth: the rigid fit's displacement at ICP's centre agrees with
  // the mean point error (a translation estimated the other way) within 2 mm, the rotation left
  // is small, and every parameter has its verdict.
  const json& it = rep["icp"]["truth"];
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(it["translation_m"][k].get<double>(), rep["icp"]["registration_error_m"][k].get<double>(), 0.002) << k;
  for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(it["rotation_deg"][k].get<double>()), 0.01) << k;
  EXPECT_EQ(it["within_95"].size(), 6u);
  // The stated uncertainty of the aligned, bias-corrected DoD: the unchanged ground's offset
  // replaces ICP's vertical translation (the volume's systematic term holds only ICP's tilt
  // between that ground and the crest, far less than its t_z sigma); the random and correlated
  // terms come from that ground's variogram; the truth within 4 stated sigmas (measured on six
  // runs: 0.0-1.4 sigma).
  const double icp_sigma_z = read_json_file(out / "icp/icp.json")["uncertainty"]["sigma_translation_m"][2].get<double>();
  const json vj = read_json_file(out / "volume/volume.json");
  EXPECT_NEAR(rep["volume"]["uncertainty"]["systematic_sigma_m"].get<double>(), vj["stable_ground"]["systematic_remaining_m"].get<double>(), 1e-12);
  EXPECT_LT(rep["volume"]["uncertainty"]["systematic_sigma_m"].get<double>(), 0.5 * icp_sigma_z);
  EXPECT_GT(rep["volume"]["uncertainty"]["correlated_m3"].get<double>(), 0.0);
  EXPECT_LT(std::abs(rep["volume"]["error_m3"].get<double>()), 4 * rep["volume"]["sigma_m3"].get<double>());
  // ICP paired on the unchanged ground only.
  EXPECT_THAT(r.out, HasSubstr("--stable-area scene/epochs/epoch_2/stable.tif"));
  const json ij = read_json_file(out / "icp/icp.json");
  // The works cover 11 % of the crest, 4 % of the flown extent.
  const double moving = static_cast<double>(read_cloud(out / "cloud_epoch/cloud.ply").size());
  EXPECT_LT(ij["stable_points"].get<double>(), 0.99 * moving);
  EXPECT_GT(ij["stable_points"].get<double>(), 0.8 * moving);

  // M3C2 on the cut's floor (scenes/open_pit.yaml: centre (-47, -17.1), 30 m x 20 m, 5 m deep,
  // walls at 60 degrees, so the floor reaches 7 m from the centre across): -5 m along vertical normals.
  const PointCloud m = read_cloud(out / "m3c2/m3c2.ply");
  const auto* d = m.field("distance_m");
  ASSERT_NE(d, nullptr);
  std::vector<double> floor;
  for (std::size_t i = 0; i < m.size(); ++i)
    if ((m.positions[i].head<2>() - Eigen::Vector2d(-47.0, -17.1)).norm() < 5.0 && !std::isnan(d->values[i])) floor.push_back(d->values[i]);
  ASSERT_GT(floor.size(), 5u);
  std::nth_element(floor.begin(), floor.begin() + static_cast<std::ptrdiff_t>(floor.size() / 2), floor.end());
  EXPECT_NEAR(floor[floor.size() / 2], -5.0, 0.1);
  const json mj = read_json_file(out / "m3c2/m3c2.json");
  EXPECT_LT(mj["external"]["significant"].get<int>(), mj["summary"]["significant"].get<int>());
  // On unchanged ground the internal test's false alarms sit near its alpha; the external test,
  // sized by the check points' centimetres, almost never fires there.
  EXPECT_GT(rep["m3c2"]["internal"]["false_positive_rate"].get<double>(), 0.02);
  EXPECT_LT(rep["m3c2"]["internal"]["false_positive_rate"].get<double>(), 0.12);
  EXPECT_LT(rep["m3c2"]["external_test"]["false_positive_rate"].get<double>(), 0.01);
  EXPECT_GT(rep["m3c2"]["external_test"]["detection_rate"].get<double>(), 0.9);
  const std::string html = test::read_file(out / "report/report.html");
  EXPECT_THAT(html, HasSubstr("<section id=\"icp\">"));
  EXPECT_THAT(html, HasSubstr("<section id=\"m3c2\">"));
}

// A heap's volume counts upwards: a ray-cast study of a square dump (a 40 m toe, one 5 m lift at
// 45 degrees to a 30 m plateau, on flat ground) measures its volume above the toe plane as +net,
// against the frustum h (A1 + A2 + sqrt(A1 A2)) / 3 = 6,166.7 m^3 (not the scene code's). The
// estimate is recomputed here from the DSM over the cells inside the toe (the toe's edges run
// along cell edges: no partial cells); the error within 2 % (measured +0.33 %: the ray-cast
// sampling's spacing rounds the toe and crest edges, and 0.1 % of the volume is 4 mm of height
// over the toe's 1,600 m^2, the scale of the georeferencing draw).
TEST(Study, RayCastDumpVolumeAboveItsToeCountsUpwards) {
  TempDir dir;
  test::write_file(dir / "dump.yaml",
                   "name: d\nseed: 4\nanchor: {lat_deg: 25.19, lon_deg: 116.41, h_m: 400}\ndump:\n"
                   "  outline: {shape: polygon, vertices_m: [[-20, -20], [20, -20], [20, 20], [-20, 20]]}\n"
                   "  lifts: 1\n  lift_height_m: 5\n  face_angle_deg: 45\n  extent_m: [-50, -50, 50, 50]\n"
                   "targets: {layout: grid, count: 9, check_count: 3, size_m: 1}\ndsm_resolution_m: 0.25\n");
  test::write_file(dir / "study.yaml", fmt::format("name: dump\nseed: 3\nscene: {}\nflight: {}\nsimulation: raycast\n"
                                                   "set: {{flight.plan.altitude_agl_m: 60}}\ncloud: {{clip: extent, outliers: none}}\n"
                                                   "dsm: {{method: tin}}\nvolume: {{truth: dump_above_toe, plane_z_m: 0.0, area: mask}}\n",
                                                   (dir / "dump.yaml").string(), (kSource / "flights/pit_raycast.yaml").string()));
  const fs::path out = dir / "d";
  const Result r = pitlab(dir, "--log-level warn study " + (dir / "study.yaml").string() + " -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json rep = read_json_file(out / "report/report.json");
  const double truth = 5.0 / 3 * (40.0 * 40 + 30 * 30 + 40 * 30);
  EXPECT_NEAR(rep["volume"]["truth_m3"].get<double>(), truth, 1e-6 * truth);
  const Raster dsm = read_geotiff(out / "dsm/dsm.tif");
  double above = 0.0;
  for (int row = 0; row < dsm.height; ++row)
    for (int col = 0; col < dsm.width; ++col) {
      const Eigen::Vector2d c = dsm.transform.cell_center(col, row);
      if (std::abs(c.x()) < 20 && std::abs(c.y()) < 20 && !std::isnan(dsm.at(col, row))) above += dsm.at(col, row) * dsm.transform.cell_area();
    }
  EXPECT_GT(rep["volume"]["estimate_m3"].get<double>(), 0.0);
  EXPECT_NEAR(rep["volume"]["estimate_m3"].get<double>(), above, 0.002 * truth);
  EXPECT_NEAR(above / truth, 1.0, 0.02);
  EXPECT_NEAR(rep["volume"]["error_pct"].get<double>(), 100.0 * (rep["volume"]["estimate_m3"].get<double>() - truth) / truth, 1e-6);
}

// The rendered two-epoch study, planned (--dry-run): each flight rendered, reconstructed,
// georeferenced and densified on its own, the later one from its own folders; M3C2's external
// test from both georeferencings' check points; the DoD's systematic sigma from ICP. Nothing but
// config/ is written. (Running it takes about 35 minutes: docs/studies.md has its numbers.)
TEST(Study, RenderedTwoEpochStudyPlansBothSurveys) {
  TempDir dir;
  const fs::path out = dir / "pit";
  const Result r = pitlab(dir, "study " + (kSource / "scenes/studies/open_pit_two_epochs.yaml").string() + " -o " + out.string() + " --dry-run");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  for (const char* line :
       {"] flight_epoch: would run: pitlab fly config/scene.yaml config/flight_epoch.yaml --epoch epoch_2 -o flight_epoch\n",
        "] reconstruct_epoch: would run: pitlab reconstruct flight_epoch/images --images-csv flight_epoch/images.csv --camera config/flight_epoch.yaml "
        "--targets flight_epoch/gcps.csv",
        "] georef_epoch: would run: pitlab georef reconstruct_epoch --gcps flight_epoch/gcps.csv --method gcp-ba",
        "] dense_epoch: would run: pitlab densify georef_epoch/model --step 2 --matcher patchmatch --cache cache/dense --pm-smoothing 0.8 --area "
        "scene/mask.geojson -o dense_epoch\n",
        "] cloud_epoch: would run: pitlab filter dense_epoch/dense.ply -o cloud_epoch/cloud.ply",
        "] icp: would run: pitlab icp cloud/cloud.ply cloud_epoch/cloud.ply --stable-area scene/epochs/epoch_2/stable.tif -o icp\n",
        "--mask scene/mask.geojson --systematic-from icp/icp.json --stable",
        "--external georef/georef.json georef_epoch/georef.json", "] report: would run\n"})
    EXPECT_THAT(r.out, HasSubstr(line));
  EXPECT_THAT(r.out, HasSubstr("[18/18] report"));
  EXPECT_EQ(r.out.find("--raycast"), std::string::npos);
  // The shipped study densifies with PatchMatch, which keeps its depth maps in the study's cache,
  // and measures the volume's error on the ground the epoch left unchanged; a matcher pitlab does
  // not have is an error at its line.
  EXPECT_THAT(r.out, HasSubstr("] dense: would run: pitlab densify georef/model --step 2 --matcher patchmatch --cache cache/dense --pm-smoothing 0.8 --area"));
  EXPECT_THAT(r.out, HasSubstr("--stable scene/epochs/epoch_2/stable.tif --correct-bias -o volume\n"));
  std::string text = test::read_file(kSource / "scenes/studies/open_pit_two_epochs.yaml");
  text.replace(text.find("scene: ../open_pit.yaml"), 23, "scene: " + (kSource / "scenes/open_pit.yaml").string());
  text.replace(text.find("flight: ../../flights/pit_rtk.yaml"), 34, "flight: " + (kSource / "flights/pit_rtk.yaml").string());
  text.replace(text.find("matcher: patchmatch"), 19, "matcher: census");
  test::write_file(dir / "bad.yaml", text);
  const Result bad = pitlab(dir, "--log-level warn study " + (dir / "bad.yaml").string() + " -o " + (dir / "bad").string() + " --dry-run");
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("bad.yaml:"));
  EXPECT_THAT(bad.err, HasSubstr("expected sgm or patchmatch (got 'census')"));
  EXPECT_TRUE(fs::exists(out / "config/flight_epoch.yaml"));
  EXPECT_FALSE(fs::exists(out / "scene"));
  // Stable ground for the volume's measured error: a polygon file next to the study, passed to
  // pitlab volume --stable as an input of the stage; outside_mask cannot be asked with the mask as
  // the volume's area; a file that is not there is an error at its line.
  std::string st = test::read_file(kSource / "scenes/studies/open_pit_two_epochs.yaml");
  st.replace(st.find("scene: ../open_pit.yaml"), 23, "scene: " + (kSource / "scenes/open_pit.yaml").string());
  st.replace(st.find("flight: ../../flights/pit_rtk.yaml"), 34, "flight: " + (kSource / "flights/pit_rtk.yaml").string());
  test::write_file(dir / "benches.csv", "# frame: ENU(39.13,27.58,250)\nx,y\n-160,-5\n-70,-5\n-70,110\n-160,110\n");
  // The study with its volume line replaced, dry-run.
  auto variant = [&](const std::string& name, const std::string& volume, const std::string& options) {
    std::string text = st;
    const std::string shipped = "volume: {area: mask, stable: unchanged, correct_bias: true}";
    text.replace(text.find(shipped), shipped.size(), volume);
    test::write_file(dir / (name + ".yaml"), text);
    return pitlab(dir, options + "study " + (dir / (name + ".yaml")).string() + " -o " + (dir / name).string() + " --dry-run");
  };
  const Result sg = variant("stable", "volume: {area: mask, stable: benches.csv}", "");
  ASSERT_EQ(sg.code, 0) << sg.err;
  EXPECT_THAT(sg.out, HasSubstr("--stable " + (dir / "benches.csv").string() + " -o volume"));
  const Result su = variant("un", "volume: {area: mask, stable: unchanged, correct_bias: true}", "");
  ASSERT_EQ(su.code, 0) << su.err;
  EXPECT_THAT(su.out, HasSubstr("--stable scene/epochs/epoch_2/stable.tif --correct-bias -o volume"));
  const Result bad_om = variant("om", "volume: {area: mask, stable: outside_mask}", "--log-level warn ");
  EXPECT_EQ(bad_om.code, 1);
  EXPECT_THAT(bad_om.err, HasSubstr("om.yaml:"));
  EXPECT_THAT(bad_om.err, HasSubstr("needs area: extent"));
  const Result bad_nf = variant("nf", "volume: {area: mask, stable: nowhere.csv}", "--log-level warn ");
  EXPECT_EQ(bad_nf.code, 1);
  EXPECT_THAT(bad_nf.err, HasSubstr("nf.yaml:"));
  EXPECT_THAT(bad_nf.err, HasSubstr("no such file"));
}

// Every shipped study and sweep plans (dry run: each scene, flight, realism profile and key
// resolved and validated; unknown keys are errors), and every shipped scene builds its truth:
// a newcomer's first try of any of them must not fail on the file itself.
TEST(Study, EveryShippedStudySweepAndSceneIsValid) {
  TempDir dir;
  int studies = 0, sweeps = 0, scenes = 0;
  for (const auto& e : fs::directory_iterator(kSource / "scenes/studies")) {
    if (e.path().extension() != ".yaml" || e.path().filename().string().rfind("gates_", 0) == 0) continue;  // gates: docs/gates.md
    const Result r = pitlab(dir, "--log-level warn study " + e.path().string() + " -o " + (dir / ("st" + std::to_string(++studies))).string() + " --dry-run");
    if (e.path().filename() == "pool_quick_colmap.yaml")  // takes COLMAP's model of a finished study: says how to make it
      EXPECT_THAT(r.err, HasSubstr("scripts/colmap-model")) << r.err;
    else
      EXPECT_EQ(r.code, 0) << e.path() << r.out << r.err;
  }
  for (const auto& e : fs::directory_iterator(kSource / "scenes/sweeps")) {
    if (e.path().extension() != ".yaml") continue;
    const Result r = pitlab(dir, "--log-level warn sweep " + e.path().string() + " -o " + (dir / ("sw" + std::to_string(++sweeps))).string() + " --dry-run");
    EXPECT_EQ(r.code, 0) << e.path() << r.out << r.err;
  }
  for (const char* name : {"pool", "seed001_dump", "rock_face", "pit_floor_cut"}) {
    ++scenes;
    const Result r = pitlab(dir, fmt::format("--log-level warn scene build {} -o {}", (kSource / "scenes" / (std::string(name) + ".yaml")).string(),
                                             (dir / name).string()));
    EXPECT_EQ(r.code, 0) << name << r.out << r.err;
  }
  EXPECT_GE(studies, 10);
  EXPECT_GE(sweeps, 7);
}

// A realism profile sets the flight's error sources (the resolved config/flight.yaml carries the
// consumer drone's rolling shutter, lens and cloud shadows), the study's own `set` overrides any
// of them, the reconstruction starts from the nominal lens (--nominal-lens) unless told to take
// the flight's, and an unknown profile is an error at its line listing the shipped ones.
TEST(Study, RealismProfileSetsTheFlightsErrorSources) {
  TempDir dir;
  const fs::path study = write_study(dir, "consumer", "realism: consumer_drone\nset: {flight.effects.readout_s: 0.01}\n");
  std::string text = test::read_file(study);
  text.replace(text.find("simulation: raycast"), 19, "simulation: render");
  test::write_file(study, text);
  Result r = pitlab(dir, "study " + study.string() + " -o " + (dir / "out").string() + " --dry-run");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::string flight = test::read_file(dir / "out/config/flight.yaml");
  for (const char* want : {"readout_s: 0.01", "k3: -0.02", "cover: 0.3", "jpeg_quality: 85", "bias_walk_m_per_sqrt_s: 0.003", "marking_sigma_px: 1"})
    EXPECT_THAT(flight, HasSubstr(want));
  EXPECT_THAT(r.out, HasSubstr("--nominal-lens"));
  test::write_file(study, text + "reconstruction: {calibration: flight}\n");
  r = pitlab(dir, "study " + study.string() + " -o " + (dir / "out2").string() + " --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("--nominal-lens"), std::string::npos);
  const fs::path bad = write_study(dir, "bad", "realism: cloudy_monday\n");
  r = pitlab(dir, "--log-level warn study " + bad.string() + " -o " + (dir / "out3").string() + " --dry-run");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("bad.yaml:5:1: key 'realism': no realism profile 'cloudy_monday'"));
  EXPECT_THAT(r.err, HasSubstr("shipped: consumer_drone, ideal, survey_grade"));
}

// Ten times the matching noise of the quick flight: the DSM's NMAD passes 0.5 GSD and the gate
// fails the run (exit 1) with the failure in the JUnit file, as it would fail a CI job.
TEST(Study, DegradedConfigFailsItsGates) {
  TempDir dir;
  const fs::path study = write_study(dir, "degraded", fmt::format("set: {{flight.raycast.matching_sigma_px: 3.0}}\nvolume: {{truth: pool_below_deck}}\n"
                                                                  "gates: {}\n",
                                                                  (kSource / "scenes/studies/gates_pool_raycast.yaml").string()));
  const Result r = pitlab(dir, "study " + study.string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("FAIL"));
  EXPECT_THAT(r.err, HasSubstr("gates failed"));
  EXPECT_THAT(test::read_file(dir / "out/report/gates.xml"), HasSubstr("<failure"));
  EXPECT_GT(read_json_file(dir / "out/report/report.json")["dsm"]["error"]["nmad_m"].get<double>(), 0.5 * 0.082);
}

TEST(Study, BadStudiesAndFailedStagesNameTheProblem) {
  TempDir dir;
  auto run = [&](const fs::path& study, const std::string& extra = "") {
    return pitlab(dir, "--log-level warn study " + study.string() + " -o " + (dir / "out").string() + extra);
  };
  auto one_line = [](const Result& r, std::initializer_list<std::string> parts) {
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    for (const auto& p : parts) EXPECT_THAT(r.err, HasSubstr(p));
  };
  one_line(run(write_study(dir, "a", "colour: blue\n")), {"a.yaml:5", "colour"});
  one_line(run(write_study(dir, "b", "set: {flight.plan.altitude: 40}\n")), {"b.yaml:5", "altitude"});
  one_line(run(write_study(dir, "c", "set: {camera.scale: 1}\n")), {"c.yaml:5", "'scene.' or 'flight.'"});
  one_line(run(write_study(dir, "d", "reconstruction: {method: pitlab}\n")), {"d.yaml:5", "no reconstruction stage"});
  one_line(run(write_study(dir, "m", "m3c2: {normal_scale_m: 3}\n")), {"m.yaml:5", "M3C2 compares two epochs"});
  one_line(run(write_study(dir, "i", "icp: {stable: unchanged}\n")), {"i.yaml:5", "ICP aligns a later epoch"});
  test::write_file(dir / "j.yaml", "name: j\nscene: " + (kSource / "scenes/pit_floor_cut.yaml").string() + "\nflight: " +
                                       (kSource / "flights/pit_raycast.yaml").string() + "\nsimulation: raycast\nepoch: floor_cut\nicp: {stable: works.tif}\n");
  one_line(run(dir / "j.yaml"), {"j.yaml:6", "stable", "no such file", "works.tif"});
  test::write_file(dir / "e.yaml", "name: e\nscene: " + (kSource / "scenes/pool.yaml").string() + "\nflight: " +
                                       (kSource / "flights/pool_quick.yaml").string() + "\nsimulation: lidar\n");
  one_line(run(dir / "e.yaml"), {"e.yaml:4", "simulation", "lidar"});
  test::write_file(dir / "k.yaml", "name: k\nscene: " + (kSource / "scenes/pool.yaml").string() + "\nflight: " +
                                       (kSource / "flights/pool_quick.yaml").string() + "\nsimulation: render\nreconstruction: {method: colmap, model: nowhere}\n");
  one_line(run(dir / "k.yaml"), {"k.yaml:5", "nowhere", "not a folder", "scripts/colmap-model"});
  test::write_file(dir / "l.yaml", "name: l\nscene: " + (kSource / "scenes/pool.yaml").string() + "\nflight: " +
                                       (kSource / "flights/pool_quick.yaml").string() + "\nsimulation: render\nreconstruction: {method: metashape}\n");
  one_line(run(dir / "l.yaml"), {"l.yaml:5", "metashape", "pitlab, colmap, cloud"});
  test::write_file(dir / "n.yaml", "name: n\nscene: " + (kSource / "scenes/pool.yaml").string() + "\nflight: " +
                                       (kSource / "flights/pool_quick.yaml").string() + "\nsimulation: render\nreconstruction: {method: cloud, cloud: none.ply}\n");
  one_line(run(dir / "n.yaml"), {"n.yaml:5", "none.ply", "not a file"});
  one_line(run(write_study(dir, "f", "gates: nowhere.yaml\n")), {"f.yaml:5", "nowhere.yaml"});
  one_line(run(write_study(dir, "g", "dsm: {method: kriging}\n")), {"g.yaml:5", "kriging"});
  test::write_file(dir / "i.yaml", "name: i\nscene: missing.yaml\nflight: missing.yaml\n");
  one_line(run(dir / "i.yaml"), {"i.yaml:2", "missing.yaml"});
  one_line(run(write_study(dir, "j", ""), " --from bogus"), {"unknown stage 'bogus'"});
  // A stage that fails (a DSM of 3 billion cells) stops the study there, says which and why, and
  // leaves the earlier stages' outputs and manifests intact.
  const Result r = run(write_study(dir, "k", "dsm: {resolution_m: 0.0005}\n"));
  one_line(r, {"stage 'dsm' failed", "cells", "dsm/log.txt"});
  EXPECT_EQ(read_json_file(dir / "out/flight/manifest.json")["status"], "ok");
  EXPECT_TRUE(fs::exists(dir / "out/flight/raycast.ply"));
  EXPECT_EQ(read_json_file(dir / "out/dsm/manifest.json")["status"], "failed");
  EXPECT_FALSE(fs::exists(dir / "out/report/report.json"));
}


// A killed study (issue 28): `pitlab study` forwards SIGTERM / SIGINT to its running stage, waits
// for it, records the stage as interrupted and ends by the signal; nothing of the run is left
// running (its folder's lock, held by every process of the run, is free again); while it runs a
// second runner on the folder is refused; the re-run skips the finished stages, redoes the
// interrupted one and what follows, and its report's numbers are those of a run never killed.
// Killed twice: the parent alone (SIGTERM: as `kill PID` does) and the whole group (SIGINT: as
// Ctrl-C in a terminal does), during the flight stage (the ray cast, the longest: seconds).
TEST(Study, KilledStudyLeavesNothingRunningAndResumesWhereItStopped) {
  TempDir dir;
  const std::string study = (kSource / "scenes/studies/pool_raycast.yaml").string();
  const Result whole = pitlab(dir, "study " + study + " -o " + (dir / "whole").string());
  ASSERT_EQ(whole.code, 0) << whole.err;
  const json truth = read_json_file(dir / "whole/report/report.json");

  for (const auto& [name, signal, group] : {std::tuple{"term", SIGTERM, false}, std::tuple{"int", SIGINT, true}}) {
    const fs::path out = dir / name;
    // setsid: the runner leads its own group, as a shell's job does.
    const std::string cmd = fmt::format("setsid {} study {} -o {} >{}/{}.log 2>&1 & echo $! >{}/{}.pid", PITLAB_EXE, study, out.string(),
                                        dir.path().string(), name, dir.path().string(), name);
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const auto pid_file = dir / (std::string(name) + ".pid");
    for (int i = 0; i < 500 && test::read_file(pid_file).empty(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const pid_t pid = std::stoi(test::read_file(pid_file));
    // Wait for the flight stage to start (its log appears), then kill.
    bool started = false;
    for (int i = 0; i < 6000 && !started; ++i) {
      started = fs::exists(out / "flight/log.txt");
      if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(started) << test::read_file(dir / (std::string(name) + ".log"));
    if (!group) {
      // While it runs, the folder is taken.
      const Result second = pitlab(dir, "--log-level warn study " + study + " -o " + out.string() + " --dry-run");
      EXPECT_EQ(second.code, 1);
      EXPECT_THAT(second.err, HasSubstr("is in use by another pitlab study"));
    }
    ASSERT_EQ(::kill(group ? -pid : pid, signal), 0);
    // The runner ends (killed by the signal) and takes everything it started with it: the lock is free.
    bool ended = false;
    for (int i = 0; i < 3000 && !ended; ++i) {
      ended = ::kill(pid, 0) != 0;
      if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_TRUE(ended) << name;
    const int fd = ::open((out / ".lock").c_str(), O_RDWR);
    ASSERT_GE(fd, 0);
    bool free = false;
    for (int i = 0; i < 500 && !free; ++i) {
      free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
      if (!free) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::close(fd);
    EXPECT_TRUE(free) << name << ": a process of the killed study still holds its folder";
    const std::string log = test::read_file(dir / (std::string(name) + ".log"));
    const json m = read_json_file(out / "flight/manifest.json");
    if (m["status"] == "ok") {
      ADD_FAILURE() << name << ": the flight stage finished before the signal (a very fast machine?)";
      continue;
    }
    EXPECT_EQ(m["status"], "interrupted") << m.dump();
    EXPECT_THAT(log, HasSubstr("interrupted by signal " + std::to_string(signal) + " during stage 'flight'"));
    EXPECT_FALSE(fs::exists(out / "report/report.json"));
    // The re-run redoes the flight and what follows, not the scene.
    const Result again = pitlab(dir, "study " + study + " -o " + out.string());
    ASSERT_EQ(again.code, 0) << again.err;
    EXPECT_THAT(again.out, HasSubstr("[1/6] scene: unchanged, skipped"));
    EXPECT_THAT(again.out, HasSubstr("[2/6] flight: pitlab fly"));
    const json rep = read_json_file(out / "report/report.json");
    for (const char* key : {"volume", "dsm", "cloud"}) {
      ASSERT_TRUE(truth.contains(key)) << key;
      EXPECT_EQ(rep[key], truth[key]) << name << ": " << key;
    }
  }
}


// A signal at a stage's very start (issue 28; CI found it): between the fork and the exec the
// stage process carried the runner's handler, which swallowed a forwarded SIGINT, and the stage
// then ran to its end ("ok"). Sent the moment the flight's log appears, eight times; before the
// fix about 4 in 10 such signals were lost on a loaded 2-core machine (scripted by hand), so
// eight tries find it with a probability above 98 %.
TEST(Study, SignalAtAStageStartIsNotLost) {
  TempDir dir;
  const std::string study = (kSource / "scenes/studies/pool_raycast.yaml").string();
  for (int i = 0; i < 8; ++i) {
    const fs::path out = dir / std::to_string(i);
    const std::string cmd = fmt::format("setsid {} study {} -o {} >{}.log 2>&1 & echo $! >{}.pid", PITLAB_EXE, study, out.string(),
                                        out.string(), out.string());
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const fs::path pid_file = out.string() + ".pid";
    for (int k = 0; k < 500 && test::read_file(pid_file).empty(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const pid_t pid = std::stoi(test::read_file(pid_file));
    bool started = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!started && std::chrono::steady_clock::now() < deadline) started = fs::exists(out / "flight/log.txt");  // no sleep: the window is short
    ASSERT_TRUE(started) << test::read_file(out.string() + ".log");
    ASSERT_EQ(::kill(-pid, SIGINT), 0);
    bool ended = false;
    for (int k = 0; k < 3000 && !ended; ++k) {
      ended = ::kill(pid, 0) != 0;
      if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(ended) << i;
    EXPECT_EQ(read_json_file(out / "flight/manifest.json")["status"], "interrupted") << "try " << i << ": the flight ran to its end";
  }
}

}  // namespace
}  // namespace pitlab

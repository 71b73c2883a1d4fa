// A survey of images pitlab did not make (issue 25): a swimming pool written by hand for POV-Ray
// (tests/data/handmade_pool/scene.pov, not pitlab's scene writer) is flown as an RTK drone would
// fly it, rendered by povray, and surveyed with pitlab's commands as a user runs them, densify and
// dem with their shipped defaults. The truth is the file's own geometry: a 20 x 10 m pool whose
// floor slopes from 1.0 to 2.0 m below the deck, 300 m^3 exactly; and the targets' surveyed
// centres. Skipped where povray is not installed. About a minute on 2 cores (the renders are
// cached in the build tree).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <random>

#include "../core/test_util.hpp"
#include "run_pitlab.hpp"

namespace pitlab::test {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = PITLAB_SOURCE_DIR;

// The flight: north-south lines 14.4 m apart (70 % side overlap of the 48 m footprint),
// exposures 6.4 m apart (80 % forward overlap of 32 m), 40 m above the deck, a 1200 x 800 px
// camera with f = 1000 px (4 cm GSD), flown back and forth (the camera turned 180 degrees on the
// southbound lines, as a drone's is). The GNSS positions carry RTK noise (2 cm horizontally,
// 4 cm vertically), the targets' survey 1 cm and 2 cm, from fixed seeds.
constexpr int kWidth = 1200, kHeight = 800;
constexpr double kFocalPx = 1000.0, kAltitude = 40.0;
constexpr const char* kFrame = "ENU(47,8,500)";  // the deck is at h = 500 m: ENU up 0

struct Station {
  std::string name;
  double e, n;
  bool southbound;
};

std::vector<Station> flight_plan() {
  std::vector<Station> out;
  const double lines[] = {-21.6, -7.2, 7.2, 21.6};
  for (int l = 0; l < 4; ++l)
    for (int k = 0; k < 8; ++k) {
      const bool south = l % 2 == 1;
      const double n = -22.4 + 6.4 * (south ? 7 - k : k);
      out.push_back({fmt::format("IMG_{:04d}.png", static_cast<int>(out.size()) + 1), lines[l], n, south});
    }
  return out;
}

struct Target {
  std::string id, role;
  double e, n;
};
const Target kTargets[] = {{"G1", "control", -16, -9}, {"G2", "control", 0, -10}, {"G3", "control", 16, -9},
                           {"G4", "control", 16, 9},   {"G5", "control", 0, 10},   {"G6", "control", -16, 9},
                           {"C1", "check", -22, 0},    {"C2", "check", 22, 0},     {"C3", "check", 0, -16}};

// Renders the flight once into the build tree's test cache (keyed by the scene file's bytes and
// the plan), two povray processes at a time.
fs::path rendered_images() {
  const std::string pov = read_file(kSource / "tests/data/handmade_pool/scene.pov");
  std::uint64_t h = 1469598103934665603ull;
  for (const char c : pov + fmt::format("{} {} {} {}", kWidth, kHeight, kFocalPx, kAltitude)) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  const fs::path dir = fs::path(PITLAB_TEST_CACHE) / fmt::format("handmade_pool_{:016x}", h);
  const auto plan = flight_plan();
  if (fs::exists(dir / plan.back().name)) return dir;
  fs::create_directories(dir);
  std::string jobs;
  for (const auto& s : plan)
    jobs += fmt::format(
        "cd {0} && povray +I{1} +O{2}.tmp.png +W{3} +H{4} +A0.3 +AM2 +R2 -D -V +FN +WT1 Declare=CamE={5} Declare=CamN={6} "
        "Declare=CamH={7} Declare=Dir={8} Declare=Flip={9} >/dev/null 2>&1 && mv {2}.tmp.png {2}\n",
        dir.string(), (kSource / "tests/data/handmade_pool/scene.pov").string(), s.name, kWidth, kHeight, s.e, s.n, kAltitude,
        kFocalPx / kHeight, s.southbound ? 1 : 0);
  write_file(dir / "jobs.txt", jobs);
  const std::string cmd = "tr '\\n' '\\0' < " + (dir / "jobs.txt").string() + " | xargs -0 -P 2 -n 1 sh -c";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return dir;
}

// The survey's files as a user writes them, in `frame`: the images' RTK positions, the targets'
// survey (fixed seeds: the same draws in any frame), the camera and the pool's outline.
void write_survey_files(const fs::path& dir, const std::string& frame) {
  const auto plan = flight_plan();
  std::mt19937_64 rng(2025);
  std::normal_distribution<double> g(0.0, 1.0);
  std::string csv = fmt::format("# frame: {}\nname,x_m,y_m,z_m\n", frame);
  for (const auto& s : plan) {
    // Drawn in gcc's order of a call's arguments (right to left), as the files were first made.
    csv += fmt::format("{},{:.4f},{:.4f},{:.4f}\n", s.name, s.e + 0.02 * g(rng), s.n + 0.02 * g(rng), kAltitude + 0.04 * g(rng));
  }
  write_file(dir / "images.csv", csv);
  std::string gcps = fmt::format("# frame: {}\nid,role,x,y,z,sx,sy,sz\n", frame);
  for (const auto& t : kTargets) {
    gcps += fmt::format("{},{},{:.4f},{:.4f},{:.4f},0.01,0.01,0.02\n", t.id, t.role, t.e + 0.01 * g(rng), t.n + 0.01 * g(rng),
                        0.002 + 0.02 * g(rng));
  }
  write_file(dir / "gcps.csv", gcps);
  // The camera as a user describes it: a 12 mm wide sensor behind a 10 mm lens, 1200 x 800 px.
  write_file(dir / "camera.yaml", "make: hand\nmodel: POV-Ray pinhole\nwidth_px: 1200\nheight_px: 800\nsensor_width_mm: 12\nfocal_mm: 10\n");
  write_file(dir / "pool.csv", fmt::format("# frame: {}\nx,y\n-10,-5\n10,-5\n10,5\n-10,5\n", frame));
}

TEST(HandmadeScene, PoolSurveyedWithShippedDefaultsIsWithinOnePercent) {
  if (std::system("povray --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "povray is not installed";
  TempDir dir;
  const fs::path images = rendered_images();
  const auto plan = flight_plan();
  for (const auto& s : plan) ASSERT_TRUE(fs::exists(images / s.name)) << s.name;

  write_survey_files(dir.path(), kFrame);

  const std::string d = dir.path().string();
  Result r = pitlab(dir, fmt::format("--log-level warn reconstruct {} --images-csv {}/images.csv --camera {}/camera.yaml --targets {}/gcps.csv "
                                     "--target-diameter-m 0.8 --prior-sigma-h 0.02 --prior-sigma-v 0.04 -o {}/rec",
                                     images.string(), d, d, d, d));
  ASSERT_EQ(r.code, 0) << r.err;
  // The GNSS positions weighed in GCP-BA as reconstruct weighed them (reconstruction.json's
  // prior_sigma_m), with no option repeating them (issue 27).
  r = pitlab(dir, fmt::format("--log-level warn georef {0}/rec --gcps {0}/gcps.csv --method gcp-ba -o {0}/geo", d));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_json_file(dir / "rec/reconstruction.json")["prior_sigma_m"], nlohmann::json::parse("[0.02, 0.02, 0.04]"));
  EXPECT_EQ(read_json_file(dir / "geo/georef.json")["gnss_sigma_m"], nlohmann::json::parse("[0.02, 0.02, 0.04]"));
  // The check points against their survey: within 2 GSD (8 cm) in 3D, a survey's own tolerance.
  const auto geo = read_json_file(dir / "geo/georef.json");
  ASSERT_TRUE(geo.contains("check_accuracy")) << geo.dump();
  EXPECT_LT(geo["check_accuracy"]["rmse_3d_m"].get<double>(), 0.08);

  // Densify and grid as shipped: no options but the output.
  r = pitlab(dir, fmt::format("--log-level warn densify {0}/geo/model -o {0}/dense", d));
  ASSERT_EQ(r.code, 0) << r.err;
  r = pitlab(dir, fmt::format("--log-level warn dem {0}/dense/dense.ply -o {0}/dsm.tif", d));
  ASSERT_EQ(r.code, 0) << r.err;
  r = pitlab(dir, fmt::format("volume --after {0}/dsm.tif --plane 0 --mask {0}/pool.csv -o {0}/vol", d));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto vol = read_json_file(dir / "vol/volume.json");
  const double net = vol["net_m3"].get<double>();
  const auto dense = read_json_file(dir / "dense/dense.json");
  std::printf("handmade pool: volume %.2f m^3 against -300 (%+.2f %%), coverage %.4f, check points RMSE_H %.4f m RMSE_V %.4f m, %s dense points\n",
              net, 100.0 * (net + 300.0) / 300.0, vol["coverage"].get<double>(), geo["check_accuracy"]["rmse_h_m"].get<double>(),
              geo["check_accuracy"]["rmse_z_m"].get<double>(), dense.value("points", nlohmann::json()).dump().c_str());
  // 1 %: issue 25's bound for a survey of images pitlab did not make with its defaults.
  EXPECT_NEAR(net, -300.0, 3.0) << vol.dump();
  EXPECT_FALSE(vol["incomplete"].get<bool>());
  EXPECT_GE(vol["coverage"].get<double>(), 0.95);
}

// The same survey in the site's own grid (issue 27): positions, GCPs and the outline in
// "LOCAL(Pool site grid)", a frame with no geodetic anchor. pitlab adjusts in it as given: the
// model, the check points and the volume are those of the anchored ENU run, to rounding.
TEST(HandmadeScene, ALocalGridWithoutAnAnchorSurveysAsItsEnuTwin) {
  if (std::system("povray --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "povray is not installed";
  TempDir dir;
  const fs::path images = rendered_images();
  std::map<std::string, nlohmann::json> georef;
  for (const std::string& frame : {std::string(kFrame), std::string("LOCAL(Pool site grid)")}) {
    const fs::path sub = dir / (frame[0] == 'L' ? "local" : "enu");
    fs::create_directories(sub);
    write_survey_files(sub, frame);
    const std::string d = sub.string();
    Result r = pitlab(dir, fmt::format("--log-level warn reconstruct {} --images-csv {}/images.csv --camera {}/camera.yaml --targets {}/gcps.csv "
                                       "--target-diameter-m 0.8 --prior-sigma-h 0.02 --prior-sigma-v 0.04 -o {}/rec",
                                       images.string(), d, d, d, d));
    ASSERT_EQ(r.code, 0) << frame << ": " << r.err;
    r = pitlab(dir, fmt::format("--log-level warn georef {0}/rec --gcps {0}/gcps.csv --method gcp-ba -o {0}/geo", d));
    ASSERT_EQ(r.code, 0) << frame << ": " << r.err;
    georef[frame] = read_json_file(sub / "geo/georef.json");
    EXPECT_EQ(georef[frame]["frame"], frame);
    EXPECT_GT(georef[frame]["gnss_priors"].get<int>(), 24) << frame << ": the registered images' positions joined the adjustment";
  }
  const auto& enu = georef[kFrame];
  const auto& local = georef["LOCAL(Pool site grid)"];
  ASSERT_TRUE(local.contains("check_accuracy"));
  for (const char* k : {"rmse_h_m", "rmse_z_m"})
    EXPECT_NEAR(local["check_accuracy"][k].get<double>(), enu["check_accuracy"][k].get<double>(), 1e-6) << k;
  EXPECT_NEAR(local["datum_sigma_m"][2].get<double>(), enu["datum_sigma_m"][2].get<double>(), 1e-9);
  EXPECT_EQ(local["gnss_priors"], enu["gnss_priors"]);
  EXPECT_FALSE(std::filesystem::exists(dir / "local/geo/targets_estimated_wgs84.csv")) << "a local grid has no WGS84 coordinates";
  // A mark file or GCP list in another frame than the positions' cannot be related to them.
  write_file(dir / "gcps_enu.csv", read_file(dir / "enu/gcps.csv"));
  const Result mixed = pitlab(dir, fmt::format("--log-level warn georef {0}/local/rec --gcps {0}/gcps_enu.csv --method gcp-ba -o {0}/mixed",
                                               dir.path().string()));
  EXPECT_NE(mixed.code, 0);
  EXPECT_THAT(mixed.err, ::testing::HasSubstr("LOCAL(Pool site grid)"));
}

}  // namespace
}  // namespace pitlab::test

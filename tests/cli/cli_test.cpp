// The pitlab executable: exit codes (0 ok, 1 runtime error, 2 usage), one-line errors that name the
// file and place, and no output left behind on failure.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <fmt/format.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <GeographicLib/Geocentric.hpp>
#include <cmath>
#include <numbers>
#include <nlohmann/json.hpp>
#include <random>

#include "../core/test_util.hpp"
#include "run_pitlab.hpp"
#include "pitlab/core/camera.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/csv.hpp"
#include "pitlab/core/frame.hpp"
#include "pitlab/core/orientation.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/pose.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/core/transform.hpp"

#include <opencv2/imgcodecs.hpp>

namespace pitlab {
namespace {
using test::TempDir;

using test::pitlab;
using test::Result;
using ::testing::HasSubstr;
using json = nlohmann::json;
namespace fs = std::filesystem;

// One line on stderr, naming what it must name.
void expect_one_line_error(const Result& r, std::initializer_list<std::string> parts) {
  EXPECT_EQ(r.code, 1) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
  for (const auto& p : parts) EXPECT_THAT(r.err, ::testing::HasSubstr(p));
}

TEST(Cli, HelpVersionAndUsageErrors) {
  TempDir dir;
  EXPECT_EQ(pitlab(dir, "--help").code, 0);
  const Result v = pitlab(dir, "--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_THAT(v.out, ::testing::HasSubstr("pitlab 0."));
  EXPECT_EQ(pitlab(dir, "").code, 2);
  EXPECT_EQ(pitlab(dir, "frobnicate").code, 2);
  EXPECT_EQ(pitlab(dir, "info").code, 2);  // missing FILE
  EXPECT_EQ(pitlab(dir, "--log-level loud info x.ply").code, 2);
}

TEST(Cli, InfoOnCloudCompareFile) {
  TempDir dir;
  const Result r = pitlab(dir, "info " + test::data_path("cc_binary.ply").string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("points: 500"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("PLY binary_little_endian"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("colours"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("field:  scalar_Scalar_field (float) [0, 249.5]"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("frame:  unknown"));
}

TEST(Cli, ConvertBetweenFormatsAndFrames) {
  TempDir dir;
  PointCloud c;
  c.frame = Frame::enu({39.13, 27.58, 250.0});
  c.positions = {{0, 0, 0}, {100, 200, 10}};
  write_cloud(dir / "in.ply", c);
  Result r = pitlab(dir, "convert " + (dir / "in.ply").string() + " " + (dir / "out.csv").string() + " --to UTM35N");
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud u = read_cloud(dir / "out.csv");
  EXPECT_EQ(u.frame, Frame::utm(35, true));
  EXPECT_NEAR(u.positions[0].z(), 250.0, 1e-6);  // ellipsoidal height of the anchor
  r = pitlab(dir, "convert " + (dir / "out.csv").string() + " " + (dir / "back.ply").string() +
                      " --ascii --to 'ENU(39.13,27.58,250)'");
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud b = read_cloud(dir / "back.ply");
  EXPECT_LT((b.positions[1] - c.positions[1]).norm(), 1e-6);
  const Result info = pitlab(dir, "info " + (dir / "back.ply").string());
  EXPECT_THAT(info.out, ::testing::HasSubstr("frame:  ENU(39.13,27.58,250)"));
}

TEST(CliBadInput, EachFailsWithOneLineAndLeavesNoOutput) {
  TempDir dir;
  expect_one_line_error(pitlab(dir, "info " + (dir / "missing.ply").string()), {"missing.ply", "no such file"});

  test::write_file(dir / "trunc.ply",
                   "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\nproperty float y\n"
                   "property float z\nend_header\n" + std::string(50, '\0'));
  expect_one_line_error(pitlab(dir, "convert " + (dir / "trunc.ply").string() + " " + (dir / "o1.ply").string()),
                        {"trunc.ply", "4 of the 10 vertices"});

  test::write_file(dir / "bad.csv", "x,y,z\n1,2,3\n4,x5,6\n");
  expect_one_line_error(pitlab(dir, "convert " + (dir / "bad.csv").string() + " " + (dir / "o2.ply").string()),
                        {"bad.csv:3:3", "'x5' is not a number"});

  test::write_file(dir / "nan.csv", "x,y,z\n1,2,3\n4,nan,6\n");
  expect_one_line_error(pitlab(dir, "convert " + (dir / "nan.csv").string() + " " + (dir / "o3.ply").string()),
                        {"nan.csv:3", "NaN"});
  EXPECT_EQ(pitlab(dir, "convert --drop-invalid " + (dir / "nan.csv").string() + " " + (dir / "o4.ply").string()).code, 0);

  expect_one_line_error(pitlab(dir, "convert " + (dir / "nan.csv").string() + " " + (dir / "o5.ply").string() + " --to Mars"),
                        {"--to", "unknown frame 'Mars'"});
  expect_one_line_error(pitlab(dir, "info --frame 'ENU(1,2)' " + (dir / "nan.csv").string()), {"--frame"});
  // info refuses what convert refuses (issue 28), and describes the rest with --drop-invalid.
  expect_one_line_error(pitlab(dir, "info " + (dir / "nan.csv").string()), {"nan.csv:3", "NaN"});
  const Result dropped = pitlab(dir, "info --drop-invalid " + (dir / "nan.csv").string());
  EXPECT_EQ(dropped.code, 0) << dropped.err;
  EXPECT_THAT(dropped.out, ::testing::HasSubstr("points: 1"));

  test::write_file(dir / "gcp.csv", "id,role,x,y,z,sx,sy,sz\nA,control,1,2,3,0,0,0\nA,check,1,2,3,0,0,0\n");
  expect_one_line_error(pitlab(dir, "info " + (dir / "gcp.csv").string()), {"gcp.csv:3:1", "duplicate id 'A'"});

  test::write_file(dir / "nocrs.tif", "II*\0");
  expect_one_line_error(pitlab(dir, "info " + (dir / "nocrs.tif").string()), {"nocrs.tif"});
  test::write_file(dir / "empty.tif", "");
  expect_one_line_error(pitlab(dir, "info " + (dir / "empty.tif").string()), {"empty.tif", "not a readable raster: "});
  EXPECT_THAT(pitlab(dir, "info " + (dir / "empty.tif").string()).err, ::testing::Not(::testing::EndsWith("raster: \n")));

  // Nothing but the inputs (and the one successful output) is in the directory.
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"bad.csv", "empty.tif", "gcp.csv", "nan.csv", "nocrs.tif", "o4.ply", "trunc.ply"}));
}

// UTM frames fix their zone and hemisphere (issue 28): a point 5.5 km south of the equator written
// in UTM30N has a negative northing that reads back to the same latitude (it was written with the
// southern false northing and could not be read back); points that zone or hemisphere cannot hold
// are one line naming the file and the point, and nothing is written.
TEST(CliBadInput, UtmOutsideItsRangeIsRefused) {
  TempDir dir;
  test::write_file(dir / "equator.csv", "# frame: WGS84\nx,y,z\n-3.0,-0.05,10\n");
  Result r = pitlab(dir, fmt::format("convert {0}/equator.csv {0}/n.csv --to UTM30N", dir.path().string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud n = read_cloud(dir / "n.csv");
  // On the central meridian (3 W is zone 30's) the northing is 0.9996 times the meridian arc, whose
  // rate at the equator is a (1 - e^2) = 6,335,439.3 m per radian (WGS84): 0.05 degrees -> -5,526.50 m
  // (the arc's next term, in phi^3, is below a micrometre here).
  EXPECT_NEAR(n.positions[0].y(), -5526.50, 0.01);
  EXPECT_NEAR(n.positions[0].x(), 500000.0, 1e-6);
  r = pitlab(dir, fmt::format("convert {0}/n.csv {0}/back.csv --to WGS84", dir.path().string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(read_cloud(dir / "back.csv").positions[0].y(), -0.05, 1e-9);

  // Further south the northing continues below zero (GeographicLib: to -9,100 km in a northern
  // zone) and still reads back; at 85 S (beyond UTM's 80 S, UPS's domain) there is none.
  test::write_file(dir / "south.csv", "# frame: WGS84\nx,y,z\n-3.0,10.0,1\n-3.0,-33.9,10\n");
  r = pitlab(dir, fmt::format("convert {0}/south.csv {0}/s.csv --to UTM30N", dir.path().string()));
  ASSERT_EQ(r.code, 0) << r.err;
  r = pitlab(dir, fmt::format("convert {0}/s.csv {0}/s_back.csv --to WGS84", dir.path().string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(read_cloud(dir / "s_back.csv").positions[1].y(), -33.9, 1e-9);
  test::write_file(dir / "pole.csv", "# frame: WGS84\nx,y,z\n-3.0,10.0,1\n-3.0,-85.0,10\n");
  expect_one_line_error(pitlab(dir, fmt::format("convert {0}/pole.csv {0}/o1.csv --to UTM30N", dir.path().string())),
                        {"pole.csv", "point 2", "cannot be converted to UTM30N", "no UTM coordinates in zone 30"});
  test::write_file(dir / "east.csv", "# frame: WGS84\nx,y,z\n60.0,40.0,1\n");
  expect_one_line_error(pitlab(dir, fmt::format("convert {0}/east.csv {0}/o2.csv --to UTM30N", dir.path().string())),
                        {"east.csv", "point 1", "in zone 30"});
  test::write_file(dir / "far.csv", "# frame: UTM30N\nx,y,z\n500000,20000000,1\n");
  expect_one_line_error(pitlab(dir, fmt::format("convert {0}/far.csv {0}/o3.csv --to WGS84", dir.path().string())),
                        {"far.csv", "point 1", "not a UTM 30N coordinate"});
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"back.csv", "east.csv", "equator.csv", "far.csv", "n.csv", "pole.csv", "s.csv",
                                                     "s_back.csv", "south.csv"}));
}

// Bad input to reconstruct: each is one line naming the file or the option, and no model is written
// (progress lines are info-level: off here).
TEST(CliBadInput, ReconstructNamesTheProblem) {
  TempDir dir;
  const std::string imgs = (dir / "imgs").string(), out = " -o " + (dir / "out").string();
  expect_one_line_error(pitlab(dir, "--log-level warn reconstruct " + imgs + " --camera dji_fc6310s" + out), {"imgs", "not a folder"});
  std::filesystem::create_directories(dir / "imgs");
  cv::Mat flat(200, 300, CV_8UC1, cv::Scalar(120)), noise(200, 300, CV_8UC1);
  cv::randu(noise, 0, 255);
  cv::imwrite((dir / "imgs/a.png").string(), flat);
  expect_one_line_error(pitlab(dir, "--log-level warn reconstruct " + imgs + " --camera dji_fc6310s" + out), {"at least 2 images, got 1"});
  cv::imwrite((dir / "imgs/b.png").string(), noise);
  expect_one_line_error(pitlab(dir, "--log-level warn reconstruct " + imgs + " --camera dji_fc6310s" + out), {"a.png", "no features found"});
  expect_one_line_error(pitlab(dir, "--log-level warn reconstruct " + imgs + " --camera video_640" + out), {"--camera", "do not fit"});
  expect_one_line_error(pitlab(dir, "--log-level warn reconstruct " + imgs + " --camera hasselblad" + out), {"--camera", "'hasselblad'"});
  test::write_file(dir / "imgs/c.jpg", "not a jpeg");
  test::write_file(dir / "list.csv", "name\nb.png\nc.jpg\n");
  expect_one_line_error(pitlab(dir, "--log-level warn reconstruct " + imgs + " --images-csv " + (dir / "list.csv").string() + " --camera dji_fc6310s" + out),
                        {"c.jpg", "not an image"});
  test::write_file(dir / "list2.csv", "name\nb.png\nd.png\n");
  expect_one_line_error(pitlab(dir, "--log-level warn reconstruct " + imgs + " --images-csv " + (dir / "list2.csv").string() + " --camera dji_fc6310s" + out),
                        {"list2.csv", "'d.png' is not in"});
  test::write_file(dir / "list3.csv", "# frame: ENU(47,19,100)\nname,x_m,y_m,z_m\nb.png,1,2,nan\n");
  expect_one_line_error(pitlab(dir, "--log-level warn reconstruct " + imgs + " --images-csv " + (dir / "list3.csv").string() + " --camera dji_fc6310s" + out),
                        {"list3.csv:3", "z_m"});
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "reconstruction.json"));
}

// Cross-check with a peer: CloudCompare (Debian `cloudcompare`, installed by
// `scripts/install-deps --peers`) must read pitlab's binary PLY back with colours and fields.
TEST(Peer, CloudCompareReadsPitlabPly) {
  if (std::system("command -v CloudCompare >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "CloudCompare not installed (scripts/install-deps --peers)";
  TempDir dir;
  ASSERT_EQ(pitlab(dir, "convert " + test::data_path("cc_binary.ply").string() + " " + (dir / "ours.ply").string()).code, 0);
  const std::string cmd = "cd " + dir.path().string() +
                          " && QT_QPA_PLATFORM=offscreen CloudCompare -SILENT -AUTO_SAVE OFF -O ours.ply -C_EXPORT_FMT ASC"
                          " -SAVE_CLOUDS FILE back.asc >cc.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_file(dir / "cc.log");
  std::istringstream in(test::read_file(dir / "back.asc"));
  double x, y, z, r, g, b, s;
  ASSERT_TRUE(in >> x >> y >> z >> r >> g >> b >> s);
  // First line of cc_in.txt: 1.3436 4.2372 1.0320 33 211 128 0.00 (float32 in the PLY).
  EXPECT_NEAR(x, 1.3436, 1e-6);
  EXPECT_NEAR(z, 1.0320, 1e-6);
  EXPECT_EQ(g, 211);
  EXPECT_EQ(s, 0.0);
}

TEST(Cli, SceneBuildWritesTruthFiles) {
  TempDir dir;
  const std::string scene = std::string(PITLAB_SOURCE_DIR) + "/scenes/pool.yaml";
  const Result r = pitlab(dir, "scene build " + scene + " -o " + (dir / "pool").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("pool_below_deck = 500.000000 m^3"));  // 25 x 12.5 x (1.2 + 2.0) / 2
  for (const char* f : {"truth.json", "mesh.ply", "dsm.tif", "mask.geojson", "targets.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir / "pool" / f)) << f;
  const Result info = pitlab(dir, "info " + (dir / "pool" / "dsm.tif").string());
  EXPECT_THAT(info.out, ::testing::HasSubstr("350 x 225 cells"));
}

TEST(CliBadInput, BadSceneWritesNothing) {
  TempDir dir;
  test::write_file(dir / "bad.yaml", "name: p\nanchor: {lat_deg: 47, lon_deg: 19, h_m: 100}\npool:\n  length_m: 25\n  colour: blue\n");
  expect_one_line_error(pitlab(dir, "scene build " + (dir / "bad.yaml").string() + " -o " + (dir / "out").string()),
                        {"bad.yaml:5:3", "pool.colour", "unknown key"});
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  expect_one_line_error(pitlab(dir, "scene info " + (dir / "none.yaml").string()), {"none.yaml", "no such file"});
}

TEST(Cli, FlyPlanOnlyPrintsThePlan) {
  TempDir dir;
  const std::string src = PITLAB_SOURCE_DIR;
  const Result r = pitlab(dir, "fly " + src + "/scenes/pool.yaml " + src + "/flights/pool_rtk.yaml -o " + (dir / "f").string() +
                                   " --plan-only");
  ASSERT_EQ(r.code, 0) << r.err;
  // 35 m x 22.5 m deck; 30 m AGL: swath 44.96 m, footprint 29.97 m; 70 % side -> 13.49 m, 4 lines
  // over 35 m; 80 % forward -> 5.99 m, 10 exposures over 22.5 m + one footprint.
  EXPECT_THAT(r.out, ::testing::HasSubstr("40 images on 4 lines, 13.5 m spacing, 5.99 m between exposures"));
  EXPECT_TRUE(std::filesystem::exists(dir / "f" / "plan.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "f" / "images"));
  // The fast path: a cloud at one point per 2 x 2 rendered pixels of 4.11 cm, about 148 per m^2
  // over the 787.5 m^2 deck and basin (the lawn around them is sampled too, and not counted).
  const Result rc = pitlab(dir, "fly " + src + "/scenes/pool.yaml " + src + "/flights/pool_rtk.yaml -o " + (dir / "f").string() +
                                    " --raycast");
  ASSERT_EQ(rc.code, 0) << rc.err;
  const PointCloud cloud = read_cloud(dir / "f" / "raycast.ply");
  const auto inside = std::count_if(cloud.positions.begin(), cloud.positions.end(),
                                    [](const Eigen::Vector3d& p) { return std::abs(p.x()) <= 17.5 && std::abs(p.y()) <= 11.25; });
  EXPECT_NEAR(static_cast<double>(inside) / 787.5, 1.0 / (0.0822 * 0.0822), 10.0);
  EXPECT_NE(cloud.field("sigma_depth_m"), nullptr);
}

// A small flight through the real povray: the dataset is complete, and a second run renders
// nothing (content-hashed cache).
TEST(Cli, FlyRendersADatasetAndCachesIt) {
  TempDir dir;
  const std::string src = PITLAB_SOURCE_DIR;
  test::write_file(dir / "tiny.yaml",
                   "name: tiny\nseed: 3\ncamera: {preset: dji_fc6310s, scale: 0.04}\n"
                   "plan: {altitude_agl_m: 30, forward_overlap: 0.6, side_overlap: 0.3}\nrender: {antialias: -1}\n");
  const std::string args = "fly " + src + "/scenes/pool.yaml " + (dir / "tiny.yaml").string() + " -o " + (dir / "f").string();
  const Result r = pitlab(dir, args);
  ASSERT_EQ(r.code, 0) << r.err;
  // 30 % side overlap: 31.47 m spacing, ceil(35 / 31.47) + 1 = 3 lines; 60 % forward: 11.99 m,
  // ceil((22.5 + 29.97) / 11.99) + 1 = 6 exposures per line.
  EXPECT_THAT(r.out, ::testing::HasSubstr("18 images on 3 lines"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("18 rendered, 0 from cache"));
  for (const char* f : {"images/IMG_0001.jpg", "images/IMG_0018.jpg", "images.csv", "gcps.csv", "gcp_list.txt", "checkpoints.txt",
                        "truth/poses.json", "truth/targets.csv", "flight.json", "plan.json", "scene/truth.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "f" / f)) << f;
  const std::string csv = test::read_file(dir / "f" / "images.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3 + 18);  // 2 comments, a header, 18 images
  EXPECT_THAT(test::read_file(dir / "f" / "gcp_list.txt"), ::testing::StartsWith("EPSG:32634\n"));  // Budapest: UTM 34N
  EXPECT_THAT(pitlab(dir, args).out, ::testing::HasSubstr("0 rendered, 18 from cache"));
}

TEST(Cli, FlyVideoPlan) {
  TempDir dir;
  const std::string src = PITLAB_SOURCE_DIR;
  const Result r = pitlab(dir, "fly " + src + "/scenes/rock_face.yaml " + src + "/flights/rock_face_video.yaml -o " +
                                   (dir / "v").string() + " --plan-only");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("289 frames at 12 fps over 24.0 m"));  // 24 m at 1 m/s, 12 fps
}

// A scan from the deck without range noise: every point lies on the pool's surface (deck at 0,
// floor 1.2-2.0 m down) up to the angular noise (0.0005 degrees: 5 sigma is 2 mm at 45 m).
TEST(Cli, ScanWritesACloudOfTheSurface) {
  TempDir dir;
  const std::string src = PITLAB_SOURCE_DIR;
  const Result r = pitlab(dir, "scan " + src + "/scenes/pool.yaml --station=-16,-10,1.6 --step-deg 0.5 --sigma-range-m 0 -o " +
                                   (dir / "scan.ply").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud c = read_cloud(dir / "scan.ply");
  ASSERT_GT(c.size(), 10000u);
  for (const auto& p : c.positions) ASSERT_TRUE(p.z() > -2.0 - 2e-3 && p.z() < 2e-3) << p.transpose();
  const Result bad = pitlab(dir, "scan " + src + "/scenes/pool.yaml --station 1,2 -o " + (dir / "s.ply").string());
  EXPECT_EQ(bad.code, 2);  // a usage error
  EXPECT_THAT(bad.err, ::testing::HasSubstr("--station"));
  EXPECT_FALSE(std::filesystem::exists(dir / "s.ply"));
}

TEST(CliBadInput, FlyWithoutPovRayNamesIt) {
  TempDir dir;
  const std::string src = PITLAB_SOURCE_DIR;
  test::write_file(dir / "tiny.yaml", "name: tiny\ncamera: {preset: dji_fc6310s, scale: 0.04}\nplan: {altitude_agl_m: 30}\n");
  // A PATH without povray hides it from the shell that runs it.
  const std::string cmd = "env PATH=/nonexistent " + std::string(PITLAB_EXE) + " fly " + src + "/scenes/pool.yaml " +
                          (dir / "tiny.yaml").string() + " -o " + (dir / "g").string() + " >/dev/null 2>" + (dir / "err").string();
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_THAT(test::read_file(dir / "err"), ::testing::HasSubstr("POV-Ray (the povray program) is not installed"));
  EXPECT_FALSE(std::filesystem::exists(dir / "g" / "images"));
}

// Pairs related by a pure shift of (100, -50, 10) m, one target 30 cm off: data snooping names it.
TEST(Cli, HelmertEstimateAndAccuracy) {
  TempDir dir;
  std::string csv = "id,src_x,src_y,src_z,dst_x,dst_y,dst_z,dst_sx,dst_sy,dst_sz\n";
  const double pts[8][3] = {{-200, -150, 3}, {180, -120, -5}, {150, 140, 8}, {-170, 130, -2}, {0, 0, 12}, {60, -40, -9}, {-90, 50, 4},
                            {120, 20, 0}};
  const double noise[8] = {0.01, -0.02, 0.015, -0.005, 0.0, 0.02, -0.01, 0.005};
  for (int i = 0; i < 8; ++i)
    csv += fmt::format("G{},{},{},{},{},{},{},0.025,0.025,0.05\n", i + 1, pts[i][0], pts[i][1], pts[i][2],
                       pts[i][0] + 100 + noise[i] + (i == 2 ? 0.3 : 0.0), pts[i][1] - 50 - noise[7 - i], pts[i][2] + 10 + noise[i]);
  test::write_file(dir / "pairs.csv", csv);
  const Result r = pitlab(dir, "helmert estimate " + (dir / "pairs.csv").string() + " --snoop");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("rejected:   G3"));
  EXPECT_THAT(r.out, ::testing::HasSubstr("position vector (EPSG 1033)"));
  expect_one_line_error(pitlab(dir, "helmert estimate " + (dir / "none.csv").string()), {"none.csv"});
  test::write_file(dir / "two.csv", "id,src_x,src_y,src_z,dst_x,dst_y,dst_z\nA,0,0,0,1,1,1\nB,1,0,0,2,1,1\n");
  expect_one_line_error(pitlab(dir, "helmert estimate " + (dir / "two.csv").string()), {"two.csv", "at least 3 point pairs"});
  // Issue 28: a point paired twice is refused; a 4-parameter fit of pairs that hold a 0.1 % scale
  // (up to 25 cm over these points, against 2.5-5 cm sigmas) warns that the model does not fit; the
  // help states the CSV's columns itself.
  test::write_file(dir / "dup.csv", "id,src_x,src_y,src_z,dst_x,dst_y,dst_z\nA,0,0,0,1,1,1\nB,1,0,0,2,1,1\nC,0,1,0,1,2,1\nA,1,1,0,2,2,1\n");
  expect_one_line_error(pitlab(dir, "helmert estimate " + (dir / "dup.csv").string()), {"dup.csv:5:1", "duplicate id 'A' (first on line 2)"});
  std::string scaled = "id,src_x,src_y,src_z,dst_x,dst_y,dst_z,dst_sx,dst_sy,dst_sz\n";
  for (int i = 0; i < 8; ++i)
    scaled += fmt::format("G{},{},{},{},{},{},{},0.025,0.025,0.05\n", i + 1, pts[i][0], pts[i][1], pts[i][2], 1.001 * pts[i][0] + noise[i],
                          1.001 * pts[i][1] - noise[7 - i], 1.001 * pts[i][2] + noise[i]);
  test::write_file(dir / "scaled.csv", scaled);
  const Result four = pitlab(dir, "helmert estimate --parameters 4 " + (dir / "scaled.csv").string());
  EXPECT_EQ(four.code, 0) << four.err;
  EXPECT_THAT(four.err, ::testing::HasSubstr("the model does not fit the data"));
  const Result seven = pitlab(dir, "helmert estimate " + (dir / "scaled.csv").string());
  EXPECT_EQ(seven.code, 0) << seven.err;
  EXPECT_THAT(seven.err, ::testing::Not(::testing::HasSubstr("does not fit")));
  EXPECT_THAT(pitlab(dir, "helmert estimate --help").out, ::testing::HasSubstr("src_sx, src_sy, src_sz"));
  // An option's bad value names the option, not a placeholder.
  const Result res = pitlab(dir, "dem " + (dir / "pairs.csv").string() + " --res 0 -o " + (dir / "d.tif").string());
  EXPECT_NE(res.code, 0);
  EXPECT_THAT(res.err, ::testing::HasSubstr("--res"));
  EXPECT_THAT(res.err, ::testing::Not(::testing::HasSubstr("<input>")));

  // Accuracy: check points 1 cm east of their surveyed positions everywhere.
  test::write_file(dir / "truth.csv", "id,role,x,y,z,sx,sy,sz\nG1,control,0,0,0,0,0,0\nC1,check,10,0,0,0,0,0\nC2,check,0,10,1,0,0,0\n");
  test::write_file(dir / "est.csv", "id,role,x,y,z,sx,sy,sz\nG1,control,0,0,0,0,0,0\nC1,check,10.01,0,0,0,0,0\nC2,check,0.01,10,1,0,0,0\n");
  const Result a = pitlab(dir, "accuracy --gcps " + (dir / "truth.csv").string() + " --model " + (dir / "est.csv").string());
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_THAT(a.out, ::testing::HasSubstr("check points (2 points)"));
  EXPECT_THAT(a.out, ::testing::HasSubstr("RMSE_H 0.0100 m"));
  EXPECT_THAT(a.out, ::testing::HasSubstr("fewer than the 30"));
  // The same estimates in another frame: an ENU frame 10 m higher at the same latitude and
  // longitude has the same axes, so every z is 10 m less; conversion goes through ECEF.
  test::write_file(dir / "truth_enu.csv", "# frame: ENU(39.13,27.58,250)\n" + test::read_file(dir / "truth.csv"));
  test::write_file(dir / "est_enu.csv", "# frame: ENU(39.13,27.58,260)\nid,role,x,y,z,sx,sy,sz\nG1,control,0,0,-10,0,0,0\n"
                                        "C1,check,10.01,0,-10,0,0,0\nC2,check,0.01,10,-9,0,0,0\n");
  const Result u = pitlab(dir, "accuracy --gcps " + (dir / "truth_enu.csv").string() + " --model " + (dir / "est_enu.csv").string());
  ASSERT_EQ(u.code, 0) << u.err;
  EXPECT_THAT(u.out, ::testing::HasSubstr("RMSE_H 0.0100 m"));
  EXPECT_THAT(u.out, ::testing::HasSubstr("RMSE_3D 0.0100 m"));
  expect_one_line_error(pitlab(dir, "accuracy --gcps " + (dir / "truth_enu.csv").string() + " --model " + (dir / "est.csv").string()),
                        {"est.csv", "no frame stated"});
  test::write_file(dir / "short.csv", "id,role,x,y,z,sx,sy,sz\nG1,control,0,0,0,0,0,0\n");
  expect_one_line_error(pitlab(dir, "accuracy --gcps " + (dir / "truth.csv").string() + " --model " + (dir / "short.csv").string()),
                        {"short.csv", "no estimate for check point C1"});
}

// georef with GCPs in UTM: the work frame is ENU at the first GCP (GeographicLib through
// core/frame.hpp), the estimates come back in UTM. A free network (the true nadir block moved by a
// known similarity) written as a COLMAP model, exact target projections and exact surveyed
// coordinates: the check point must come back to its surveyed UTM position within 1 mm (only
// rounding in the files remains), whichever method.
TEST(Cli, GeorefWithUtmGcps) {
  TempDir dir;
  const Frame enu = Frame::enu({47.5, 19.0, 110.0}), utm = Frame::utm_for({47.5, 19.0, 110.0});
  Camera cam;
  cam.width_px = 1000, cam.height_px = 750, cam.fx_px = cam.fy_px = 900, cam.cx_px = 499.5, cam.cy_px = 374.5;
  const Eigen::Matrix3d rs = Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.1, 0.2, 1).normalized()).toRotationMatrix();
  const double ss = 0.25;
  const Eigen::Vector3d ts(5, -3, 2);
  std::string images = "";
  std::vector<Pose> truth;
  for (int k = 0; k < 8; ++k) {
    Pose p;
    p.world_from_cam << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    p.centre = {(k % 4) * 10.0, (k / 4) * 15.0, 50.0};
    truth.push_back(p);
    const Eigen::Matrix3d r = (rs * p.world_from_cam).transpose();  // cam from free world
    const Eigen::Quaterniond q(r);
    const Eigen::Vector3d t = -r * (ss * (rs * p.centre) + ts);
    images += fmt::format("{} {:.15g} {:.15g} {:.15g} {:.15g} {:.15g} {:.15g} {:.15g} 1 img{}.jpg\n\n", k + 1, q.w(), q.x(), q.y(), q.z(), t.x(),
                          t.y(), t.z(), k);
  }
  std::filesystem::create_directories(dir / "rec/colmap");
  test::write_file(dir / "rec/colmap/cameras.txt", "1 PINHOLE 1000 750 900 900 500 375\n");
  test::write_file(dir / "rec/colmap/images.txt", images);
  const std::vector<std::pair<std::string, Eigen::Vector3d>> targets{
      {"G1", {-5, -5, 0.2}}, {"G2", {35, -4, -0.3}}, {"G3", {34, 20, 0.5}}, {"G4", {-4, 19, 0.0}}, {"C1", {15, 8, 0.4}}};
  std::string obs = "id,image,x_px,y_px\n", gcps = "# frame: " + utm.to_string() + "\nid,role,x,y,z,sx,sy,sz\n";
  const FrameConverter to_utm(enu, utm);
  for (const auto& [id, x] : targets) {
    for (int k = 0; k < 8; ++k)
      if (const auto px = cam.project(truth[static_cast<std::size_t>(k)].cam_from_world_point(x)); px && cam.in_image(*px))
        obs += fmt::format("{},img{}.jpg,{:.4f},{:.4f}\n", id, k, px->x(), px->y());
    const Eigen::Vector3d u = to_utm(x);
    gcps += fmt::format("{},{},{:.4f},{:.4f},{:.4f},0.02,0.02,0.04\n", id, id[0] == 'C' ? "check" : "control", u.x(), u.y(), u.z());
  }
  test::write_file(dir / "rec/targets.csv", obs);
  test::write_file(dir / "gcps.csv", gcps);
  for (const std::string method : {"helmert", "gcp-ba"}) {
    const Result r = pitlab(dir, "--log-level warn georef " + (dir / "rec").string() + " --gcps " + (dir / "gcps.csv").string() + " --method " +
                                     method + " -o " + (dir / method).string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_THAT(r.out, ::testing::HasSubstr("check:   1 points"));
    const GcpSet est = read_gcp_csv(dir / method / "targets_estimated_utm.csv"), in = read_gcp_csv(dir / "gcps.csv");
    EXPECT_EQ(est.frame, utm);
    EXPECT_LT((est.find("C1")->position - in.find("C1")->position).norm(), 1e-3) << method;
  }
  // The same marks as OpenDroneMap writes them (gcp_list.txt: a CRS line, then geo x y z, pixel x y
  // from the image's corner, image, name), and as a CSV in the corner convention: the same check point.
  std::string odm = "EPSG:" + std::to_string(utm.epsg()) + "\n", corner = "# pixels: corner\nimage,id,y_px,x_px\n";
  {
    CsvReader csv(dir / "rec/targets.csv", ',');
    csv.next();
    while (csv.next()) {
      const auto& f = csv.fields();
      const double x = csv.number(2, "x"), y = csv.number(3, "y");
      odm += fmt::format("0 0 0 {:.4f} {:.4f} {} {}\n", x + 0.5, y + 0.5, f[1], f[0]);
      corner += fmt::format("{},{},{:.4f},{:.4f}\n", f[1], f[0], y + 0.5, x + 0.5);  // columns by name, in another order
    }
  }
  test::write_file(dir / "gcp_list.txt", odm);
  test::write_file(dir / "corner.csv", corner);
  for (const std::string& marks : {"--marks " + (dir / "gcp_list.txt").string(), "--targets " + (dir / "corner.csv").string()}) {
    const Result r = pitlab(dir, "--log-level warn georef " + (dir / "rec").string() + " --gcps " + (dir / "gcps.csv").string() + " " + marks +
                                     " -o " + (dir / "m").string());
    ASSERT_EQ(r.code, 0) << r.err;
    const GcpSet est = read_gcp_csv(dir / "m/targets_estimated_utm.csv"), in = read_gcp_csv(dir / "gcps.csv");
    EXPECT_LT((est.find("C1")->position - in.find("C1")->position).norm(), 1e-3) << marks;
  }
  // A mark in an image the reconstruction does not have (a typo) names the line; one naming a
  // target the GCP file lacks names it.
  test::write_file(dir / "typo.txt", odm + "0 0 0 10 10 img09.jpg G1\n");
  expect_one_line_error(pitlab(dir, "georef " + (dir / "rec").string() + " --gcps " + (dir / "gcps.csv").string() + " --marks " +
                                        (dir / "typo.txt").string() + " -o " + (dir / "x").string()),
                        {"typo.txt:", "img09.jpg"});
  test::write_file(dir / "short.txt", odm + "0 0 0 10 10 img0.jpg\n");
  expect_one_line_error(pitlab(dir, "georef " + (dir / "rec").string() + " --gcps " + (dir / "gcps.csv").string() + " --marks " +
                                        (dir / "short.txt").string() + " -o " + (dir / "x").string()),
                        {"short.txt:", "gcp_name"});
  // The images' weight in GCP-BA: a sigma > 0 in pixels or auto, anything else named.
  for (const char* bad : {"0", "-1", "fast"})
    expect_one_line_error(pitlab(dir, "georef " + (dir / "rec").string() + " --gcps " + (dir / "gcps.csv").string() + " --method gcp-ba --image-sigma " +
                                          bad + " -o " + (dir / "x").string()),
                          {"--image-sigma", bad});
  const Result reweighted = pitlab(dir, "--log-level warn georef " + (dir / "rec").string() + " --gcps " + (dir / "gcps.csv").string() +
                                            " --method gcp-ba --image-sigma auto -o " + (dir / "auto").string());
  ASSERT_EQ(reweighted.code, 0) << reweighted.err;
  // This block of 24 exact observations cannot state a datum (its normal matrix is singular): no
  // `datum` then, and the control's datum sigma instead.
  const auto gj = test::read_json_file(dir / "auto/georef.json");
  EXPECT_FALSE(gj.contains("datum"));
  EXPECT_THAT(gj["datum_sigma_definition"].get<std::string>(), ::testing::HasSubstr("control points' survey sigmas"));
  test::write_file(dir / "rec/targets.csv", obs + "G9,img0.jpg,1,1\n");
  expect_one_line_error(pitlab(dir, "georef " + (dir / "rec").string() + " --gcps " + (dir / "gcps.csv").string() + " -o " + (dir / "x").string()),
                        {"G9"});
}

TEST(CliBadInput, BadFlightWritesNothing) {
  TempDir dir;
  const std::string src = PITLAB_SOURCE_DIR;
  test::write_file(dir / "bad.yaml", "name: x\ncamera: {preset: dji_fc6310s}\nplan: {altitude_agl_m: 30, forward_overlap: 0.97}\n");
  expect_one_line_error(pitlab(dir, "fly " + src + "/scenes/pool.yaml " + (dir / "bad.yaml").string() + " -o " + (dir / "f").string()),
                        {"bad.yaml:3:", "plan.forward_overlap", "< 0.95"});
  EXPECT_FALSE(std::filesystem::exists(dir / "f"));
  test::write_file(dir / "cam.yaml", "name: x\ncamera: {preset: gopro}\nplan: {altitude_agl_m: 30}\n");
  expect_one_line_error(pitlab(dir, "fly " + src + "/scenes/pool.yaml " + (dir / "cam.yaml").string() + " -o " + (dir / "f").string()),
                        {"camera.preset", "unknown camera preset"});
}

// Two epochs of an analytic surface z = 2 sin(x / 15) cos(y / 11) on 100 m x 100 m, 40,000 points
// each with 2 cm noise; the second has a 20 m x 16 m x 2 m box cut (640 m^3) and is misregistered
// by 0.8 degrees about z and (0.7, -0.4, 0.3) m.
Similarity3 cli_misregistration() {
  return Similarity3::rigid(Eigen::AngleAxisd(0.8 * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {0.7, -0.4, 0.3});
}
void write_epoch(const std::filesystem::path& path, bool cut, std::uint64_t seed, double shift_x = 0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-50, 50);
  std::normal_distribution<double> n(0, 0.02);
  PointCloud c;
  c.frame = Frame::enu({47.5, 19.04, 110});
  for (int i = 0; i < 40000; ++i) {
    const double x = u(rng), y = u(rng);
    double z = 2 * std::sin(x / 15) * std::cos(y / 11) + n(rng);
    if (cut && std::abs(x - 10) < 10 && std::abs(y + 5) < 8) z -= 2.0;
    c.positions.emplace_back(x + shift_x, y, z);
  }
  if (cut)
    for (auto& p : c.positions) p = cli_misregistration() * p;
  write_cloud(path, c);
}

// --plane-outside: the reference plane surveyed with the surface (seed 000 measured its pool
// against its own deck). A deck at exactly z = 0.3 m around a 4 x 4 m pit: the median of the
// cells outside the pit's polygon is 0.3 m to rounding, and the volume is the one an explicit
// --plane 0.3 gives; without --plane it is an error.
TEST(Cli, VolumeAgainstAPlaneSurveyedOutsideAPolygon) {
  TempDir dir;
  PointCloud c;
  c.frame = Frame::enu({47.5, 19.04, 110});
  for (double x = -10; x <= 10; x += 0.25)
    for (double y = -10; y <= 10; y += 0.25) c.positions.emplace_back(x, y, std::abs(x) < 2 && std::abs(y) < 2 ? -0.7 : 0.3);
  write_cloud(dir / "deck.ply", c);
  test::write_file(dir / "pit.csv", "# frame: ENU(47.5,19.04,110)\nx,y\n-2.5,-2.5\n2.5,-2.5\n2.5,2.5\n-2.5,2.5\n");
  const std::string d = dir.path().string();
  Result r = pitlab(dir, fmt::format("dem {0}/deck.ply --res 0.5 -o {0}/deck.tif", d));
  ASSERT_EQ(r.code, 0) << r.err;
  r = pitlab(dir, fmt::format("volume --after {0}/deck.tif --plane 0 --plane-outside {0}/pit.csv -o {0}/v1", d));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto v1 = nlohmann::json::parse(test::read_file(dir / "v1/volume.json"));
  EXPECT_NEAR(v1["inputs"]["plane_m"].get<double>(), 0.3, 1e-9);
  r = pitlab(dir, fmt::format("volume --after {0}/deck.tif --plane 0.3 -o {0}/v2", d));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto v2 = nlohmann::json::parse(test::read_file(dir / "v2/volume.json"));
  EXPECT_NEAR(v1["net_m3"].get<double>(), v2["net_m3"].get<double>(), 1e-6);
  EXPECT_NEAR(v1["net_m3"].get<double>(), -16.0, 3.0);  // the pit's 4 x 4 x 1 m, its walls smeared over a cell
  expect_one_line_error(pitlab(dir, fmt::format("--log-level warn volume --after {0}/deck.tif --before {0}/deck.tif --plane-outside {0}/pit.csv -o {0}/v3", d)),
                        {"--plane-outside needs --plane"});
  // The pit's cells without data (its points removed: the 10 x 10 cells of 0.5 m between the
  // nearest points left, 6.25 % of the 20 x 20 m deck): the volume misses the pit and says so, in its
  // record and on the console; a user who accepts 90 % coverage gets no flag.
  PointCloud holed = c;
  holed.positions.clear();
  for (const auto& p : c.positions)
    if (!(std::abs(p.x()) < 2.6 && std::abs(p.y()) < 2.6)) holed.positions.push_back(p);
  write_cloud(dir / "holed.ply", holed);
  r = pitlab(dir, fmt::format("dem {0}/holed.ply --res 0.5 --max-edge 1 -o {0}/holed.tif", d));
  ASSERT_EQ(r.code, 0) << r.err;
  r = pitlab(dir, fmt::format("volume --after {0}/holed.tif --plane 0.3 -o {0}/v4", d));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto v4 = nlohmann::json::parse(test::read_file(dir / "v4/volume.json"));
  EXPECT_TRUE(v4["incomplete"].get<bool>());
  EXPECT_NEAR(v4["coverage"].get<double>(), 1.0 - 25.0 / 400.0, 1e-9);
  EXPECT_NEAR(v4["net_m3"].get<double>(), 0.0, 0.5);
  EXPECT_NE(r.out.find("INCOMPLETE"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("INCOMPLETE"), std::string::npos) << r.err;
  r = pitlab(dir, fmt::format("volume --after {0}/holed.tif --plane 0.3 --min-coverage 0.9 -o {0}/v5", d));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(nlohmann::json::parse(test::read_file(dir / "v5/volume.json"))["incomplete"].get<bool>());
  EXPECT_EQ(r.err.find("INCOMPLETE"), std::string::npos) << r.err;
}

// The DoD's error measured on stable ground (--stable-outside the change): a 100 x 100 m DoD of
// 1 m cells with independent errors of sd 0.1 m and a 20 x 20 m cut of 1 m. Stable are the 9,600
// cells outside the cut less the 164 within the default buffer of two cells (the 24 x 24 box
// around the cut less three cells at each corner, less the cut): 9,436. Their variogram is flat
// at 0.01 m^2 (a nugget), so the random term is
// sqrt(A A_c n) = sqrt(10,000 x 1 x 0.01) = 10 m^3 (+-10 %: the nugget of 9,600 cells is known to
// 1.5 %, the fit's split between nugget and a short range is not), and the net is -400 m^3
// within 4 of those sigmas. Without the option no such term is stated.
TEST(Cli, VolumeUncertaintyFromStableGround) {
  TempDir dir;
  const Frame f = Frame::enu({47.5, 19.04, 110});
  Raster before = Raster::filled(100, 100, {0, 100, 1, -1}, f, 0.0), after = before;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int r = 0; r < 100; ++r)
    for (int c = 0; c < 100; ++c) after.at(c, r) = noise(rng) + (c >= 40 && c < 60 && r >= 40 && r < 60 ? -1.0 : 0.0);
  write_geotiff(dir / "before.tif", before);
  write_geotiff(dir / "after.tif", after);
  test::write_file(dir / "cut.csv", "# frame: ENU(47.5,19.04,110)\nx,y\n40,40\n60,40\n60,60\n40,60\n");
  const std::string d = dir.path().string();
  Result r = pitlab(dir, fmt::format("volume --before {0}/before.tif --after {0}/after.tif --stable-outside {0}/cut.csv -o {0}/v", d));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto v = nlohmann::json::parse(test::read_file(dir / "v/volume.json"));
  EXPECT_EQ(v["stable_ground"]["cells"].get<int>(), 9436);
  EXPECT_EQ(v["stable_ground"]["buffer_m"].get<double>(), 2.0);
  EXPECT_NEAR(v["stable_ground"]["empirical_variogram"]["variance_m2"].get<double>(), 0.01, 0.001);
  EXPECT_NEAR(v["error_model"]["measured"]["sill_m2"].get<double>(), 0.01, 0.001);
  const double random = v["sigma_net"]["random_m3"].get<double>(), total = v["sigma_net"]["total_m3"].get<double>();
  EXPECT_NEAR(random, 10.0, 1.0) << v["error_model"]["measured"];
  EXPECT_NEAR(v["net_m3"].get<double>(), -400.0, 4 * total);
  EXPECT_NE(r.out.find("stable:  9436 cells"), std::string::npos) << r.out;
  r = pitlab(dir, fmt::format("volume --before {0}/before.tif --after {0}/after.tif -o {0}/w", d));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(test::read_file(dir / "w/volume.json"))["sigma_net"]["total_m3"].get<double>(), 0.0);
  // A later epoch 5 cm high everywhere (a datum offset): the net is 500 m^3 off, and the stable
  // ground's mean, subtracted (--correct-bias), takes it back to -400 m^3 within 4 sigmas. What is
  // left is the sum of the errors of the 564 cells that are not stable (the cut and the buffer)
  // less 564 x the stable cells' mean, of closed form 0.1 sqrt(564 + 564^2 / 9,436) = 2.44 m^3,
  // the random term (+-15 %: the nugget fitted);
  // no systematic term is left (none was stated), where adding the stable mean's own 1 mm (10 m^3)
  // to the area's 10 m^3 would state 14 m^3.
  for (double& z : after.values) z += 0.05;
  write_geotiff(dir / "high.tif", after);
  r = pitlab(dir, fmt::format("volume --before {0}/before.tif --after {0}/high.tif --stable-outside {0}/cut.csv -o {0}/h", d));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto h = nlohmann::json::parse(test::read_file(dir / "h/volume.json"));
  EXPECT_NEAR(h["net_m3"].get<double>(), 100.0, 10.0);
  // Uncorrected and with no systematic sigma stated, the 5 cm is some 50 sigmas of the stable
  // mean's 1 mm: the record and the console say the statement does not hold (issue 26 item 5);
  // with a stated datum sigma of 5 cm it is within what the terms allow.
  EXPECT_FALSE(h["stable_ground"]["consistency"]["holds"].get<bool>());
  EXPECT_GT(h["stable_ground"]["consistency"]["sigmas"].get<double>(), 20.0);
  EXPECT_THAT(r.err, ::testing::HasSubstr("does not hold"));
  r = pitlab(dir, fmt::format("volume --before {0}/before.tif --after {0}/high.tif --stable-outside {0}/cut.csv --systematic-sigma 0.05 -o {0}/hs", d));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(test::read_file(dir / "hs/volume.json"))["stable_ground"]["consistency"]["holds"].get<bool>());
  EXPECT_TRUE(v["stable_ground"]["consistency"]["holds"].get<bool>());  // the unbiased pair
  r = pitlab(dir, fmt::format("volume --before {0}/before.tif --after {0}/high.tif --stable-outside {0}/cut.csv --correct-bias -o {0}/hc", d));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto hc = nlohmann::json::parse(test::read_file(dir / "hc/volume.json"));
  EXPECT_NEAR(hc["stable_ground"]["bias_correction_m"].get<double>(), -0.05, 0.005);
  EXPECT_NEAR(hc["stable_ground"]["bias_sigma_m"].get<double>(), 0.001, 0.0005);
  EXPECT_NEAR(hc["net_m3"].get<double>(), -400.0, 4 * hc["sigma_net"]["total_m3"].get<double>());
  EXPECT_NEAR(hc["sigma_net"]["random_m3"].get<double>(), 0.1 * std::sqrt(564.0 + 564.0 * 564.0 / 9436.0), 0.35);
  EXPECT_LT(hc["sigma_net"]["correlated_m3"].get<double>(), 1.0);
  EXPECT_EQ(hc["sigma_net"]["systematic_m3"].get<double>(), 0.0);
  expect_one_line_error(pitlab(dir, fmt::format("volume --before {0}/before.tif --after {0}/high.tif --correct-bias -o {0}/hx", d)),
                        {"--correct-bias needs --stable"});
  r = pitlab(dir, fmt::format("volume --before {0}/before.tif --after {0}/after.tif --stable {0}/cut.csv --stable-outside {0}/cut.csv -o {0}/x", d));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--stable excludes --stable-outside"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x"));
}

TEST(Cli, IcpDemVolumeAndProfileOnKnownEpochs) {
  TempDir dir;
  write_epoch(dir / "ref.ply", false, 1);
  write_epoch(dir / "mov.ply", true, 2);
  test::write_file(dir / "mask.csv", "# frame: ENU(47.5,19.04,110)\nx,y\n-30,-30\n30,-30\n30,30\n-30,30\n");
  const std::string d = dir.path().string();
  Result r = pitlab(dir, fmt::format("icp {0}/ref.ply {0}/mov.ply -o {0}/icp --sample-fraction 0.5", d));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("converged"));
  const auto j = nlohmann::json::parse(test::read_file(dir / "icp/icp.json"));
  EXPECT_EQ(j["schema"], "pitlab.icp");
  Eigen::Matrix4d m;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) m(i, k) = j["transform"]["matrix"][i][k].get<double>();
  const Eigen::Matrix4d e = m * cli_misregistration().matrix();  // identity when the error is undone
  // The rotation about z is constrained only by the gentle slopes: its reported sigma is a few
  // thousandths of a degree, and the error should be within 4 of them.
  const double angle_deg = Eigen::AngleAxisd(Eigen::Matrix3d(e.topLeftCorner<3, 3>())).angle() * 180 / std::numbers::pi;
  const double sigma_kappa_deg = j["uncertainty"]["sigma_rotation_deg"][2].get<double>();
  EXPECT_LT(sigma_kappa_deg, 0.01);
  EXPECT_LT(angle_deg, 4 * sigma_kappa_deg);
  EXPECT_LT((e.topRightCorner<3, 1>()).norm(), 0.01);
  EXPECT_TRUE(std::filesystem::exists(dir / "icp/aligned.ply"));
  EXPECT_TRUE(std::filesystem::exists(dir / "icp/icp_log.csv"));
  // The stable ground as a GeoTIFF (cells > 0; a map of the works as scenes write stable.tif): the
  // cut's box (x 0..20, y -13..3) and 3 m round it are 0; the alignment is as good; a raster in
  // another frame is a one-line error naming the option.
  {
    Raster st = Raster::filled(50, 50, {-50, 50, 2, -2}, Frame::enu({47.5, 19.04, 110}), 1.0);
    for (int row = 0; row < 50; ++row)
      for (int col = 0; col < 50; ++col) {
        const Eigen::Vector2d xy = st.transform.cell_center(col, row);
        if (xy.x() > -3 && xy.x() < 23 && xy.y() > -16 && xy.y() < 6) st.at(col, row) = 0.0;
      }
    write_geotiff(dir / "stable.tif", st);
    r = pitlab(dir, fmt::format("icp {0}/ref.ply {0}/mov.ply -o {0}/icps --sample-fraction 0.5 --stable-area {0}/stable.tif", d));
    ASSERT_EQ(r.code, 0) << r.err;
    const auto js = nlohmann::json::parse(test::read_file(dir / "icps/icp.json"));
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 4; ++k) m(i, k) = js["transform"]["matrix"][i][k].get<double>();
    const Eigen::Matrix4d es = m * cli_misregistration().matrix();
    EXPECT_LT(Eigen::AngleAxisd(Eigen::Matrix3d(es.topLeftCorner<3, 3>())).angle() * 180 / std::numbers::pi,
              4 * js["uncertainty"]["sigma_rotation_deg"][2].get<double>());
    EXPECT_LT((es.topRightCorner<3, 1>()).norm(), 0.01);
    st.frame = Frame::enu({40, 10, 0});
    write_geotiff(dir / "elsewhere.tif", st);
    expect_one_line_error(pitlab(dir, fmt::format("icp {0}/ref.ply {0}/mov.ply -o {0}/icpx --stable-area {0}/elsewhere.tif", d)),
                          {"elsewhere.tif", "--stable-area", "not the clouds'"});
    EXPECT_FALSE(std::filesystem::exists(dir / "icpx"));
  }

  r = pitlab(dir, fmt::format("dem {0}/ref.ply --res 0.25 -o {0}/ref.tif", d));
  ASSERT_EQ(r.code, 0) << r.err;
  r = pitlab(dir, fmt::format("dem {0}/icp/aligned.ply --like {0}/ref.tif -o {0}/mov.tif", d));
  ASSERT_EQ(r.code, 0) << r.err;
  r = pitlab(dir, fmt::format("volume --before {0}/ref.tif --after {0}/mov.tif --mask {0}/mask.csv --sigma-before 0.02 "
                              "--sigma-after 0.02 -o {0}/vol",
                              d));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto v = nlohmann::json::parse(test::read_file(dir / "vol/volume.json"));
  EXPECT_NEAR(v["net_m3"].get<double>() / -640.0, 1.0, 0.01);  // the box's edges are smeared over one 0.5 m point spacing
  EXPECT_NEAR(v["mask_area_m2"].get<double>(), 3600.0, 1e-6);
  EXPECT_NEAR(v["lod"]["net_m3"].get<double>() / -640.0, 1.0, 0.01);
  // The same from the clouds directly, and the reference surface above a plane 10 m down: 10 m x
  // 3600 m^2 exactly, since the sine's integral over the symmetric square is zero.
  r = pitlab(dir, fmt::format("volume --before {0}/ref.ply --after {0}/icp/aligned.ply --res 0.25 --mask {0}/mask.csv -o {0}/vol2", d));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(test::read_file(dir / "vol2/volume.json"))["net_m3"].get<double>() / -640.0, 1.0, 0.01);
  r = pitlab(dir, fmt::format("volume --after {0}/ref.tif --plane -10 --mask {0}/mask.csv -o {0}/vol3", d));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(test::read_file(dir / "vol3/volume.json"))["fill_m3"].get<double>() / 36000.0, 1.0, 1e-4);
  // The systematic part from the records that state a datum sigma: a georef.json's datum_sigma_m
  // and the ICP's vertical displacement at the mask's centre (0, 0), t_z + omega_x (0 - c_y) -
  // omega_y (0 - c_x) about ICP's centre c, through its covariance, in quadrature, times the
  // mask's 3600 m^2 (the mask's cells are symmetric about the origin: their centroid is it).
  test::write_file(dir / "georef.json", R"({"schema": "pitlab.georef", "datum_sigma_m": [0.01, 0.01, 0.03]})");
  r = pitlab(dir, fmt::format("volume --after {0}/ref.tif --plane -10 --mask {0}/mask.csv --systematic-from {0}/georef.json {0}/icp/icp.json -o {0}/vol4", d));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto v4 = nlohmann::json::parse(test::read_file(dir / "vol4/volume.json"));
  Eigen::Matrix<double, 6, 6> cov;
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 6; ++k) cov(i, k) = j["uncertainty"]["covariance"][i][k].get<double>();
  Eigen::Matrix<double, 6, 1> jac;
  jac << -j["uncertainty"]["centre_m"][1].get<double>(), j["uncertainty"]["centre_m"][0].get<double>(), 0, 0, 0, 1;
  const double icp_z = std::sqrt(jac.dot(cov * jac));
  EXPECT_NEAR(icp_z, j["uncertainty"]["sigma_translation_m"][2].get<double>(), 0.5 * icp_z);  // a small lever arm
  EXPECT_NEAR(v4["error_model"]["systematic_sigma_m"].get<double>(), std::hypot(0.03, icp_z), 1e-12);
  EXPECT_NEAR(v4["sigma_net"]["systematic_m3"].get<double>(), 3600.0 * std::hypot(0.03, icp_z), 1e-6);
  // GCP-BA's datum covariance (georef.json `datum`: omega, t, ln s about the tie points' centre c):
  // the area's mean displacement t_z + omega_x (y - c_y) - omega_y (x - c_x) + ln_s (z - c_z) at
  // the mask's centroid (0, 0) and the surface's mean height there (0 but for the cells' sampling: the sine is odd in x), with
  // c = (10, -20, 5): lever arms 20, 10 and -5 m for sigmas 1e-4, 2e-4 rad and 1e-4.
  test::write_file(dir / "georef_ba.json", R"({"schema": "pitlab.georef", "datum_sigma_m": [0.01, 0.01, 0.01], "datum": {"centre_m": [10, -20, 5],
      "covariance": [[1e-8, 0, 0, 0, 0, 0, 0], [0, 4e-8, 0, 0, 0, 0, 0], [0, 0, 1e-8, 0, 0, 0, 0], [0, 0, 0, 1e-4, 0, 0, 0],
                     [0, 0, 0, 0, 1e-4, 0, 0], [0, 0, 0, 0, 0, 1e-4, 0], [0, 0, 0, 0, 0, 0, 1e-8]]}})");
  r = pitlab(dir, fmt::format("volume --after {0}/ref.tif --plane -10 --mask {0}/mask.csv --systematic-from {0}/georef_ba.json -o {0}/vol5", d));
  ASSERT_EQ(r.code, 0) << r.err;
  const double ba_z = std::sqrt(20.0 * 20.0 * 1e-8 + 10.0 * 10.0 * 4e-8 + 1e-4 + 5.0 * 5.0 * 1e-8);
  EXPECT_NEAR(nlohmann::json::parse(test::read_file(dir / "vol5/volume.json"))["error_model"]["systematic_sigma_m"].get<double>(), ba_z, 1e-7);  // the cells' mean height is 0 to ~1 mm
  test::write_file(dir / "georef_bad.json", R"({"schema": "pitlab.georef", "datum_sigma_m": [0.01, 0.01, 0.01], "datum": {"centre_m": [10, -20, 5],
      "covariance": [[1, 0], [0, 1]]}})");
  expect_one_line_error(pitlab(dir, fmt::format("volume --after {0}/ref.tif --plane -10 --systematic-from {0}/georef_bad.json -o {0}/vol6", d)),
                        {"georef_bad.json", "datum.covariance", "7 x 7"});

  // Gates on the volume record: the truth's 1 % passes; a bound the estimate cannot meet (the
  // deliberately degraded gate) fails with exit 1 and a JUnit failure; a misspelt metric is an error.
  test::write_file(dir / "ok.yaml", "gates:\n  - {metric: net_m3, min: -646.4, max: -633.6}\n  - {metric: nodata_area_m2, max: 1.0}\n");
  r = pitlab(dir, fmt::format("gate {0}/vol/volume.json {0}/ok.yaml --junit {0}/ok.xml", d));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("all 2 gates passed"));
  EXPECT_THAT(test::read_file(dir / "ok.xml"), ::testing::HasSubstr("failures=\"0\""));
  test::write_file(dir / "strict.yaml", "gates:\n  - {metric: net_m3, min: -640.001, max: -639.999}\n  - {metric: nodata_area_m2, max: 1.0}\n");
  r = pitlab(dir, fmt::format("gate {0}/vol/volume.json {0}/strict.yaml --junit {0}/strict.xml", d));
  expect_one_line_error(r, {"1 of 2 gates failed"});
  EXPECT_THAT(r.out, ::testing::HasSubstr("FAIL"));
  EXPECT_THAT(test::read_file(dir / "strict.xml"), ::testing::HasSubstr("<failure"));
  test::write_file(dir / "typo.yaml", "gates:\n  - {metric: net_m3, max: 0}\n  - {metric: nett_m3, max: 0}\n");
  expect_one_line_error(pitlab(dir, fmt::format("gate {0}/vol/volume.json {0}/typo.yaml", d)), {"typo.yaml:3", "'nett_m3'"});
  auto newer = nlohmann::json::parse(test::read_file(dir / "vol/volume.json"));
  newer["schema_version"] = 99;
  test::write_file(dir / "newer.json", newer.dump());
  expect_one_line_error(pitlab(dir, fmt::format("gate {0}/newer.json {0}/ok.yaml --junit {0}/newer.xml", d)),
                        {"newer.json", "version 99 is newer"});
  EXPECT_FALSE(std::filesystem::exists(dir / "newer.xml"));

  r = pitlab(dir, fmt::format("profile {0}/ref.tif {0}/vol/dod.tif --line \"-20,-5 40,-5\" --spacing 5 -o {0}/p.csv", d));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string p = test::read_file(dir / "p.csv");
  EXPECT_THAT(p, ::testing::HasSubstr("station_m,x,y,ref,dod\n"));
  std::istringstream lines(p);
  std::string line;
  int stations = 0;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    double st = 0, x = 0, y = 0, z = 0, dz = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &st, &x, &y, &z, &dz), 5) << line;
    EXPECT_NEAR(z, 2 * std::sin(x / 15) * std::cos(y / 11), 0.05) << line;
    if (x > 2 && x < 18) {
      EXPECT_NEAR(dz, -2.0, 0.1) << line;  // inside the cut
    }
    if (x < -2 || x > 22) {
      EXPECT_NEAR(dz, 0.0, 0.1) << line;
    }
    ++stations;
  }
  EXPECT_EQ(stations, 13);
}

// The real-data walkthrough of docs/real_data.md as a surveyor runs it: two epochs' LAS files in a
// national grid (ETRS89 / UTM zone 34N, EPSG:25834, as Metashape or a laser scanner's software
// exports them), the later one cut by a 20 x 16 x 2 m box and misregistered (0.8 degrees, 0.8 m);
// the polygons in the same grid; ICP, DEMs on one grid, the DoD's volume with its error from the
// unchanged ground and ICP's covariance. The truth: 640 m^3 on the ground, 640 k^2 in the grid's
// coordinates (k = 0.99987, the UTM scale at 19.04 E: 0.03 %); the box's edges smear over one
// point spacing (1 %, as in IcpDemVolumeAndProfileOnKnownEpochs).
TEST(Cli, RealDataWalkthroughOnLasEpochsInANationalGrid) {
  TempDir dir;
  const std::string d = dir.path().string();
  write_epoch(dir / "e1.ply", false, 1);
  write_epoch(dir / "e2.ply", true, 2);
  for (const char* e : {"e1", "e2"}) ASSERT_EQ(pitlab(dir, fmt::format("convert {0}/{1}.ply {0}/{1}.las --to EPSG:25834", d, e)).code, 0);
  Result r = pitlab(dir, fmt::format("info {0}/e1.las", d));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("EPSG:25834"));
  const FrameConverter to_grid(Frame::enu({47.5, 19.04, 110}), Frame::epsg(25834));
  auto polygon = [&](const std::filesystem::path& path, std::initializer_list<Eigen::Vector2d> corners) {
    std::string text = "# frame: EPSG:25834\nx,y\n";
    for (const auto& c : corners) {
      const Eigen::Vector3d g = to_grid(Eigen::Vector3d(c.x(), c.y(), 0.0));
      text += fmt::format("{:.4f},{:.4f}\n", g.x(), g.y());
    }
    test::write_file(path, text);
  };
  polygon(dir / "site.csv", {{-30, -30}, {30, -30}, {30, 30}, {-30, 30}});
  polygon(dir / "works.csv", {{-3, -16}, {23, -16}, {23, 6}, {-3, 6}});  // the cut and 3 m round it
  r = pitlab(dir, fmt::format("icp {0}/e1.las {0}/e2.las -o {0}/icp", d));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("converged"));
  for (const auto& cmd : {fmt::format("dem {0}/e1.las --res 0.25 --counts {0}/e1_counts.tif -o {0}/e1.tif", d),
                          fmt::format("dem {0}/icp/aligned.ply --like {0}/e1.tif --counts {0}/e2_counts.tif -o {0}/e2.tif", d),
                          fmt::format("volume --before {0}/e1.tif --after {0}/e2.tif --mask {0}/site.csv --stable-outside {0}/works.csv "
                                      "--counts-before {0}/e1_counts.tif --counts-after {0}/e2_counts.tif --systematic-from {0}/icp/icp.json -o {0}/vol",
                                      d)}) {
    r = pitlab(dir, cmd);
    ASSERT_EQ(r.code, 0) << cmd << "\n" << r.err;
  }
  const auto v = nlohmann::json::parse(test::read_file(dir / "vol/volume.json"));
  const double k = 0.99987;
  EXPECT_NEAR(v["net_m3"].get<double>() / (-640.0 * k * k), 1.0, 0.01);
  EXPECT_GT(v["sigma_net"]["total_m3"].get<double>(), 0.0);
  EXPECT_GT(v["stable_ground"]["cells"].get<int>(), 10000);
  EXPECT_EQ(read_geotiff(dir / "vol/dod.tif").frame, Frame::epsg(25834));
}

TEST(CliBadInput, PointCloudEstimatorsNameTheProblem) {
  TempDir dir;
  const std::string d = dir.path().string();
  write_epoch(dir / "a.ply", false, 1);
  write_epoch(dir / "far.ply", false, 2, 500.0);
  Result r = pitlab(dir, fmt::format("--log-level warn icp {0}/a.ply {0}/far.ply -o {0}/icp", d));
  expect_one_line_error(r, {"no overlap"});
  EXPECT_FALSE(std::filesystem::exists(dir / "icp/aligned.ply"));
  expect_one_line_error(pitlab(dir, fmt::format("dem {0}/a.ply --res 0.0001 -o {0}/x.tif", d)), {"cells", "GB", "coarser"});
  EXPECT_FALSE(std::filesystem::exists(dir / "x.tif"));
  expect_one_line_error(pitlab(dir, fmt::format("dem {0}/a.ply --method kriging -o {0}/x.tif", d)), {"kriging"});
  ASSERT_EQ(pitlab(dir, fmt::format("dem {0}/a.ply --res 1 -o {0}/a.tif", d)).code, 0);
  test::write_file(dir / "bowtie.csv", "x,y\n0,0\n10,10\n10,0\n0,10\n");
  expect_one_line_error(pitlab(dir, fmt::format("volume --after {0}/a.tif --plane 0 --mask {0}/bowtie.csv -o {0}/v", d)),
                        {"bowtie.csv", "self-intersecting"});
  expect_one_line_error(pitlab(dir, fmt::format("volume --after {0}/a.ply --before {0}/a.ply -o {0}/v", d)), {"--res"});
  test::write_file(dir / "plain.json", R"({"schema": "pitlab.georef", "method": "helmert"})");
  expect_one_line_error(pitlab(dir, fmt::format("--log-level warn volume --after {0}/a.tif --plane 0 --systematic-from {0}/plain.json -o {0}/v", d)),
                        {"plain.json", "datum_sigma_m"});
  // The gap term's points-per-cell rasters: a GeoTIFF on the DoD's grid, and only for a surface given.
  ASSERT_EQ(pitlab(dir, fmt::format("dem {0}/a.ply --res 2 --counts {0}/c2.tif -o {0}/a2.tif", d)).code, 0);
  expect_one_line_error(pitlab(dir, fmt::format("volume --after {0}/a.tif --plane 0 --counts-after {0}/c2.tif -o {0}/v", d)),
                        {"--counts-after", "c2.tif", "grid", "--like"});
  expect_one_line_error(pitlab(dir, fmt::format("volume --after {0}/a.tif --plane 0 --counts-after {0}/bowtie.csv -o {0}/v", d)),
                        {"--counts-after", "bowtie.csv", "GeoTIFF"});
  expect_one_line_error(pitlab(dir, fmt::format("volume --after {0}/a.tif --plane 0 --counts-before {0}/c2.tif -o {0}/v", d)),
                        {"--counts-before", "--before"});
  r = pitlab(dir, fmt::format("convert {0}/a.ply {0}/utm.ply --to UTM34N", d));
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(pitlab(dir, fmt::format("dem {0}/utm.ply --res 1 -o {0}/utm.tif", d)).code, 0);
  expect_one_line_error(pitlab(dir, fmt::format("volume --after {0}/a.tif --before {0}/utm.tif -o {0}/v", d)), {"different frames"});
  EXPECT_FALSE(std::filesystem::exists(dir / "v"));
}

// Two epochs of a 10 m square: the later one 0.3 m higher over its east half. M3C2 through the
// CLI: the distances, the summary JSON, the external test from given check-point accuracies, and
// the errors users meet.
TEST(Cli, M3C2BetweenTwoEpochs) {
  TempDir dir;
  std::string a = "x,y,z\n", b = "x,y,z\n";
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j) {
      const double x = 0.1 * i, y = 0.1 * j + 0.03 * ((i * 7 + j * 3) % 5);  // a little irregular
      a += fmt::format("{},{},{}\n", x, y, 0.0);
      b += fmt::format("{},{},{}\n", x + 0.05, y, x >= 5 ? 0.3 : 0.0);
    }
  test::write_file(dir / "e1.csv", a);
  test::write_file(dir / "e2.csv", b);
  const std::string clouds = (dir / "e1.csv").string() + " " + (dir / "e2.csv").string();
  const Result r = pitlab(dir, "m3c2 " + clouds + " --normal-scale 1 --projection-scale 0.6 --max-depth 1 --core grid:1 " +
                                   "--check-ref 0.02,0.02,0.03,4 --check-comp 0.02,0.02,0.04,4 -o " + (dir / "m.ply").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("F(3, 8; 0.95) = 4.066"));  // NIST table 1.3.6.7.2: 4.066
  const PointCloud m = read_cloud(dir / "m.ply");
  ASSERT_EQ(m.size(), 121u);  // 1 m cells from the first point (0, 0) over 10.0 m x 10.1 m
  const auto* d = m.field("distance_m");
  ASSERT_NE(d, nullptr);
  for (const char* f : {"lod95_m", "significant", "significant_external", "c_ratio", "n1", "n2"}) EXPECT_NE(m.field(f), nullptr) << f;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double x = m.positions[i].x(), y = m.positions[i].y();
    if ((x < 4 || (x > 6 && x < 9.5)) && y < 9.6) {
      EXPECT_NEAR(d->values[i], x < 5 ? 0.0 : 0.3, 1e-6) << m.positions[i].transpose();
    }
  }
  const auto j = test::read_json_file(dir / "m.json");
  EXPECT_EQ(j["schema"], "pitlab.m3c2");
  EXPECT_EQ(j["summary"]["core_points"], 121);
  // Half the area moved 0.3 m: T = 0.09 / (3 (0.03^2 + 0.04^2 + 0.03^2 + 0.05^2)) = 5.77 > 4.07.
  EXPECT_GE(j["external"]["significant"].get<int>(), 40);

  const std::string base = "m3c2 " + clouds + " --projection-scale 0.6 -o " + (dir / "x.ply").string();
  expect_one_line_error(pitlab(dir, base + " --normal-scale 0"), {"normal scale D must be > 0"});
  expect_one_line_error(pitlab(dir, base + " --normal-scale 1 --check-ref 0.02,0.02,0.03,4"), {"needs both --check-ref and --check-comp"});
  expect_one_line_error(pitlab(dir, base + " --normal-scale 1 --check-ref 0.02,0.02,4 --check-comp 0.02,0.02,0.03,4"), {"--check-ref", "got 3 values"});
  expect_one_line_error(pitlab(dir, base + " --normal-scale 1 --external " + clouds), {"e1.csv"});
  test::write_file(dir / "georef.json", "{\"schema\": \"pitlab.georef\", \"method\": \"helmert\"}\n");
  expect_one_line_error(pitlab(dir, base + " --normal-scale 1 --external " + (dir / "georef.json").string() + " " + (dir / "georef.json").string()),
                        {"georef.json", "no check_accuracy"});
  expect_one_line_error(pitlab(dir, base + " --normal-scale 1 --orient towards:1,2"), {"--orient", "towards:X,Y,Z"});
  expect_one_line_error(pitlab(dir, base + " --normal-scale 1 --orient sensor"), {"sensor_x"});
  expect_one_line_error(pitlab(dir, base + " --normal-scale 1 --core grid:x"), {"--core grid:x"});
  test::write_file(dir / "utm.csv", "# frame: UTM35N\nx,y,z\n1,2,3\n4,5,6\n7,8,9\n");
  expect_one_line_error(pitlab(dir, "m3c2 " + (dir / "e1.csv").string() + " " + (dir / "utm.csv").string() +
                                        " --normal-scale 1 --projection-scale 1 -o " + (dir / "x.ply").string()),
                        {"different frames"});
  EXPECT_FALSE(std::filesystem::exists(dir / "x.ply"));
}

TEST(Cli, OrientFindsTheRockFacesJointSets) {
  TempDir dir;
  const std::string src = PITLAB_SOURCE_DIR;
  ASSERT_EQ(pitlab(dir, "scan " + src + "/scenes/rock_face.yaml --station=5,0,2.3 --step-deg 0.4 -o " + (dir / "scan.ply").string()).code, 0);
  const Result r = pitlab(dir, "orient " + (dir / "scan.ply").string() + " --radius 0.3 --spacing 0.2 -o " + (dir / "o.ply").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = test::read_json_file(dir / "o.json");
  EXPECT_EQ(j["schema"], "pitlab.orient");
  ASSERT_GE(j["joint_sets"].size(), 3u);
  // Seed 003's sets as dip direction / dip: 59/85, 273/8, 122/78 (each within 3 degrees here).
  for (const auto& [dipdir, dip] : {std::pair{59.0, 85.0}, std::pair{273.0, 8.0}, std::pair{122.0, 78.0}}) {
    double best = 90;
    for (const auto& s : j["joint_sets"])
      best = std::min(best, angle_between_planes_deg(upward_normal({s["dip_direction_deg"].get<double>(), s["dip_deg"].get<double>()}),
                                                     upward_normal({dipdir, dip})));
    EXPECT_LT(best, 3.0) << dipdir << "/" << dip;
  }
  const PointCloud o = read_cloud(dir / "o.ply");
  EXPECT_TRUE(o.has_colors());
  for (const char* f : {"dip_deg", "dip_direction_deg", "strike_deg", "fit_rms_m", "planarity", "joint_set"}) EXPECT_NE(o.field(f), nullptr) << f;
  expect_one_line_error(pitlab(dir, "orient " + (dir / "scan.ply").string() + " --radius 0.001 -o " + (dir / "y.ply").string()),
                        {"no plane could be fitted", "--radius"});
  expect_one_line_error(pitlab(dir, "orient " + (dir / "scan.ply").string() + " --radius 0.3 --cone 50 -o " + (dir / "y.ply").string()),
                        {"cone"});
  EXPECT_FALSE(std::filesystem::exists(dir / "y.ply"));
}

// A Metashape camera export written here (frame camera, no distortion: f 50 px, cx = cy = 0 from
// the centre) for three cameras of known pose, one not aligned, and a marker projected by
// Metashape's model (the image's corner at 0, 0): pitlab import metashape takes the poses as they
// are (chunk coordinates), leaves the unaligned camera unregistered, matches labels without the
// extension to the images, and writes the marker's projections as targets.csv in OpenCV's pixels.
TEST(Cli, ImportMetashapeCamerasAndMarkers) {
  TempDir dir;
  const fs::path images = dir / "images";
  fs::create_directories(images);
  std::vector<Pose> poses;
  for (int k = 0; k < 3; ++k) poses.push_back(Pose::look_at({2.0 * k, 0.0, 10.0}, {2.0 * k, 0.0, 0.0}, {0, 1, 0}));
  const Eigen::Vector3d mark(1.5, 0.5, 0.2);
  std::string xml = "<?xml version=\"1.0\"?>\n<document version=\"1.5.0\"><chunk label=\"c\">\n"
                    "<sensors><sensor id=\"0\" label=\"s\" type=\"frame\"><resolution width=\"64\" height=\"48\"/>"
                    "<calibration type=\"frame\" class=\"adjusted\"><resolution width=\"64\" height=\"48\"/><f>50</f></calibration></sensor></sensors>\n<cameras>\n";
  std::string locations;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix3d R = poses[k].world_from_cam;
    const Eigen::Vector3d c = poses[k].centre;
    std::string t;
    for (int e = 0; e < 16; ++e) {
      const int row = e / 4, col = e % 4;
      const double v = row == 3 ? (col == 3 ? 1.0 : 0.0) : col == 3 ? c[row] : R(row, col);
      t += fmt::format("{}{:.17g}", e ? " " : "", v);
    }
    xml += k == 2 ? "<camera id=\"2\" sensor_id=\"0\" label=\"img2\"/>\n"
                  : fmt::format("<camera id=\"{0}\" sensor_id=\"0\" label=\"img{0}\"><transform>{1}</transform></camera>\n", k, t);
    const Eigen::Vector3d xc = poses[k].cam_from_world_point(mark);
    if (k < 2) locations += fmt::format("<location camera_id=\"{}\" pinned=\"true\" x=\"{:.12g}\" y=\"{:.12g}\"/>", k, 32 + 50 * xc.x() / xc.z(), 24 + 50 * xc.y() / xc.z());
    cv::imwrite((images / fmt::format("img{}.png", k)).string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 120, 60)));
  }
  xml += "</cameras>\n<markers><marker id=\"0\" label=\"G1\"><reference x=\"1\" y=\"2\" z=\"3\"/></marker></markers>\n"
         "<frames><frame id=\"0\"><markers><marker marker_id=\"0\">" + locations + "</marker></markers></frame></frames>\n</chunk></document>\n";
  test::write_file(dir / "cameras.xml", xml);
  Result r = pitlab(dir, "import metashape " + (dir / "cameras.xml").string() + " --images " + images.string() + " -o " + (dir / "rec").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("2 of 3 images registered"));
  EXPECT_THAT(r.out, HasSubstr("2 marker projections"));
  const json rec = json::parse(test::read_file(dir / "rec/reconstruction.json"));
  EXPECT_EQ(rec["imported_from"]["tool"], "Agisoft Metashape");
  for (const auto& im : rec["images"]) {
    const int k = im["name"].get<std::string>()[3] - '0';
    if (k == 2) {
      EXPECT_FALSE(im.contains("centre_m"));
      continue;
    }
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(im["centre_m"][a].get<double>(), poses[k].centre[a], 1e-9);
  }
  // The marker's projections in OpenCV's convention: Metashape's less half a pixel.
  const std::string targets = test::read_file(dir / "rec/targets.csv");
  const Eigen::Vector3d xc = poses[1].cam_from_world_point(mark);
  EXPECT_THAT(targets, HasSubstr(fmt::format("G1,img1.png,{:.4f},{:.4f}", 31.5 + 50 * xc.x() / xc.z(), 23.5 + 50 * xc.y() / xc.z())));
  expect_one_line_error(pitlab(dir, "--log-level warn import metashape " + (dir / "nothing.xml").string() + " --images " + images.string() + " -o " +
                                        (dir / "x").string()),
                        {"nothing.xml"});
}

// Metashape's own georeferencing applied (--to): three cameras with known poses in an ENU frame
// (anchor A), taken to ECEF by GeographicLib's Geocentric at A (the truth, not pitlab's frame
// code), then into chunk coordinates by a chosen similarity (scale 0.8, a 0.3 rad rotation, a
// geocentric translation) written as the chunk's transform. The import with --to ENU(A) must give
// the ENU poses back (centres to 1e-6 m: ECEF's 6.4e6 m carry ~1e-9 m of rounding; rotations to
// 1e-9); a chunk in a local grid (LOCAL_CS) gives s R X + t in LOCAL(name). Refused: a map
// projection as --to, a chunk without a transform, a local chunk into ENU.
TEST(Cli, ImportMetashapeAppliesTheChunkTransform) {
  TempDir dir;
  const fs::path images = dir / "images";
  fs::create_directories(images);
  const double lat = 47.4979, lon = 19.0402, h = 110.0;
  double ox, oy, oz;
  std::vector<double> mv(9);
  GeographicLib::Geocentric::WGS84().Forward(lat, lon, h, ox, oy, oz, mv);
  const Eigen::Vector3d origin(ox, oy, oz);
  const Eigen::Matrix3d ecef_from_enu = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mv.data());
  const double s = 0.8;
  const Eigen::Matrix3d rc = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d tc = origin + Eigen::Vector3d(100, -50, 20);
  std::vector<Pose> poses;
  for (int k = 0; k < 3; ++k) poses.push_back(Pose::look_at({2.0 * k, 1.0 * k, 10.0}, {2.0 * k, 0.0, 0.0}, {0, 1, 0}));
  auto xml_of = [&](const std::string& chunk_extra, bool local) {
    std::string xml = "<?xml version=\"1.0\"?>\n<document version=\"1.5.0\"><chunk label=\"c\">\n"
                      "<sensors><sensor id=\"0\" label=\"s\" type=\"frame\"><resolution width=\"64\" height=\"48\"/>"
                      "<calibration type=\"frame\" class=\"adjusted\"><resolution width=\"64\" height=\"48\"/><f>50</f></calibration></sensor></sensors>\n<cameras>\n";
    for (int k = 0; k < 3; ++k) {
      // World (ECEF, or the local grid = the ENU numbers) -> chunk: X_chunk = rc^T (X_world - tc) / s.
      const Eigen::Vector3d world = local ? poses[k].centre : Eigen::Vector3d(origin + ecef_from_enu * poses[k].centre);
      const Eigen::Matrix3d rw = local ? poses[k].world_from_cam : Eigen::Matrix3d(ecef_from_enu * poses[k].world_from_cam);
      const Eigen::Vector3d c = rc.transpose() * (world - tc) / s;
      const Eigen::Matrix3d r = rc.transpose() * rw;
      std::string t;
      for (int e = 0; e < 16; ++e) {
        const int row = e / 4, col = e % 4;
        t += fmt::format("{}{:.17g}", e ? " " : "", row == 3 ? (col == 3 ? 1.0 : 0.0) : col == 3 ? c[row] : r(row, col));
      }
      xml += fmt::format("<camera id=\"{0}\" sensor_id=\"0\" label=\"img{0}\"><transform>{1}</transform></camera>\n", k, t);
    }
    return xml + "</cameras>\n" + chunk_extra + "</chunk></document>\n";
  };
  for (int k = 0; k < 3; ++k) cv::imwrite((images / fmt::format("img{}.png", k)).string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 120, 60)));
  std::string rot;
  for (int e = 0; e < 9; ++e) rot += fmt::format("{}{:.17g}", e ? " " : "", rc(e / 3, e % 3));
  const std::string transform = fmt::format("<transform><rotation>{}</rotation><translation>{:.17g} {:.17g} {:.17g}</translation><scale>{:.17g}</scale></transform>\n",
                                            rot, tc.x(), tc.y(), tc.z(), s);
  const std::string geographic = "<reference>GEOGCS[\"WGS 84\",DATUM[\"World Geodetic System 1984\",SPHEROID[\"WGS 84\",6378137,298.257223563]]]</reference>\n";
  const std::string enu = fmt::format("ENU({},{},{})", lat, lon, h);
  auto expect_poses = [&](const fs::path& rec_json) {
    const json rec = json::parse(test::read_file(rec_json));
    EXPECT_TRUE(rec["georeferenced"].get<bool>());
    int seen = 0;
    for (const auto& im : rec["images"]) {
      const int k = im["name"].get<std::string>()[3] - '0';
      ++seen;
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(im["centre_m"][a].get<double>(), poses[k].centre[a], 1e-6) << k;
        for (int b = 0; b < 3; ++b) EXPECT_NEAR(im["world_from_cam"][a][b].get<double>(), poses[k].world_from_cam(a, b), 1e-9) << k;
      }
    }
    EXPECT_EQ(seen, 3);
  };
  test::write_file(dir / "geo.xml", xml_of(transform + geographic, false));
  Result r = pitlab(dir, "import metashape " + (dir / "geo.xml").string() + " --images " + images.string() + " --to '" + enu + "' -o " + (dir / "geo").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("frame ENU("));
  expect_poses(dir / "geo/reconstruction.json");
  EXPECT_EQ(json::parse(test::read_file(dir / "geo/reconstruction.json"))["frame"], Frame::parse(enu).to_string());

  test::write_file(dir / "local.xml", xml_of(transform + "<reference>LOCAL_CS[\"pit grid\",LOCAL_DATUM[\"Local Datum\",0],UNIT[\"metre\",1]]</reference>\n", true));
  r = pitlab(dir, "import metashape " + (dir / "local.xml").string() + " --images " + images.string() + " --to 'LOCAL(pit grid)' -o " + (dir / "local").string());
  ASSERT_EQ(r.code, 0) << r.err;
  expect_poses(dir / "local/reconstruction.json");

  auto refused = [&](const std::string& xml, const std::string& to, std::initializer_list<std::string> words) {
    test::write_file(dir / "bad.xml", xml);
    expect_one_line_error(pitlab(dir, "--log-level warn import metashape " + (dir / "bad.xml").string() + " --images " + images.string() + " --to '" + to +
                                          "' -o " + (dir / "bad").string()),
                          words);
    EXPECT_FALSE(fs::exists(dir / "bad"));
  };
  refused(xml_of(transform + geographic, false), "UTM34N", {"bad.xml", "chunk/reference", "rigid"});
  refused(xml_of(geographic, false), enu, {"bad.xml", "chunk/transform", "not georeferenced"});
  refused(xml_of(transform + "<reference>LOCAL_CS[\"g\"]</reference>\n", true), enu, {"bad.xml", "LOCAL_CS", "LOCAL(name)"});
}

// A COLMAP text model written here with known poses and observations: pitlab import colmap reads
// it into a reconstruction folder with the same camera centres, recomputes the reprojection RMSE
// (every observation 0.3 px off its projection: 0.3 px), and refuses what it cannot use.
TEST(Cli, ImportColmapModel) {
  TempDir dir;
  const fs::path model = dir / "model", images = dir / "images";
  fs::create_directories(model);
  fs::create_directories(images);
  Camera cam;
  cam.width_px = 64, cam.height_px = 48, cam.fx_px = cam.fy_px = 50, cam.cx_px = 31.5, cam.cy_px = 23.5;
  std::vector<Pose> poses;
  for (int k = 0; k < 3; ++k) poses.push_back(Pose::look_at({2.0 * k, 0.0, 10.0}, {2.0 * k, 0.0, 0.0}, {0, 1, 0}));
  const std::vector<Eigen::Vector3d> pts{{0, 0, 0}, {1, 1, 0.5}, {2, -1, 0}, {3, 0.5, -0.5}, {4, -0.5, 0.2}};
  std::string cams = "# Camera list\n1 PINHOLE 64 48 50 50 32 24\n", imgs = "# Image list\n", p3d = "# 3D points\n";
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix3d r = poses[k].world_from_cam.transpose();
    const Eigen::Quaterniond q(r);
    const Eigen::Vector3d t = -r * poses[k].centre;
    imgs += fmt::format("{} {} {} {} {} {} {} {} 1 img{}.png\n", k + 1, q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z(), k);
    std::string line;
    for (std::size_t j = 0; j < pts.size(); ++j) {
      const Eigen::Vector2d px = *cam.project(poses[k].cam_from_world_point(pts[j])) + Eigen::Vector2d(0.3, 0.0);
      line += fmt::format("{} {} {} ", px.x() + 0.5, px.y() + 0.5, j + 1);  // COLMAP's pixel centres at +0.5
    }
    imgs += line + "\n";
    cv::imwrite((images / fmt::format("img{}.png", k)).string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 120, 60)));
  }
  for (std::size_t j = 0; j < pts.size(); ++j) p3d += fmt::format("{} {} {} {} 128 128 128 0.3 1 {} 2 {} 3 {}\n", j + 1, pts[j].x(), pts[j].y(), pts[j].z(), j, j, j);
  test::write_file(model / "cameras.txt", cams);
  test::write_file(model / "images.txt", imgs);
  test::write_file(model / "points3D.txt", p3d);
  cv::imwrite((images / "img3.png").string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 0)));  // an image the model lacks
  Result r = pitlab(dir, "import colmap " + model.string() + " --images " + images.string() + " -o " + (dir / "rec").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("3 of 4 images registered, 5 points, reprojection RMSE 0.300 px"));
  const json rec = json::parse(test::read_file(dir / "rec/reconstruction.json"));
  EXPECT_EQ(rec["imported_from"]["tool"], "COLMAP");
  EXPECT_NEAR(rec["components"][0]["reprojection_rmse_px"].get<double>(), 0.3, 1e-9);
  for (const auto& im : rec["images"]) {
    if (!im.contains("centre_m")) {
      EXPECT_EQ(im["name"], "img3.png");
      continue;
    }
    const int k = im["name"].get<std::string>()[3] - '0';
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(im["centre_m"][a].get<double>(), poses[k].centre[a], 1e-9);
  }
  EXPECT_TRUE(fs::exists(dir / "rec/colmap/images.txt"));

  // Bad input: a binary model, a model image that is not among the images, one whose file is
  // missing, images of another size.
  fs::create_directories(dir / "bin");
  test::write_file(dir / "bin/cameras.bin", "");
  expect_one_line_error(pitlab(dir, "--log-level warn import colmap " + (dir / "bin").string() + " --images " + images.string() + " -o " + (dir / "x").string()),
                        {"binary COLMAP model", "model_converter"});
  test::write_file(dir / "list.csv", "name\nimg0.png\nimg1.png\n");
  expect_one_line_error(pitlab(dir, "--log-level warn import colmap " + model.string() + " --images " + images.string() + " --images-csv " +
                                        (dir / "list.csv").string() + " -o " + (dir / "x").string()),
                        {"img2.png", "not among the survey's images"});
  fs::remove(images / "img1.png");
  test::write_file(dir / "list.csv", "name\nimg0.png\nimg1.png\nimg2.png\n");
  expect_one_line_error(pitlab(dir, "--log-level warn import colmap " + model.string() + " --images " + images.string() + " --images-csv " +
                                        (dir / "list.csv").string() + " -o " + (dir / "x").string()),
                        {"img1.png", "not found"});
  cv::imwrite((images / "img1.png").string(), cv::Mat(40, 64, CV_8UC3, cv::Scalar(0, 0, 0)));
  cv::imwrite((images / "img0.png").string(), cv::Mat(40, 64, CV_8UC3, cv::Scalar(0, 0, 0)));
  expect_one_line_error(pitlab(dir, "--log-level warn import colmap " + model.string() + " --images " + images.string() + " -o " + (dir / "x").string()),
                        {"64 x 40 px", "64 x 48 px"});
  EXPECT_FALSE(fs::exists(dir / "x"));
}

// An OpenDroneMap cloud in coords.txt's offset coordinates comes back in UTM with the offset
// added; a plain cloud needs its frame stated.
TEST(Cli, ImportOdmAndPlainClouds) {
  TempDir dir;
  fs::create_directories(dir / "odm/odm_georeferencing");
  fs::create_directories(dir / "odm/odm_filterpoints");
  test::write_file(dir / "odm/odm_georeferencing/coords.txt", "WGS84 UTM 34N\n350000 5260000\n");
  PointCloud c;
  c.positions = {{10.0, 20.0, 100.0}, {-5.5, 7.25, 101.0}};
  write_cloud(dir / "odm/odm_filterpoints/point_cloud.ply", c);
  Result r = pitlab(dir, "import odm " + (dir / "odm").string() + " -o " + (dir / "o").string());
  ASSERT_EQ(r.code, 0) << r.err;
  PointCloud u = read_cloud(dir / "o/cloud.ply");
  EXPECT_EQ(u.frame, Frame::utm(34, true));
  EXPECT_NEAR(u.positions[0].x(), 350010.0, 1e-9);
  EXPECT_NEAR(u.positions[1].y(), 5260007.25, 1e-9);
  EXPECT_NEAR(u.positions[1].z(), 101.0, 1e-9);
  const json j = json::parse(test::read_file(dir / "o/import.json"));
  EXPECT_EQ(j["tool"], "OpenDroneMap");
  EXPECT_TRUE(j["offset_added"].get<bool>());
  test::write_file(dir / "odm/odm_georeferencing/coords.txt", "WGS84 UTM 34Q\n350000 5260000\n");
  expect_one_line_error(pitlab(dir, "--log-level warn import odm " + (dir / "odm").string() + " -o " + (dir / "o2").string()),
                        {"coords.txt:1", "34Q", "UTM zone"});

  // A plain cloud without a frame: refused; with one: kept, or converted (--to).
  write_cloud(dir / "plain.ply", c);
  expect_one_line_error(pitlab(dir, "--log-level warn import ply " + (dir / "plain.ply").string() + " -o " + (dir / "p").string()),
                        {"plain.ply", "names no frame", "--frame"});
  r = pitlab(dir, "import ply " + (dir / "plain.ply").string() + " --frame 'ENU(47.5,19.0,100)' --to 'ENU(47.5,19.0,100)' -o " + (dir / "p").string());
  ASSERT_EQ(r.code, 0) << r.err;
  u = read_cloud(dir / "p/cloud.ply");
  EXPECT_EQ(u.frame, Frame::enu({47.5, 19.0, 100.0}));
  EXPECT_LT((u.positions[1] - c.positions[1]).norm(), 1e-9);
}

}  // namespace
}  // namespace pitlab

// `pitlab sweep` on the fast pool study: a small ray-cast sweep (two flying heights, two
// repetitions, a study-key axis whose second value fails at run time, the georeferencing error
// switched off for the budget) run locally, resumed, collected; what its numbers must show by the
// physics of the error model and by the files the runs wrote; bad sweeps.
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include "../core/test_util.hpp"
#include "pitlab/core/process.hpp"
#include "pitlab/core/quote.hpp"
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

std::size_t lines(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

fs::path write_sweep(const TempDir& dir, const std::string& name, const std::string& body) {
  const fs::path p = dir / (name + ".yaml");
  test::write_file(p, fmt::format("name: {}\nstudy: {}\n{}", name, (kSource / "scenes/studies/pool_raycast.yaml").string(), body));
  return p;
}

TEST(Sweep, LocalRaycastSweepResumesIsolatesFailuresAndReportsItsChecks) {
  TempDir dir;
  // Every 4th pixel: a run takes about a second. dsm.resolution_m 1e-4 m would make 3e11 cells:
  // valid for the study file, refused by the dsm stage, so those runs fail and the rest go on.
  const fs::path file = write_sweep(dir, "small",
                                    "set: {flight.raycast.spacing_px: 4.0}\n"
                                    "axes:\n  flight.plan.altitude_agl_m: [25, 40]\n  dsm.resolution_m: [0.05, 0.0001]\n"
                                    "repetitions: 2\nseed: 3\n"
                                    "budget:\n  georeferencing: {flight.gcp_survey.sigma_h_m: 0, flight.gcp_survey.sigma_v_m: 0}\n");
  const fs::path out = dir / "out";
  const Result r = pitlab(dir, "sweep " + file.string() + " -o " + out.string() + " -j 2");
  EXPECT_EQ(r.code, 1) << r.out << r.err;  // some runs failed
  EXPECT_THAT(r.out, HasSubstr("sweep:   12 runs, 0 finished before, 12 to run, 2 at a time"));
  EXPECT_THAT(r.out, HasSubstr("runs:    8 ok, 4 failed, 0 not run, of 12"));
  EXPECT_THAT(r.err, HasSubstr("run c001_r00 failed: study: stage 'dsm' failed"));
  const json s = read_json_file(out / "report/sweep.json");
  EXPECT_EQ(s["schema"], "pitlab.sweep");

  // Seeds: common random numbers (repetition r has one seed in every configuration), different
  // between repetitions; each run's study carries its seed.
  std::map<std::string, json> by_id;
  for (const auto& run : s["runs"]) by_id[run["id"].get<std::string>()] = run;
  ASSERT_EQ(by_id.size(), 12u);
  EXPECT_EQ(by_id["c000_r00"]["seed"], by_id["c002_r00"]["seed"]);
  EXPECT_NE(by_id["c000_r00"]["seed"], by_id["c000_r01"]["seed"]);
  EXPECT_THAT(test::read_file(out / "runs/c002_r01/study.yaml"), HasSubstr(fmt::format("seed: {}", by_id["c002_r01"]["seed"].get<std::uint64_t>())));
  EXPECT_EQ(by_id["c001_r01"]["status"], "failed");
  EXPECT_EQ(by_id["c002_r00"]["values"]["flight.plan.altitude_agl_m"], 40);

  // The error model's physics: the depth error grows with the square of the distance, so the
  // DSM's NMAD over the flat deck and floor is larger at 40 m than at 25 m (1.6 x measured; the
  // TIN and the walls dilute the 2.6 x of the noise alone).
  const auto nmad = [&](const char* id) { return by_id[id]["metrics"]["dsm.error.nmad_m"].get<double>(); };
  EXPECT_GT(nmad("c002_r00"), 1.3 * nmad("c000_r00"));
  EXPECT_GT(nmad("c002_r01"), 1.3 * nmad("c000_r01"));

  // The budget run without georeferencing error: its flight drew a zero offset and states a zero
  // datum sigma, so its volume has no systematic uncertainty.
  const json g = read_json_file(out / "runs/b_no_georeferencing_r00/flight/georef.json");
  for (int a = 0; a < 3; ++a) EXPECT_EQ(g["georef_offset_m"][a].get<double>(), 0.0);
  EXPECT_EQ(by_id["b_no_georeferencing_r00"]["metrics"]["volume.sigma_m3"].get<double>(), 0.0);
  const json& b = s["budget"]["volume.error_pct"];
  EXPECT_EQ(b["runs_all"].get<int>(), 2);
  EXPECT_NEAR(b["sources"][0]["rms_without"].get<double>(), b["rms_none"].get<double>(), 1e-12) << "one source: off = all off";
  // The rms over configuration 0's runs, recomputed from the table.
  const double e0 = by_id["c000_r00"]["metrics"]["volume.error_pct"].get<double>(), e1 = by_id["c000_r01"]["metrics"]["volume.error_pct"].get<double>();
  EXPECT_NEAR(b["rms_all"].get<double>(), std::sqrt((e0 * e0 + e1 * e1) / 2), 1e-12);

  // Coverage: the runs with a stated volume sigma, recounted.
  int inside = 0, n = 0;
  for (const auto& run : s["runs"])
    if (run["budget"] == "" && run["metrics"].contains("volume.uncertainty.truth_within_95"))
      ++n, inside += run["metrics"]["volume.uncertainty.truth_within_95"].get<double>() > 0.5;
  EXPECT_EQ(n, 4);
  EXPECT_EQ(s["coverage"]["volume"]["runs"].get<int>(), n);
  EXPECT_EQ(s["coverage"]["volume"]["inside"].get<int>(), inside);

  // The shared stage cache: one scene for every run.
  int scenes = 0;
  for (const auto& e : fs::directory_iterator(out / "cache/stages")) scenes += e.path().filename().string().rfind("scene-", 0) == 0;
  EXPECT_EQ(scenes, 1);
  EXPECT_THAT(test::read_file(out / "runs/c001_r00/log.txt"), HasSubstr("scene: taken from the shared stage cache"));

  // Files: a CSV row per run, the page with its sections.
  EXPECT_EQ(lines(test::read_file(out / "report/runs.csv")), 13u);
  const std::string html = test::read_file(out / "report/sweep.html");
  for (const char* id : {"summary", "coverage", "budget", "charts", "configurations", "failures", "config"})
    EXPECT_THAT(html, HasSubstr(fmt::format("<section id=\"{}\">", id))) << id;
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);

  // Resume: the finished runs are not repeated (the failed ones are tried again) and the
  // numbers are the same.
  const Result again = pitlab(dir, "sweep " + file.string() + " -o " + out.string() + " -j 2");
  EXPECT_THAT(again.out, HasSubstr("sweep:   12 runs, 8 finished before, 4 to run"));
  const json s2 = read_json_file(out / "report/sweep.json");
  for (std::size_t i = 0; i < s["runs"].size(); ++i) EXPECT_EQ(s2["runs"][i]["metrics"], s["runs"][i]["metrics"]) << i;
  // collect alone gives the same table.
  const std::string table = test::read_file(out / "report/runs.csv");
  fs::remove(out / "report/runs.csv");
  const Result c = pitlab(dir, "sweep collect " + out.string());
  EXPECT_EQ(c.code, 1);  // failed runs remain
  EXPECT_EQ(test::read_file(out / "report/runs.csv"), table);

  // GCP-BA's datum rows (a rendered study's report.json georef.datum_truth), counted from two runs'
  // reports given known values here: t_z inside in one of two, the joint statement in both, the
  // RMS of t_z's error / sigma sqrt((0.5^2 + 2.5^2) / 2) = 1.803.
  for (const auto& [id, inside_tz, ratio] : {std::tuple{"c000_r00", true, 0.5}, std::tuple{"c000_r01", false, 2.5}}) {
    json rep = read_json_file(out / "runs" / id / "report/report.json");
    rep["georef"]["datum_truth"] = {{"within_95", {{"tz", inside_tz}}}, {"joint_within_95", true}, {"error_sigmas", {{"tz", ratio}}}};
    test::write_file(out / "runs" / id / "report/report.json", rep.dump());
  }
  pitlab(dir, "sweep collect " + out.string());
  const json s3 = read_json_file(out / "report/sweep.json");
  EXPECT_EQ(s3["coverage"]["datum_tz"]["runs"].get<int>(), 2);
  EXPECT_EQ(s3["coverage"]["datum_tz"]["inside"].get<int>(), 1);
  EXPECT_EQ(s3["coverage"]["datum_joint"]["inside"].get<int>(), 2);
  EXPECT_NEAR(s3["configurations"][0]["metrics"]["georef.datum_truth.error_sigmas.tz"]["rms"].get<double>(), std::sqrt((0.25 + 6.25) / 2), 1e-12);
}

// A dry run plans without running: integer keys stay integers (the YAML round trip of the axis
// values), study keys go into the study, scene and flight keys into its set.
TEST(Sweep, DryRunWritesThePlanAndTheRunStudies) {
  TempDir dir;
  const fs::path file = write_sweep(dir, "plan", "axes:\n  scene.targets.count: [6, 12]\n  dsm.method: [tin, median]\nrepetitions: 3\n");
  const Result r = pitlab(dir, "sweep " + file.string() + " -o " + (dir / "o").string() + " --dry-run");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("sweep:   12 runs planned"));
  EXPECT_THAT(r.out, HasSubstr("(4 configurations x 3 repetitions)"));
  const std::string y = test::read_file(dir / "o/runs/c003_r02/study.yaml");
  EXPECT_THAT(y, HasSubstr("scene.targets.count: 12\n"));
  EXPECT_THAT(y, HasSubstr("method: median"));
  EXPECT_EQ(read_json_file(dir / "o/sweep.json")["runs"].size(), 12u);
  EXPECT_FALSE(fs::exists(dir / "o/runs/c000_r00/scene"));
}

// A realism profile is a study key like any other, so it can be an axis: each run's study names
// its profile, the plan checks every value (an unknown profile fails before any run, at the axis).
TEST(Sweep, RealismProfileIsAnAxis) {
  TempDir dir;
  const fs::path file = write_sweep(dir, "profiles", "axes:\n  realism: [ideal, consumer_drone]\n");
  Result r = pitlab(dir, "sweep " + file.string() + " -o " + (dir / "o").string() + " --dry-run");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("sweep:   2 runs planned"));
  EXPECT_THAT(test::read_file(dir / "o/runs/c001_r00/study.yaml"), HasSubstr("realism: consumer_drone"));
  const fs::path bad = write_sweep(dir, "badprofile", "axes:\n  realism: [ideal, sunny]\n");
  r = pitlab(dir, "--log-level warn sweep " + bad.string() + " -o " + (dir / "o2").string() + " --dry-run");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("badprofile.yaml:4"));
  EXPECT_THAT(r.err, HasSubstr("no realism profile 'sunny'"));
}

// budget_mode on: the base has both sources off (perfect GCP survey, no matching noise), each
// budget run switches one on alone, the last both. What each source must do follows from its
// model: the georeferencing draw is a rigid shift of the whole cloud, so it moves the volume (by
// dz x area: the datum's 2.2 cm over 779 m^2 is 3.5 % of the pool) and leaves the DSM's NMAD
// exactly as it was; the matching noise roughens the DSM and biases the volume only a little
// (the TIN across noisy wall points: measured 0.3 %). Measured contributions to the volume's mean
// square: 6.4 (georeferencing) against 0.72 (matching) %^2, so the bound is 3x; to the NMAD's:
// 2e-3 m^2 against 1e-29.
TEST(Sweep, BudgetModeOnSwitchesEachSourceOnAlone) {
  TempDir dir;
  const fs::path file = write_sweep(dir, "on",
                                    "set: {flight.raycast.spacing_px: 4.0, flight.gcp_survey.sigma_h_m: 0, flight.gcp_survey.sigma_v_m: 0, "
                                    "flight.raycast.matching_sigma_px: 0}\n"
                                    "axes:\n  flight.plan.altitude_agl_m: [30]\nrepetitions: 3\nseed: 5\nbudget_mode: on\n"
                                    "budget:\n  georeferencing: {flight.gcp_survey.sigma_h_m: 0.025, flight.gcp_survey.sigma_v_m: 0.05}\n"
                                    "  matching: {flight.raycast.matching_sigma_px: 0.5}\n");
  const Result r = pitlab(dir, "--log-level warn sweep " + file.string() + " -o " + (dir / "o").string() + " -j 2");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  for (const char* id : {"c000_r02", "b_only_georeferencing_r00", "b_only_matching_r02", "b_all_r01"})
    EXPECT_TRUE(fs::exists(dir / "o/runs" / id / "report/report.json")) << id;
  const json b = read_json_file(dir / "o/report/sweep.json")["budget"];
  auto source = [&](const std::string& metric, const std::string& name) {
    for (const auto& x : b.at(metric).at("sources"))
      if (x.at("name") == name) return x.at("mean_square_contribution").get<double>();
    ADD_FAILURE() << name;
    return 0.0;
  };
  EXPECT_EQ(b.at("volume.error_pct").at("mode"), "on");
  EXPECT_GT(source("volume.error_pct", "georeferencing"), 3 * std::abs(source("volume.error_pct", "matching")));
  EXPECT_GT(source("dsm.error.nmad_m", "matching"), 1e-4);
  EXPECT_LT(std::abs(source("dsm.error.nmad_m", "georeferencing")), 1e-12);
  EXPECT_GT(b.at("volume.error_pct").at("rms_all").get<double>(), b.at("volume.error_pct").at("rms_none").get<double>());
  const std::string html = test::read_file(dir / "o/report/sweep.html");
  EXPECT_THAT(html, HasSubstr("RMS with it alone on"));
  EXPECT_THAT(html, HasSubstr("alt=\"error budget of volume.error_pct\""));  // the bar chart
}

// Issue 28: `sweep --slurm` handed popen an unquoted path and wrote the folder's name into
// #SBATCH lines. A sweep folder named with quotes, command substitutions and a newline followed
// by a command is submitted with its name as data: sbatch (a stand-in that records its argv)
// gets each option as one argument, and the array task's script, run by bash, hands pitlab the
// folder exactly (pitlab reads the sweep's plan from it and refuses the out-of-range index).
TEST(Sweep, SlurmSubmissionPassesHostileFolderNamesAsData) {
  TempDir dir;
  test::write_file(dir / "sbatch", fmt::format("#!/bin/sh\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done > {}\necho 4242\n", (dir / "args.txt").string()));
  fs::permissions(dir / "sbatch", fs::perms::owner_all);
  // Each command would create PWNED in the working directory (the test's, or `dir` for the task).
  const fs::path out = dir / "o' $(touch PWNED) `touch PWNED`\ntouch PWNED\n#x";
  const fs::path file = write_sweep(dir, "slurm", "axes:\n  flight.plan.altitude_agl_m: [30]\n");
  const Result r = pitlab(dir, "sweep " + file.string() + " -o " + shell_quote(out.string()) + " --slurm --sbatch " + (dir / "sbatch").string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("submitted Slurm job array 4242"));
  const std::string args = test::read_file(dir / "args.txt");
  EXPECT_THAT(args, HasSubstr("--parsable\n"));
  EXPECT_THAT(args, HasSubstr("\n--array=0\n"));
  EXPECT_THAT(args, HasSubstr("\n--job-name=pitlab-o____touch_PWNED___touch_PWNED__touch_PWNED__x\n"));  // a tidy job name
  EXPECT_THAT(args, HasSubstr("\n" + (out / "slurm" / "array.sh").string() + "\n"));
  ProcessOptions o;
  o.capture = true;
  o.cwd = dir.path();
  const ProcessResult task = run_process({"env", "SLURM_ARRAY_TASK_ID=7", "bash", (out / "slurm" / "array.sh").string()}, o);
  EXPECT_EQ(task.exit_code, 1) << task.output;
  EXPECT_THAT(task.output, HasSubstr("index 7 is outside the sweep's 1 runs"));
  EXPECT_FALSE(fs::exists(dir / "PWNED"));
  EXPECT_FALSE(fs::exists("PWNED"));
}

TEST(SweepBadInput, AxesSizesAndSlurmNameTheProblem) {
  TempDir dir;
  auto error_of = [&](const std::string& body, const std::string& extra = "") {
    const fs::path f = write_sweep(dir, "bad", body);
    return pitlab(dir, "--log-level warn sweep " + f.string() + " -o " + (dir / "o").string() + extra);
  };
  auto expect_error = [](const Result& r, std::initializer_list<std::string> parts) {
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
    for (const auto& p : parts) EXPECT_THAT(r.err, HasSubstr(p));
  };
  expect_error(error_of("axes:\n  flight.plan.altitud_agl_m: [30, 40]\n"), {"bad.yaml:4", "axis 'flight.plan.altitud_agl_m' = 30", "altitud_agl_m"});
  expect_error(error_of("axes:\n  dsm.resolutio_m: [1]\n"), {"bad.yaml:4", "axis 'dsm.resolutio_m'", "resolutio_m"});
  expect_error(error_of("axes:\n  flight.plan.altitude_agl_m: []\n"), {"bad.yaml:4", "no values"});
  expect_error(error_of("axes:\n  flight.plan.altitude_agl_m: {min: 20, max: 40}\n"), {"bad.yaml:4", "random"});
  expect_error(error_of("axes:\n  flight.plan.altitude_agl_m: [20, 30, 40]\nrepetitions: 10\nmax_runs: 20\n"), {"30 runs exceed", "--yes"});
  expect_error(error_of("axes:\n  flight.plan.altitude_agl_m: [20]\nsed: 3\n"), {"bad.yaml:5", "sed"});
  expect_error(error_of("axes:\n  flight.plan.altitude_agl_m: [20]\nbudget_mode: sideways\n"), {"bad.yaml:5", "budget_mode", "off or on"});
  expect_error(error_of("axes:\n  flight.plan.altitude_agl_m: [20]\n", " --slurm --sbatch /nonexistent/sbatch"), {"not found", "without --slurm"});
  EXPECT_FALSE(fs::exists(dir / "o/runs/c000_r00/report"));
}

}  // namespace
}  // namespace pitlab

#include "sweep.hpp"

#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/process.hpp"
#include "pitlab/core/progress.hpp"
#include "pitlab/core/quote.hpp"
#include "pitlab/core/rng.hpp"
#include "pitlab/core/text.hpp"
#include "pitlab/core/version.hpp"
#include "pitlab/reports/sweep.hpp"
#include "pitlab/validation/accuracy.hpp"
#include "pitlab/validation/gates.hpp"
#include "study.hpp"

namespace pitlab::cli::sweep {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// What a sweep collects from each run's report.json when the sweep names no metrics (those a
// run's report lacks stay empty: a ray-cast study has no check points, a pool no ICP).
const std::vector<std::string> kDefaultMetrics{
    "volume.error_pct",           "volume.sigma_m3",      "volume.uncertainty.error_sigmas", "volume.uncertainty.truth_within_95",
    "check.rmse_h_m",             "check.rmse_v_m",       "dsm.error.median_m",              "dsm.error.nmad_m",
    "dsm.error.rmse_m",           "cloud.error.rmse_v_m", "reconstruction.reprojection_rmse_px",
    "icp.registration_error_v_m", "m3c2.internal.interval_coverage", "m3c2.external_test.interval_coverage", "m3c2.ep.interval_coverage", "gsd_m",
    "georef.helmert_truth.within_95.tx", "georef.helmert_truth.within_95.ty", "georef.helmert_truth.within_95.tz",
    "georef.helmert_truth.within_95.rx", "georef.helmert_truth.within_95.ry", "georef.helmert_truth.within_95.rz",
    "georef.helmert_truth.within_95.scale", "georef.datum_truth.within_95.rx", "georef.datum_truth.within_95.ry",
    "georef.datum_truth.within_95.rz", "georef.datum_truth.within_95.tx", "georef.datum_truth.within_95.ty", "georef.datum_truth.within_95.tz",
    "georef.datum_truth.within_95.scale", "georef.datum_truth.joint_within_95", "georef.datum_truth.error_sigmas.rx",
    "georef.datum_truth.error_sigmas.ry", "georef.datum_truth.error_sigmas.rz", "georef.datum_truth.error_sigmas.tx", "georef.datum_truth.error_sigmas.ty",
    "georef.datum_truth.error_sigmas.tz", "georef.datum_truth.error_sigmas.scale",
    "doming.dsm.dome_height_m", "doming.dsm.significant",
    "icp.truth.within_95.rx", "icp.truth.within_95.ry", "icp.truth.within_95.rz", "icp.truth.within_95.tx", "icp.truth.within_95.ty",
    "icp.truth.within_95.tz", "icp.truth.error_sigmas.rx", "icp.truth.error_sigmas.ry", "icp.truth.error_sigmas.rz", "icp.truth.error_sigmas.tx",
    "icp.truth.error_sigmas.ty", "icp.truth.error_sigmas.tz"};

// A value for a YAML document (JSON is YAML). yaml_to_json reads every number as a double; a
// whole number is written back without its ".0", so that integer keys (targets.count) accept it
// and double keys read it the same.
YAML::Node to_yaml(json v) {
  if (v.is_number_float() && std::isfinite(v.get<double>()) && std::floor(v.get<double>()) == v.get<double>() && std::abs(v.get<double>()) < 9.0e15)
    v = static_cast<long long>(v.get<double>());
  return YAML::Load(v.dump());
}

std::string value_text(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

// The run's study: the base study's document with its file paths made absolute (the run's
// study.yaml lives in the run's folder), its name and seed replaced and the axis values set:
// scene.* and flight.* keys into its `set`, other keys into the study itself.
YAML::Node run_document(const Sweep& s, const json& values, std::uint64_t seed, const std::string& name, const Location& where) {
  YAML::Node doc = YAML::LoadFile(s.study.string());
  const fs::path base = s.study.parent_path();
  auto absolute = [&](YAML::Node parent, const char* key) {
    if (parent && parent.IsMap() && parent[key] && parent[key].IsScalar())
      parent[key] = fs::weakly_canonical(base / parent[key].as<std::string>()).string();
  };
  for (const char* k : {"scene", "flight", "gates"}) absolute(doc, k);
  // A realism profile given as a file (a bare name is a shipped profile).
  if (doc["realism"] && doc["realism"].IsScalar() && doc["realism"].as<std::string>().ends_with(".yaml")) absolute(doc, "realism");
  if (doc["reconstruction"])
    for (const char* k : {"model", "fused", "cloud"}) absolute(doc["reconstruction"], k);
  doc["name"] = name;
  doc["seed"] = seed;
  json all = s.set;
  for (const auto& [key, value] : values.items()) all[key] = value;
  for (const auto& [key, value] : all.items()) {
    if (key.rfind("scene.", 0) == 0 || key.rfind("flight.", 0) == 0) {
      if (!doc["set"] || !doc["set"].IsMap()) doc["set"] = YAML::Node(YAML::NodeType::Map);
      doc["set"][key] = to_yaml(value);
    } else {
      study::set_dotted(doc, key, to_yaml(value), where);
    }
  }
  return doc;
}

// Loads the study a document describes, so that a bad key or value fails before any run does.
void check_document(const YAML::Node& doc, const Location& where, const std::string& what) {
  study::load_text_at(YAML::Dump(doc) + "\n", [](const fs::path& p) { (void)study::load_study(p); }, "the run's study", where, what);
}

// A dotted path into a report (validation/gates.hpp's metric_value), true/false counting as 1/0.
std::optional<double> metric_of(const json& report, const std::string& path) {
  std::string pointer = "/" + path;
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  try {
    const json::json_pointer at(pointer);
    if (report.contains(at) && report.at(at).is_boolean()) return report.at(at).get<bool>() ? 1.0 : 0.0;
  } catch (const json::exception&) {  // not a path JSON pointers take (an index into an object...): not a boolean
  }
  return validation::metric_value(report, path);
}

// n, mean, sample sd (none for one value), RMS, min, max (validation/accuracy.hpp's statistics).
json stats_of(const std::vector<double>& v) {
  if (v.empty()) return {{"n", 0}};
  const validation::DemErrorStats st = validation::dem_error_stats(v);
  return {{"n", st.n}, {"mean", st.mean}, {"sd", st.n > 1 ? json(st.sd) : json(nullptr)}, {"rms", st.rmse}, {"min", st.min}, {"max", st.max}};
}

// Wilson's score interval for a binomial proportion k / n at 95 % (Wilson 1927): whether a
// stated 95 % interval's empirical coverage is consistent with 0.95 over n runs.
std::pair<double, double> wilson95(int k, int n) {
  if (n == 0) return {0.0, 1.0};
  const double z = 1.959964, p = static_cast<double>(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2) / (1 + z2n), half = z / (1 + z2n) * std::sqrt(p * (1 - p) / n + z2n / (4.0 * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

fs::path run_dir(const fs::path& out, const std::string& id) { return out / "runs" / id; }

json read_runs(const fs::path& out) {
  const fs::path plan = out / "sweep.json";
  if (!fs::exists(plan)) throw Error(fmt::format("{}: not a sweep folder (no sweep.json): run pitlab sweep SWEEP.yaml -o {} first", out.string(), out.string()));
  return read_json(plan);
}

bool finished(const fs::path& dir, const std::string& study_yaml) {
  if (!fs::exists(dir / "run.json") || !fs::exists(dir / "report/report.json")) return false;
  const json r = read_json(dir / "run.json");
  return r.value("status", "") == "ok" && r.value("study_fnv1a64", "") == fmt::format("{:016x}", fnv1a64(study_yaml));
}

// Runs one run's study in its folder and records run.json; returns true when it produced a report.
bool execute(const fs::path& out, const json& run, const std::string& log_level, int threads, bool echo, std::string* error) {
  const fs::path dir = run_dir(out, run.at("id").get<std::string>());
  const std::string yaml = read_file(dir / "study.yaml");
  fs::remove(dir / "report/report.json");  // a report left by an earlier, interrupted run must not count
  std::vector<std::string> args{"--log-level", log_level};
  if (threads > 0) args.insert(args.end(), {"--threads", std::to_string(threads)});
  args.insert(args.end(), {"study", "study.yaml", "-o", ".", "--shared-cache", fs::absolute(out / "cache/stages").string()});
  const auto t0 = std::chrono::steady_clock::now();
  const study::ChildResult r = study::run_child(args, dir, dir / "log.txt", echo);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool ok = fs::exists(dir / "report/report.json");
  *error = ok ? "" : (r.error.empty() ? fmt::format("exit code {}", r.exit_code) : r.error);
  json j{{"schema", "pitlab.sweep_run"}, {"schema_version", 1}, {"id", run.at("id")},
         {"status", ok ? "ok" : study::interrupted() ? "interrupted" : "failed"},
         {"exit_code", r.exit_code}, {"gates_failed", ok && r.exit_code == 1}, {"error", *error}, {"seconds", seconds},
         {"finished_utc", utc_now_iso8601()}, {"study_fnv1a64", fmt::format("{:016x}", fnv1a64(yaml))}, {"log", "log.txt"}};
  write_text_atomically(dir / "run.json", j.dump(1) + "\n");
  return ok;
}

std::string find_program(const std::string& name) {
  if (name.find('/') != std::string::npos) return fs::exists(name) ? name : "";
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  for (std::string d; std::getline(ss, d, ':');)
    if (!d.empty() && fs::exists(fs::path(d) / name)) return (fs::path(d) / name).string();
  return "";
}

}  // namespace

std::uint64_t run_seed(const Sweep& s, int configuration, int repetition) {
  // 48 bits: exact in every JSON reader and short enough to read in a table.
  const std::string stream = s.common_seeds ? fmt::format("repetition {}", repetition) : fmt::format("configuration {} repetition {}", configuration, repetition);
  return derive_seed(s.seed, stream) >> 16;
}

Sweep load_sweep(const fs::path& file) {
  const ConfigNode root = ConfigNode::load(file);
  Sweep s;
  s.file = file;
  s.config = yaml_to_json(root.yaml());
  s.name = root.require<std::string>("name");
  s.study = fs::weakly_canonical(file.parent_path() / root.require<std::string>("study"));
  if (!fs::is_regular_file(s.study)) throw root.error_at("study", "no such file: " + s.study.string());
  (void)study::load_study(s.study);  // the base study itself (its errors name its own file)
  if (root.has("design")) {
    if (root.yaml()["design"].IsScalar()) {
      const std::string d = root.require<std::string>("design");
      if (d != "grid") throw root.error_at("design", "expected grid or {random: N} (got '" + d + "')");
    } else {
      const ConfigNode d = root.require_child("design");
      s.design = Sweep::Design::Random;
      s.random_points = d.require<int>("random", Range::closed(1, 1000000));
      d.finish();
    }
  }
  if (auto set = root.child("set")) {
    if (!set->yaml().IsMap()) throw root.error_at("set", "expected overrides {dotted.key: value, ...}");
    s.set = yaml_to_json(set->yaml());
    check_document(run_document(s, json::object(), 1, s.name, root.location_of("set")), root.location_of("set"), "set");
  }
  const ConfigNode axes = root.require_child("axes");
  if (!axes.yaml().IsMap() || axes.yaml().size() == 0) throw root.error_at("axes", "give at least one axis: a dotted key and its values");
  for (const auto& kv : axes.yaml()) {
    Axis a;
    a.key = kv.first.as<std::string>();
    const Location where = axes.location_of(a.key);
    if (kv.second.IsSequence()) {
      for (const auto& v : kv.second) a.values.push_back(yaml_to_json(v));
      if (a.values.empty()) throw InputError(where, fmt::format("axis '{}' has no values", a.key));
    } else if (kv.second.IsMap() && kv.second["min"] && kv.second["max"] && kv.second.size() == 2) {
      if (s.design != Sweep::Design::Random) throw InputError(where, fmt::format("axis '{}': a {{min, max}} range needs design: {{random: N}}", a.key));
      a.range = {kv.second["min"].as<double>(), kv.second["max"].as<double>()};
      if (!(a.range->first <= a.range->second)) throw InputError(where, fmt::format("axis '{}': min > max", a.key));
      a.values = {a.range->first, a.range->second};  // checked at both ends
    } else {
      throw InputError(where, fmt::format("axis '{}': expected a list of values (or {{min, max}} with a random design)", a.key));
    }
    // Every value checked alone against the base study: a key the scene, flight or study does
    // not know, or a value out of its range, fails here with the reader's message.
    for (const auto& v : a.values) check_document(run_document(s, json{{a.key, v}}, 1, s.name, where), where, fmt::format("axis '{}' = {}", a.key, value_text(v)));
    s.axes.push_back(a);
  }
  s.repetitions = root.get("repetitions", s.repetitions, Range::closed(1, 100000));
  s.seed = root.get<std::uint64_t>("seed", s.seed);
  const std::string seeds = root.get<std::string>("seeds", "common");
  if (seeds != "common" && seeds != "independent") throw root.error_at("seeds", "expected common or independent (got '" + seeds + "')");
  s.common_seeds = seeds == "common";
  s.max_runs = static_cast<std::size_t>(root.get("max_runs", static_cast<int>(s.max_runs), Range::closed(1, 100000000)));
  s.metrics = root.has("metrics") ? root.list<std::string>("metrics") : kDefaultMetrics;
  const std::string budget_mode = root.get<std::string>("budget_mode", "off");
  if (budget_mode != "off" && budget_mode != "on") throw root.error_at("budget_mode", "expected off or on (got '" + budget_mode + "')");
  s.budget_on = budget_mode == "on";
  if (auto b = root.child("budget")) {
    for (const auto& kv : b->yaml()) {
      BudgetSource src;
      src.name = kv.first.as<std::string>();
      const Location where = b->location_of(src.name);
      if (!kv.second.IsMap() || kv.second.size() == 0)
        throw InputError(where, fmt::format("budget source '{}': expected the overrides that switch it {}, {{key: value, ...}}", src.name,
                                            s.budget_on ? "on" : "off"));
      src.overrides = yaml_to_json(kv.second);
      check_document(run_document(s, src.overrides, 1, s.name, where), where, fmt::format("budget source '{}'", src.name));
      s.budget.push_back(src);
    }
  }
  root.finish();
  return s;
}

std::vector<Run> expand(const Sweep& s) {
  std::vector<json> configs;
  if (s.design == Sweep::Design::Grid) {
    configs.push_back(json::object());
    for (const auto& a : s.axes) {
      std::vector<json> next;
      for (const auto& c : configs)
        for (const auto& v : a.values) {
          json n = c;
          n[a.key] = v;
          next.push_back(n);
        }
      configs = next;
    }
  } else {
    Rng rng = make_rng(s.seed, "sweep design");
    for (int c = 0; c < s.random_points; ++c) {
      json n = json::object();
      for (const auto& a : s.axes) {
        if (a.range) {
          n[a.key] = std::uniform_real_distribution<double>(a.range->first, a.range->second)(rng);
        } else {
          n[a.key] = a.values[std::uniform_int_distribution<std::size_t>(0, a.values.size() - 1)(rng)];
        }
      }
      configs.push_back(n);
    }
  }
  std::vector<Run> runs;
  const Location where(s.file.string());
  auto add = [&](const std::string& id, int c, int r, const json& values, const std::string& budget) {
    Run run;
    run.id = id, run.configuration = c, run.repetition = r, run.values = values, run.budget = budget;
    run.seed = run_seed(s, c, r);
    run.study_yaml = YAML::Dump(run_document(s, values, run.seed, s.name + "_" + id, where)) + "\n";
    runs.push_back(run);
  };
  for (std::size_t c = 0; c < configs.size(); ++c)
    for (int r = 0; r < s.repetitions; ++r) add(fmt::format("c{:03d}_r{:02d}", c, r), static_cast<int>(c), r, configs[c], "");
  // The error budget at the first configuration: each source switched off, then all of them
  // (what is left: gridding and the method itself); configuration 0's runs are the baseline.
  // With budget_mode on, the other way round: configuration 0 has every source off, each budget
  // run switches one on alone, and the last all of them.
  if (!s.budget.empty()) {
    json every = configs.front();
    const std::string one = s.budget_on ? "only" : "no", last = s.budget_on ? "all" : "none";
    for (const auto& src : s.budget) {
      json v = configs.front();
      for (const auto& [k, x] : src.overrides.items()) v[k] = x, every[k] = x;
      for (int r = 0; r < s.repetitions; ++r) add(fmt::format("b_{}_{}_r{:02d}", one, src.name, r), 0, r, v, one + " " + src.name);
    }
    for (int r = 0; r < s.repetitions; ++r) add(fmt::format("b_{}_r{:02d}", last, r), 0, r, every, last);
  }
  return runs;
}

void prepare(const Sweep& s, const std::vector<Run>& runs, const fs::path& out) {
  fs::create_directories(out / "runs");
  json plan{{"schema", "pitlab.sweep_plan"}, {"schema_version", 1}, {"name", s.name}, {"file", fs::absolute(s.file).string()},
            {"study", s.study.string()}, {"config", s.config}, {"metrics", s.metrics}, {"repetitions", s.repetitions},
            {"seed", s.seed}, {"seeds", s.common_seeds ? "common" : "independent"},
            {"design", s.design == Sweep::Design::Grid ? "grid" : fmt::format("random {}", s.random_points)}};
  json axes = json::array();
  for (const auto& a : s.axes) axes.push_back({{"key", a.key}, {"values", a.range ? json(nullptr) : json(a.values)},
                                               {"range", a.range ? json{a.range->first, a.range->second} : json(nullptr)}});
  plan["axes"] = axes;
  json budget = json::array();
  for (const auto& b : s.budget) budget.push_back({{"name", b.name}, {"overrides", b.overrides}});
  plan["budget"] = budget;
  plan["budget_mode"] = s.budget_on ? "on" : "off";
  json list = json::array();
  for (const auto& r : runs) {
    list.push_back({{"id", r.id}, {"configuration", r.configuration}, {"repetition", r.repetition}, {"seed", r.seed},
                    {"values", r.values}, {"budget", r.budget}});
    const fs::path dir = run_dir(out, r.id);
    fs::create_directories(dir);
    if (!fs::exists(dir / "study.yaml") || read_file(dir / "study.yaml") != r.study_yaml) write_text_atomically(dir / "study.yaml", r.study_yaml);
  }
  plan["runs"] = list;
  write_text_atomically(out / "sweep.json", plan.dump(1) + "\n");
}

int run_local(const std::vector<Run>& runs, const fs::path& out, const LocalOptions& o) {
  const study::RunLock lock(out, "sweep");
  std::vector<const Run*> pending;
  for (const auto& r : runs)
    if (!finished(run_dir(out, r.id), r.study_yaml)) pending.push_back(&r);
  const int jobs = std::max(1, o.jobs);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = o.threads_per_run > 0 ? o.threads_per_run : std::max(1, cores / jobs);
  fmt::print("sweep:   {} runs, {} finished before, {} to run, {} at a time ({} threads each), output {}\n", runs.size(),
             runs.size() - pending.size(), pending.size(), jobs, threads, out.string());
  std::fflush(stdout);
  std::atomic<std::size_t> next{0};
  std::atomic<int> failed{0};
  std::mutex print;
  {
    Progress progress("runs finished", pending.size());
    auto worker = [&]() {
      for (std::size_t i; !study::interrupted() && (i = next++) < pending.size();) {
        const Run& r = *pending[i];
        std::string error;
        const json run{{"id", r.id}};
        if (!execute(out, run, o.log_level, threads, false, &error)) {
          if (study::interrupted()) break;  // not a failure of the run: it is redone next time
          ++failed;
          const std::lock_guard lock(print);
          spdlog::warn("run {} failed: {} (log: {})", r.id, error, (run_dir(out, r.id) / "log.txt").string());
        }
        progress.advance();
      }
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < std::min<int>(jobs, static_cast<int>(pending.size())); ++k) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (study::interrupted()) {
    std::fprintf(stderr, "pitlab: sweep: interrupted by signal %d: finished runs are kept; run the same command again to run the "
                 "rest\n", static_cast<int>(study::interrupted()));
    study::end_as_interrupted();
  }
  return failed.load();
}

int run_one(const fs::path& out, int index, const std::string& log_level, int threads) {
  const json plan = read_runs(out);
  const json& runs = plan.at("runs");
  if (index < 0 || index >= static_cast<int>(runs.size()))
    throw Error(fmt::format("sweep run: index {} is outside the sweep's {} runs", index, runs.size()));
  std::string error;
  const bool ok = execute(out, runs[static_cast<std::size_t>(index)], log_level, threads, true, &error);
  if (!ok) throw Error(fmt::format("sweep run {}: {}", runs[static_cast<std::size_t>(index)].at("id").get<std::string>(), error));
  return 0;
}

std::string submit_slurm(const std::vector<Run>& runs, const fs::path& out, const SlurmOptions& o) {
  const std::string sbatch = find_program(o.sbatch);
  if (sbatch.empty()) throw Error(fmt::format("sweep --slurm: '{}' not found on PATH: install Slurm's client (Debian: slurm-client) or run without --slurm", o.sbatch));
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (!finished(run_dir(out, runs[i].id), runs[i].study_yaml)) pending.push_back(i);
  if (pending.empty()) return "";
  const fs::path dir = fs::absolute(out / "slurm");
  fs::create_directories(dir);
  const fs::path self = fs::read_symlink("/proc/self/exe");
  std::string array = fmt::format("{}", fmt::join(pending, ","));
  if (o.max_parallel > 0) array += fmt::format("%{}", o.max_parallel);
  // Slurm's options go on sbatch's command line and the task's command is shell-quoted: the sweep
  // folder's name and the options are data, never lines of the script (docs/sweeps.md).
  std::string script = "#!/bin/bash\n";
  script += "# One pitlab sweep run per array task (docs/sweeps.md); the run's study shares stages through the sweep's cache.\n";
  script += "# sbatch's options (array, cpus, time, output, partition) are on its command line: see pitlab's log.\n";
  script += fmt::format("exec {} --log-level info sweep run {} --index \"$SLURM_ARRAY_TASK_ID\" --threads {}\n", shell_quote(self.string()),
                        shell_quote(fs::absolute(out).string()), o.cpus_per_task);
  write_text_atomically(dir / "array.sh", script);
  fs::permissions(dir / "array.sh", fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  std::vector<std::string> argv{sbatch, "--parsable"};
  if (o.wait) argv.push_back("--wait");
  std::string job_name = "pitlab-" + out.filename().string();  // squeue's column: letters, digits and . _ - only
  for (char& c : job_name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  argv.insert(argv.end(), {"--job-name=" + job_name, "--array=" + array, fmt::format("--cpus-per-task={}", o.cpus_per_task),
                           "--time=" + o.time, "--output=" + (dir / "%A_%a.out").string()});
  if (!o.partition.empty()) argv.push_back("--partition=" + o.partition);
  argv.push_back((dir / "array.sh").string());
  std::string shown;
  for (const auto& a : argv) shown += (shown.empty() ? "" : " ") + shell_quote(a);
  spdlog::info("sweep --slurm: {}", shown);
  ProcessOptions run;
  run.capture = true;
  const ProcessResult submitted = run_process(argv, run);
  if (submitted.exit_code == 127 && submitted.output.empty()) throw Error("sweep --slurm: cannot run " + sbatch);
  const int status = submitted.exit_code;
  std::string text = submitted.output;
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const std::string last = text.substr(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);
  if (status != 0 && !o.wait) throw Error(fmt::format("sweep --slurm: sbatch failed: {}", last));
  // --parsable prints "jobid[;cluster]" first; with --wait a failed task makes sbatch exit non-zero,
  // which collect then reports run by run.
  const std::string first = text.substr(0, text.find('\n'));
  return first.substr(0, first.find(';'));
}

json collect(const fs::path& out) {
  const json plan = read_runs(out);
  // A sweep that names no metrics takes this build's defaults, so that a newer pitlab collects
  // what it now reports from an older sweep's runs.
  std::vector<std::string> metrics = plan.at("config").contains("metrics") ? plan.at("metrics").get<std::vector<std::string>>() : kDefaultMetrics;
  json runs = json::array();
  int ok = 0, failed = 0, missing = 0;
  for (const auto& r : plan.at("runs")) {
    const fs::path dir = run_dir(out, r.at("id").get<std::string>());
    json row = r;
    json m = json::object();
    if (fs::exists(dir / "run.json")) {
      const json rj = read_json(dir / "run.json");
      row["status"] = rj.value("status", "failed");
      row["error"] = rj.value("error", "");
      row["seconds"] = rj.value("seconds", 0.0);
      row["gates_failed"] = rj.value("gates_failed", false);
    } else {
      row["status"] = "not run";
      ++missing;
    }
    if (row["status"] == "ok" && fs::exists(dir / "report/report.json")) {
      const json rep = read_json(dir / "report/report.json");
      for (const auto& k : metrics)
        if (const auto v = metric_of(rep, k)) m[k] = *v;
      ++ok;
    } else if (row["status"] != "not run") {
      row["status"] = "failed";
      ++failed;
    }
    row["metrics"] = m;
    runs.push_back(row);
  }
  // Metrics that no run reported are dropped (a study of another kind); a metric the sweep
  // named itself must appear in at least one run.
  const bool named = plan.at("config").contains("metrics");
  std::vector<std::string> present;
  for (const auto& k : metrics) {
    const bool any = std::any_of(runs.begin(), runs.end(), [&](const json& r) { return r["metrics"].contains(k); });
    if (any) present.push_back(k);
    else if (named && ok > 0) throw InputError({plan.at("file").get<std::string>()}, fmt::format("metrics: no run's report has '{}'", k));
  }
  // Per configuration (Monte Carlo over the repetitions; budget runs apart).
  std::map<int, json> configs;
  for (const auto& r : runs) {
    if (!r.at("budget").get<std::string>().empty()) continue;
    json& c = configs[r.at("configuration").get<int>()];
    c["configuration"] = r.at("configuration");
    c["values"] = r.at("values");
    c["runs"] = c.value("runs", 0) + 1;
    c["ok"] = c.value("ok", 0) + (r.at("status") == "ok" ? 1 : 0);
  }
  json configurations = json::array();
  for (auto& [id, c] : configs) {
    json st = json::object();
    for (const auto& k : present) {
      std::vector<double> v;
      for (const auto& r : runs)
        if (r.at("budget").get<std::string>().empty() && r.at("configuration").get<int>() == id && r["metrics"].contains(k)) v.push_back(r["metrics"][k].get<double>());
      st[k] = stats_of(v);
    }
    c["metrics"] = st;
    configurations.push_back(c);
  }
  // The Monte Carlo validity check: how often the truth fell inside each stated 95 % interval.
  json coverage = json::object();
  {
    // A yes/no statement per run (the truth inside the interval or not).
    auto binary = [&](const std::string& key, const std::string& label, const std::string& statement) {
      int k = 0, n = 0;
      for (const auto& r : runs)
        if (r.at("budget").get<std::string>().empty() && r["metrics"].contains(key)) ++n, k += r["metrics"][key].get<double>() > 0.5;
      if (n == 0) return;
      // With common seeds the configurations share their draws (repetition r is one draw, seen
      // through every configuration): the independent trials are the repetitions, and the
      // interval is Wilson's for that many, at the observed proportion.
      const bool common = plan.at("seeds") == "common" && configs.size() > 1;
      const int trials = common ? std::min(n, plan.at("repetitions").get<int>()) : n;
      const double share = static_cast<double>(k) / n;
      const auto [lo, hi] = wilson95(static_cast<int>(std::lround(share * trials)), trials);
      coverage[label] = {{"statement", statement}, {"runs", n}, {"inside", k},
                         {"coverage", share}, {"nominal", 0.95}, {"independent_trials", trials},
                         {"trials_note", common ? "common seeds: the configurations share each repetition's draw" : "independent seeds"},
                         {"wilson95", {lo, hi}}, {"consistent", lo <= 0.95 && 0.95 <= hi}};
    };
    binary("volume.uncertainty.truth_within_95", "volume", "volume +- 1.96 sigma_m3 (stated, 95 %)");
    for (const auto& [p, unit] : {std::pair{"tx", "m"}, {"ty", "m"}, {"tz", "m"}, {"rx", "arcsec"}, {"ry", "arcsec"}, {"rz", "arcsec"}, {"scale", "ppm"}})
      binary(std::string("georef.helmert_truth.within_95.") + p, std::string("helmert_") + p,
             fmt::format("Helmert {} +- 1.96 sigma ({}, stated by the adjustment)", p, unit));
    // GCP-BA's block: its datum covariance (the statement the volume carries), not the Helmert
    // step's sigmas before the adjustment, which the helmert_ rows test.
    for (const auto& [p, unit] : {std::pair{"rx", "rad"}, {"ry", "rad"}, {"rz", "rad"}, {"tx", "m"}, {"ty", "m"}, {"tz", "m"}, {"scale", "ln s"}})
      binary(std::string("georef.datum_truth.within_95.") + p, std::string("datum_") + p,
             fmt::format("GCP-BA datum {} +- 1.96 sigma ({}, georef.json datum covariance)", p, unit));
    binary("georef.datum_truth.joint_within_95", "datum_joint", "GCP-BA datum, all 7 parameters: e^T C^-1 e <= chi^2_7(0.95)");
    for (const auto& [p, unit] : {std::pair{"rx", "deg"}, {"ry", "deg"}, {"rz", "deg"}, {"tx", "m"}, {"ty", "m"}, {"tz", "m"}})
      binary(std::string("icp.truth.within_95.") + p, std::string("icp_") + p,
             fmt::format("ICP {} +- 1.96 sigma ({}, icp.json's covariance)", p, unit));
    for (const auto& [key, label, statement] :
         {std::tuple{"m3c2.internal.interval_coverage", "m3c2_internal", "|distance error| <= LoD95 per core point (internal test)"},
          std::tuple{"m3c2.external_test.interval_coverage", "m3c2_external", "|distance error| <= sqrt(3 F) sigma_cr per core point (external test)"},
          std::tuple{"m3c2.ep.interval_coverage", "m3c2_ep",
                     "|distance error| <= LoD95_EP per core point (the registration covariance in quadrature, M3C2-EP)"}}) {
      std::vector<double> v;
      for (const auto& r : runs)
        if (r.at("budget").get<std::string>().empty() && r["metrics"].contains(key)) v.push_back(r["metrics"][key].get<double>());
      if (!v.empty()) coverage[label] = {{"statement", statement}, {"runs", v.size()}, {"coverage", stats_of(v)}, {"nominal", 0.95}};
    }
  }
  // The error budget: mean squares of each error metric over the repetitions, all sources on
  // (configuration 0) against each switched off and all off.
  json budget = json::object();
  if (!plan.at("budget").empty()) {
    const std::vector<std::string> errors{"volume.error_pct", "dsm.error.rmse_m", "dsm.error.nmad_m", "dsm.error.median_m", "check.rmse_h_m", "check.rmse_v_m"};
    for (const auto& k : errors) {
      if (std::find(present.begin(), present.end(), k) == present.end()) continue;
      auto ms = [&](const std::function<bool(const json&)>& pick) {
        std::vector<double> v;
        for (const auto& r : runs)
          if (pick(r) && r["metrics"].contains(k)) v.push_back(r["metrics"][k].get<double>());
        return std::pair{v.empty() ? std::nan("") : std::pow(validation::dem_error_stats(v).rmse, 2), v.size()};
      };
      const bool on = plan.value("budget_mode", "off") == "on";
      auto base = [](const json& r) { return r.at("budget").get<std::string>().empty() && r.at("configuration").get<int>() == 0; };
      auto labelled = [](const std::string& l) { return [l](const json& r) { return r.at("budget").get<std::string>() == l; }; };
      const auto [all, n_all] = on ? ms(labelled("all")) : ms(base);
      const auto [none, n_none] = on ? ms(base) : ms(labelled("none"));
      json sources = json::array();
      for (const auto& b : plan.at("budget")) {
        const std::string name = b.at("name").get<std::string>();
        // off: what the mean square loses without the source; on: what it gains with it alone.
        const auto [ms_it, n] = ms(labelled((on ? "only " : "no ") + name));
        const double contribution = on ? ms_it - none : all - ms_it;
        json src{{"name", name}, {"runs", n}, {"mean_square_contribution", contribution}, {"share", all > 0 ? contribution / all : 0.0}};
        src[on ? "rms_alone" : "rms_without"] = std::sqrt(ms_it);
        sources.push_back(src);
      }
      budget[k] = {{"mode", on ? "on" : "off"}, {"rms_all", std::sqrt(all)}, {"runs_all", n_all}, {"rms_none", std::sqrt(none)}, {"runs_none", n_none},
                   {"share_none", all > 0 ? none / all : 0.0}, {"sources", sources},
                   {"definition", on ? "mean square over the repetitions; a source's contribution is MS(it alone on) - MS(every source off); "
                                       "'none' is configuration 0, every source off"
                                     : "mean square over the repetitions; a source's contribution is MS(all on) - MS(it off); 'none' is what "
                                       "is left with every source off"}};
    }
  }
  json summary{{"schema", "pitlab.sweep"},
               {"schema_version", 1},
               {"generated_utc", utc_now_iso8601()},
               {"name", plan.at("name")},
               {"file", plan.at("file")},
               {"versions", {{"pitlab", kVersion}, {"git_revision", kGitRevision}}},
               {"config", plan.at("config")},
               {"axes", plan.at("axes")},
               {"repetitions", plan.at("repetitions")},
               {"seed", plan.at("seed")},
               {"seeds", plan.at("seeds")},
               {"design", plan.at("design")},
               {"metrics", present},
               {"counts", {{"runs", runs.size()}, {"ok", ok}, {"failed", failed}, {"not_run", missing}}},
               {"runs", runs},
               {"configurations", configurations},
               {"coverage", coverage},
               {"budget", budget}};
  const fs::path dir = out / "report";
  fs::create_directories(dir);
  // runs.csv: one row per run, for spreadsheets.
  std::string csv = "id,configuration,repetition,seed,budget";
  for (const auto& a : plan.at("axes")) csv += "," + a.at("key").get<std::string>();
  csv += ",status,seconds";
  for (const auto& k : present) csv += "," + k;
  csv += ",error\n";
  for (const auto& r : runs) {
    csv += fmt::format("{},{},{},{},{}", r["id"].get<std::string>(), r["configuration"].get<int>(), r["repetition"].get<int>(),
                       r["seed"].get<std::uint64_t>(), r["budget"].get<std::string>());
    for (const auto& a : plan.at("axes")) {
      const std::string key = a.at("key").get<std::string>();
      csv += "," + (r["values"].contains(key) ? value_text(r["values"][key]) : "");
    }
    csv += fmt::format(",{},{:.1f}", r["status"].get<std::string>(), r.value("seconds", 0.0));
    for (const auto& k : present) csv += "," + (r["metrics"].contains(k) ? fmt::format("{:.6g}", r["metrics"][k].get<double>()) : "");
    std::string e = r.value("error", "");
    std::replace(e.begin(), e.end(), ',', ';');
    std::replace(e.begin(), e.end(), '\n', ' ');
    csv += "," + e + "\n";
  }
  write_text_atomically(dir / "runs.csv", csv);
  write_text_atomically(dir / "sweep.json", summary.dump(1) + "\n");
  reports::write_sweep_html(summary, dir / "sweep.html");
  return summary;
}

}  // namespace pitlab::cli::sweep

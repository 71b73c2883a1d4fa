// The study runner: config, stage plan, cached execution. Each stage is a pitlab subcommand run as
// a child process in the study directory, so that a stage's command line in its manifest re-runs
// it by hand, a crashing stage cannot take the runner down, and stages meet only through files.
#include "study.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <iostream>
#include <mutex>
#include <set>
#include <spdlog/spdlog.h>
#include <sstream>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/rng.hpp"
#include "pitlab/core/text.hpp"
#include "pitlab/core/version.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/sim/survey.hpp"
#include "pitlab/validation/gates.hpp"

namespace pitlab::cli::study {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {


// Checks a resolved scene or flight text with its own loader; a problem is reported at the study's
// `set` key when overrides were applied (the resolved file is not the user's).
template <class Loader>
void check_resolved(const std::string& text, const fs::path& original, bool overridden, const Location& set_where, Loader load) {
  if (!overridden) {
    load(original);
    return;
  }
  load_text_at(text, load, original.filename().string() + " (with overrides)", set_where);
}

// Where the shipped realism profiles are: $PITLAB_REALISM_DIR, else the source tree's.
fs::path realism_dir() {
  if (const char* d = std::getenv("PITLAB_REALISM_DIR"); d && *d) return d;
  return PITLAB_REALISM_DIR;
}

std::vector<std::string> realism_profiles() {
  std::vector<std::string> names;
  if (fs::is_directory(realism_dir()))
    for (const auto& e : fs::directory_iterator(realism_dir()))
      if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::uint64_t hash_path(const fs::path& p) {
  if (fs::is_regular_file(p)) return fnv1a64(read_file(p));
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(p))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::string all;
  for (const auto& f : files) all += fmt::format("{}:{:016x}\n", fs::relative(f, p).string(), fnv1a64(read_file(f)));
  return fnv1a64(all);
}

// The volume stage's stable ground (VolumeSpec::stable), before its "-o DIR".
void add_stable(Stage& v, const VolumeSpec& spec) {
  if (spec.stable.empty()) return;
  if (spec.stable == "outside_mask") {
    v.args.insert(v.args.end() - 2, {"--stable-outside", "scene/mask.geojson"});
    v.inputs.push_back("scene/mask.geojson");
  } else {
    v.args.insert(v.args.end() - 2, {"--stable", spec.stable});
    v.inputs.push_back(spec.stable);
  }
  if (spec.correct_bias) v.args.insert(v.args.end() - 2, "--correct-bias");
}

// The stage processes running now (a sweep runs several at once), each the leader of its own
// process group, and the first termination signal this process received. The handler forwards the
// signal to each stage's whole group (the stage and what it started, e.g. povray) and returns:
// the runner then waits for the stages to end before it ends itself (study.hpp, interrupted()).
constexpr int kMaxChildren = 256;
constexpr int kForwarded[] = {SIGINT, SIGTERM, SIGHUP};
std::atomic<pid_t> g_children[kMaxChildren];
volatile std::sig_atomic_t g_signal = 0;
static_assert(std::atomic<pid_t>::is_always_lock_free, "the signal handler reads the pids");

extern "C" void forward_signal(int sig) {
  if (g_signal == 0) g_signal = sig;
  for (auto& c : g_children)
    if (const pid_t p = c.load(); p > 0) ::kill(-p, sig);
}

void install_forwarding() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_handler = forward_signal;
    sigemptyset(&sa.sa_mask);
    for (const int sig : kForwarded) ::sigaction(sig, &sa, nullptr);
  });
}

int register_child(pid_t pid) {
  for (int i = 0; i < kMaxChildren; ++i) {
    pid_t none = 0;
    if (g_children[i].compare_exchange_strong(none, pid)) return i;
  }
  return -1;  // more than kMaxChildren at once: that one is not forwarded to (PDEATHSIG still ends it)
}

}  // namespace

int interrupted() { return g_signal; }

void end_as_interrupted() {
  const int sig = g_signal;
  if (sig == 0) return;
  std::fflush(stdout);
  std::signal(sig, SIG_DFL);
  ::raise(sig);
  ::_exit(128 + sig);  // not reached: the default action ends the process
}

RunLock::RunLock(const fs::path& dir, const std::string& what) {
  fs::create_directories(dir);
  const fs::path path = dir / ".lock";
  // Not close-on-exec: every stage and whatever it starts inherit the descriptor, so the lock is
  // held until the last process of this run has ended, also one the runner could not stop.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd_ < 0) throw Error(fmt::format("{}: cannot create the {} lock {}", dir.string(), what, path.string()));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const std::string holder = read_file(path);
    ::close(fd_);
    fd_ = -1;
    throw Error(fmt::format("{} is in use by another pitlab {} or sweep ({}, or a stage it started that still runs): wait for it or "
                            "stop it, then run again",
                            dir.string(), what, holder.empty() ? "pid unknown" : "pid " + holder));
  }
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
    spdlog::debug("{}: could not record the pid in the lock", path.string());
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // the lock stays with the descriptors stages inherited, until they end
}

// Runs this executable with `args` in `cwd`, copying its stdout and stderr to `log` and, with
// `echo`, to ours.
ChildResult run_child(const std::vector<std::string>& args, const fs::path& cwd, const fs::path& log, bool echo) {
  const fs::path self = fs::read_symlink("/proc/self/exe");
  int out_pipe[2], err_pipe[2];
  // Close-on-exec: a child started by another thread at the same moment must not inherit these
  // pipes (it would hold them open, and this reader would wait for its end too).
  if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0) throw Error("study: cannot create pipes for a stage");
  std::vector<std::string> argv_s{self.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  std::fflush(stdout);
  install_forwarding();
  // The termination signals wait (blocked) from before the fork until the stage is registered:
  // the child would otherwise run the inherited handler and lose one that came before its exec,
  // and the runner would forward one to a group not yet known (a Ctrl-C at a stage's start).
  sigset_t term, before;
  sigemptyset(&term);
  for (const int sig : kForwarded) sigaddset(&term, sig);
  ::pthread_sigmask(SIG_BLOCK, &term, &before);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
    throw Error("study: cannot start a stage (fork failed)");
  }
  if (pid == 0) {
    // Its own process group, so that a signal forwarded to the group reaches what the stage
    // starts; and ended by the kernel when the runner dies without forwarding (SIGKILL).
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    // The default actions again, then unblocked: one already pending ends the stage here.
    for (const int sig : kForwarded) ::signal(sig, SIG_DFL);
    ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
    if (::getppid() != parent) ::_exit(1);  // the runner died before the lines above
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    ::close(out_pipe[0]), ::close(err_pipe[0]), ::close(out_pipe[1]), ::close(err_pipe[1]);
    if (::chdir(cwd.c_str()) != 0) ::_exit(127);
    // /proc/self/exe, not its target's path: it still runs this binary when a rebuild has
    // replaced the file since the study started.
    ::execv("/proc/self/exe", argv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here: whichever of the two runs first, the group exists before a signal is forwarded
  const int slot = register_child(pid);
  ::pthread_sigmask(SIG_SETMASK, &before, nullptr);  // one that came meanwhile is forwarded now
  if (g_signal != 0) ::kill(-pid, g_signal);  // one that came before the fork
  ::close(out_pipe[1]), ::close(err_pipe[1]);
  std::ofstream file(log, std::ios::binary);
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string err_line, last_error;
  int open = 2;
  char buf[4096];
  while (open > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;  // a signal, forwarded: the stage's end closes the pipes
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = ::read(fds[k].fd, buf, sizeof buf);
      if (n <= 0) {
        ::close(fds[k].fd);
        fds[k].fd = -1;
        --open;
        continue;
      }
      file.write(buf, n);
      if (k == 0) {
        if (echo) std::fwrite(buf, 1, static_cast<std::size_t>(n), stdout), std::fflush(stdout);
        continue;
      }
      // stderr by line (a pipe: progress comes as log lines, not redrawn bars). The child's own
      // one-line error is held back: the runner's error line repeats it with the stage's name.
      for (ssize_t i = 0; i < n; ++i) {
        err_line += buf[i];
        if (buf[i] != '\n') continue;
        if (err_line.rfind("pitlab: ", 0) == 0 && err_line.find("error") != std::string::npos)
          last_error = err_line.substr(0, err_line.size() - 1);
        else if (echo)
          std::fputs(err_line.c_str(), stderr);
        err_line.clear();
      }
      std::fflush(stderr);
    }
  }
  if (err_line.rfind("pitlab: ", 0) == 0 && err_line.find("error") != std::string::npos) last_error = err_line;
  else if (!err_line.empty() && echo) std::fputs(err_line.c_str(), stderr);
  // "pitlab: error: " is the runner's own prefix too.
  for (const char* prefix : {"pitlab: error: ", "pitlab: "})
    if (last_error.rfind(prefix, 0) == 0) {
      last_error = last_error.substr(std::string(prefix).size());
      break;
    }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (slot >= 0) g_children[slot].store(0);
  ChildResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  r.error = last_error;
  if (r.exit_code == 127 && last_error.empty()) r.error = "could not run " + self.string();
  return r;
}

// Sets `path` (dotted, below the document root) in `doc`, creating mappings on the way.
void set_dotted(YAML::Node doc, const std::string& path, const YAML::Node& value, const Location& where) {
  std::vector<std::string> keys;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) {
    if (k.empty()) throw InputError(where, fmt::format("'{}' has an empty key", path));
    keys.push_back(k);
  }
  // yaml-cpp nodes are handles: walking by assignment would rebind them, so descend by reset().
  YAML::Node node;
  node.reset(doc);
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    YAML::Node next = node[keys[i]];
    if (next.IsDefined() && !next.IsNull() && !next.IsMap())
      throw InputError(where, fmt::format("'{}': '{}' is not a mapping", path, keys[i]));
    if (!next.IsDefined() || next.IsNull()) node[keys[i]] = YAML::Node(YAML::NodeType::Map);
    YAML::Node child = node[keys[i]];
    node.reset(child);
  }
  node[keys.back()] = value;
}

void load_text_at(const std::string& text, const std::function<void(const fs::path&)>& load, const std::string& shown_as, const Location& where,
                  const std::string& prefix) {
  const fs::path tmp = fs::temp_directory_path() / fmt::format("pitlab-{}-{:016x}.yaml", ::getpid(), fnv1a64(text));
  write_text_atomically(tmp, text);
  try {
    load(tmp);
  } catch (const InputError& e) {
    fs::remove(tmp);
    std::string m = e.what();
    if (const auto at = m.find(tmp.string()); at != std::string::npos) m.replace(at, tmp.string().size(), shown_as);
    throw InputError(where, prefix.empty() ? m : prefix + ": " + m);
  } catch (...) {
    fs::remove(tmp);
    throw;
  }
  fs::remove(tmp);
}

namespace {

std::string stage_key(const Stage& st, const fs::path& out) {
  std::string text = st.name + "\n";
  for (const auto& a : st.args) text += a + "\n";
  // An input not there yet (a dry run's later stages) hashes as missing.
  for (const auto& in : st.inputs) text += fmt::format("{}:{}\n", in.string(), fs::exists(out / in) ? fmt::format("{:016x}", hash_path(out / in)) : "missing");
  text += std::string(kVersion) + " " + kGitRevision;
  return fmt::format("{:016x}", fnv1a64(text));
}

// The densify command of a study's dense stage; --partners only when not the default, so that the
// commands (and stage keys) of studies that leave it are as before.
std::vector<std::string> dense_args(const fs::path& model, const DenseSpec& d, const std::string& area, const std::string& out) {
  std::vector<std::string> args{"densify", model.string(), "--step", std::to_string(d.step_px)};
  if (d.partners != 1) args.insert(args.end(), {"--partners", std::to_string(d.partners)});
  // PatchMatch's depth maps are kept by content hash in the study's cache: a change of the fusion
  // options alone re-runs the fusion, not the matching.
  if (d.matcher != "sgm") args.insert(args.end(), {"--matcher", d.matcher, "--cache", "cache/dense"});
  if (d.pm_stride != 2) args.insert(args.end(), {"--pm-stride", std::to_string(d.pm_stride)});
  if (d.pm_smoothing_px != 0.0) args.insert(args.end(), {"--pm-smoothing", fmt::format("{}", d.pm_smoothing_px)});
  if (d.pm_bilateral_sigma != 0.0) args.insert(args.end(), {"--pm-bilateral", fmt::format("{}", d.pm_bilateral_sigma)});
  args.insert(args.end(), {"--area", area, "-o", out});
  return args;
}

std::string shell_line(const std::vector<std::string>& args) {
  std::string s = "pitlab";
  for (const auto& a : args) s += " " + (a.find(' ') == std::string::npos ? a : "'" + a + "'");
  return s;
}

void print_headlines(const json& report) {
  auto get = [&](const char* a, const char* b) -> std::optional<double> {
    if (!report.contains(a) || !report[a].contains(b) || !report[a][b].is_number()) return std::nullopt;
    return report[a][b].get<double>();
  };
  if (auto v = get("volume", "error_pct"))
    fmt::print("volume:  {:.3f} m^3 estimated, {:.3f} m^3 true: error {:+.3f} %{}\n", report["volume"]["estimate_m3"].get<double>(),
               report["volume"]["truth_m3"].get<double>(), *v,
               report["volume"].value("incomplete", false)
                   ? fmt::format(" (INCOMPLETE: {:.1f} % of the area without data)", 100.0 * (1.0 - report["volume"].value("coverage", 0.0)))
                   : "");
  if (report.contains("volume") && report["volume"].contains("uncertainty")) {
    const json sc = report["volume"]["uncertainty"].value("stable_ground_consistency", json(nullptr));
    if (sc.is_object() && !sc.value("holds", true)) fmt::print("         the stated uncertainty does not hold: {}\n", sc.value("statement", ""));
  }
  if (auto h = get("check", "rmse_h_m"))
    fmt::print("check:   {} points: RMSE_H {:.4f} m ({:.2f} GSD), RMSE_V {:.4f} m ({:.2f} GSD)\n", report["check"]["n"].get<int>(), *h,
               *get("check", "rmse_h_gsd"), *get("check", "rmse_v_m"), *get("check", "rmse_v_gsd"));
  if (auto p = get("reconstruction", "reprojection_rmse_px")) fmt::print("reproj:  {:.3f} px RMSE\n", *p);
  if (report.contains("dsm") && report["dsm"].contains("error"))
    fmt::print("dsm:     error median {:+.4f} m, NMAD {:.4f} m, RMSE {:.4f} m; {:.1f} % of the truth's cells covered\n",
               report["dsm"]["error"]["median_m"].get<double>(), report["dsm"]["error"]["nmad_m"].get<double>(),
               report["dsm"]["error"]["rmse_m"].get<double>(), 100 * report["dsm"]["coverage_fraction"].get<double>());
}

bool print_gate_table(const std::vector<validation::GateResult>& results) {
  fmt::print("gates:\n{}", validation::gate_table(results));
  const auto failed = std::count_if(results.begin(), results.end(), [](const auto& r) { return !r.passed; });
  if (failed) fmt::print(stderr, "pitlab: error: study: {} of {} gates failed\n", failed, results.size());
  return failed == 0;
}

}  // namespace

const std::vector<std::string>& stage_names() {
  static const std::vector<std::string> names{"scene",       "flight",          "reconstruct",  "georef",      "dense", "cloud", "dsm",       "ortho",
                                              "flight_epoch", "reconstruct_epoch", "georef_epoch", "dense_epoch", "cloud_epoch", "icp", "dsm_epoch", "volume",
                                              "m3c2",         "report"};
  return names;
}

Study load_study(const fs::path& file) {
  const ConfigNode root = ConfigNode::load(file);
  const fs::path base = file.parent_path();
  Study s;
  s.file = file;
  s.config = yaml_to_json(root.yaml());
  s.name = root.require<std::string>("name");
  if (root.has("seed")) s.seed = root.require<std::uint64_t>("seed");
  s.scene_file = base / root.require<std::string>("scene");
  s.flight_file = base / root.require<std::string>("flight");
  for (const auto& [key, path] : {std::pair{"scene", &s.scene_file}, std::pair{"flight", &s.flight_file}})
    if (!fs::is_regular_file(*path)) throw root.error_at(key, fmt::format("no such file: {}", path->string()));
  const std::string sim = root.get<std::string>("simulation", "raycast");
  if (sim != "raycast" && sim != "render") throw root.error_at("simulation", "expected raycast or render (got '" + sim + "')");
  s.simulation = sim == "render" ? Simulation::Render : Simulation::Raycast;

  // Overrides: loaded documents, edited, dumped; each then read by its own loader.
  YAML::Node scene_doc = YAML::LoadFile(s.scene_file.string()), flight_doc = YAML::LoadFile(s.flight_file.string());
  bool scene_set = false, flight_set = false;
  Location set_where = root.location();
  // The overrides in the order applied: a realism profile's, then the study's own `set` (which
  // may override any of the profile's).
  std::vector<std::tuple<std::string, YAML::Node, Location>> overrides;
  if (root.has("realism")) {
    const std::string name = root.require<std::string>("realism");
    s.realism_file = name.size() > 5 && name.substr(name.size() - 5) == ".yaml" ? base / name : realism_dir() / (name + ".yaml");
    if (!fs::is_regular_file(s.realism_file))
      throw root.error_at("realism", fmt::format("no realism profile '{}' ({} is not a file; shipped: {})", name, s.realism_file.string(),
                                                 fmt::join(realism_profiles(), ", ")));
    const ConfigNode prof = ConfigNode::load(s.realism_file);
    s.realism = prof.require<std::string>("name");
    (void)prof.get<std::string>("description", "");
    const auto pset = prof.child("set");
    if (!pset) throw prof.error_at("name", "a realism profile needs a `set` map of scene./flight. overrides");
    for (const auto& kv : pset->yaml()) overrides.emplace_back(kv.first.as<std::string>(), kv.second, pset->location_of(kv.first.as<std::string>()));
    prof.finish();
    set_where = root.location_of("realism");
  }
  if (auto set = root.child("set")) {
    set_where = root.location_of("set");
    s.set = yaml_to_json(set->yaml());
    for (const auto& kv : set->yaml()) overrides.emplace_back(kv.first.as<std::string>(), kv.second, set->location_of(kv.first.as<std::string>()));
  }
  {
    for (const auto& [key, value, where] : overrides) {
      if (key.rfind("scene.", 0) == 0) {
        set_dotted(scene_doc, key.substr(6), YAML::Clone(value), where), scene_set = true;
      } else if (key.rfind("flight.", 0) == 0) {
        set_dotted(flight_doc, key.substr(7), YAML::Clone(value), where), flight_set = true;
      } else {
        throw InputError(where, fmt::format("override '{}' must start with 'scene.' or 'flight.'", key));
      }
    }
  }
  if (s.seed) flight_doc["seed"] = *s.seed, flight_set = true;
  s.scene_yaml = YAML::Dump(scene_doc) + "\n";
  s.flight_yaml = YAML::Dump(flight_doc) + "\n";
  check_resolved(s.scene_yaml, s.scene_file, scene_set, set_where, [&s](const fs::path& p) {
    const scenes::SceneSpec scene = scenes::load_scene(p);
    s.scene_frame = Frame::enu(scene.anchor);
    s.target_size_m = scene.targets.size_m;
  });
  sim::FlightSpec flight;
  check_resolved(s.flight_yaml, s.flight_file, flight_set, set_where, [&](const fs::path& p) { flight = sim::load_flight(p); });
  if (flight.plan.area == "mask") s.flight_area = "scene/mask.geojson";

  if (auto r = root.child("reconstruction")) {
    if (s.simulation != Simulation::Render) throw root.error_at("reconstruction", "a ray-cast study has no reconstruction stage");
    const std::string method = r->get<std::string>("method", "pitlab");
    if (method != "pitlab" && method != "colmap" && method != "cloud")
      throw r->error_at("method", "unknown reconstruction method '" + method + "' (known: pitlab, colmap, cloud)");
    auto& o = s.reconstruction;
    o.method = method;
    if (method == "cloud") {
      // Any tool's georeferenced cloud of this study's rendered flight (pitlab import ply).
      o.cloud = fs::weakly_canonical(file.parent_path() / r->require<std::string>("cloud"));
      if (!fs::is_regular_file(o.cloud)) throw r->error_at("cloud", fmt::format("'{}' is not a file", o.cloud.string()));
      o.cloud_frame = r->get<std::string>("frame", "");
      if (!o.cloud_frame.empty()) {
        try {
          (void)Frame::parse(o.cloud_frame);
        } catch (const std::exception& e) {
          throw r->error_at("frame", e.what());
        }
      }
      r->finish();
    } else if (method == "colmap") {
      // Another tool's model of this study's flight, imported (pitlab import colmap): made by
      // scripts/colmap-model from a run of the same flight (the renders are deterministic).
      o.model = fs::weakly_canonical(file.parent_path() / r->require<std::string>("model"));
      if (r->has("fused")) {
        o.fused = fs::weakly_canonical(file.parent_path() / r->require<std::string>("fused"));
        if (!fs::is_regular_file(o.fused)) throw r->error_at("fused", fmt::format("'{}' is not a file", o.fused.string()));
      }
      if (!fs::is_directory(o.model))
        throw r->error_at("model", fmt::format("'{}' is not a folder (make the model first: scripts/colmap-model STUDY_DIR OUT_DIR, docs/studies.md)",
                                               o.model.string()));
      r->finish();
    } else {
    o.features = r->get<std::string>("features", o.features);
    if (o.features != "sift" && o.features != "orb" && o.features != "akaze")
      throw r->error_at("features", "expected sift, orb or akaze (got '" + o.features + "')");
    o.max_features = r->get("max_features", o.max_features, Range::closed(100, 100000));
    if (r->has("refine")) o.refine = r->list<std::string>("refine");
    for (const auto& x : o.refine)
      if (x != "focal" && x != "principal" && x != "radial") throw r->error_at("refine", "unknown parameter '" + x + "' (focal, principal, radial)");
    o.calibration = r->get<std::string>("calibration", o.calibration);
    if (o.calibration != "nominal" && o.calibration != "flight")
      throw r->error_at("calibration", "expected nominal or flight (got '" + o.calibration + "')");
    o.prior_sigma_h_m = r->get("prior_sigma_h_m", o.prior_sigma_h_m, Range::positive());
    o.prior_sigma_v_m = r->get("prior_sigma_v_m", o.prior_sigma_v_m, Range::positive());
    r->finish();
    }
  }
  if (auto g = root.child("georeferencing")) {
    if (s.simulation != Simulation::Render)
      throw root.error_at("georeferencing", "a ray-cast study has no georeferencing stage (its error is drawn by the ray caster)");
    s.georef.method = g->get<std::string>("method", s.georef.method);
    if (s.georef.method != "helmert" && s.georef.method != "gcp-ba")
      throw g->error_at("method", "unknown georeferencing method '" + s.georef.method + "' (known: helmert, gcp-ba)");
    s.georef.gnss_sigma_h_m = g->get("gnss_sigma_h_m", s.georef.gnss_sigma_h_m, Range::positive());
    s.georef.gnss_sigma_v_m = g->get("gnss_sigma_v_m", s.georef.gnss_sigma_v_m, Range::positive());
    g->finish();
  }
  if (root.has("dense")) {
    if (s.simulation != Simulation::Render) throw root.error_at("dense", "a ray-cast study has no dense matching stage");
    if (root.yaml()["dense"].IsScalar()) {
      const std::string v = root.require<std::string>("dense");
      if (v != "none" && v != "imported") throw root.error_at("dense", "expected none, imported or {step_px} (got '" + v + "')");
      if (v == "imported" && s.reconstruction.fused.empty())
        throw root.error_at("dense", "dense: imported needs a fused cloud (reconstruction: {method: colmap, model: ..., fused: FILE})");
      s.dense.enabled = v == "imported";
      s.dense.imported = v == "imported";
    } else {
      const ConfigNode d = root.require_child("dense");
      s.dense.step_px = d.get("step_px", s.dense.step_px, Range::closed(1, 64));
      s.dense.partners = d.get("partners", s.dense.partners, Range::closed(1, 4));
      s.dense.matcher = d.get<std::string>("matcher", s.dense.matcher);
      if (s.dense.matcher != "sgm" && s.dense.matcher != "patchmatch")
        throw d.error_at("matcher", "expected sgm or patchmatch (got '" + s.dense.matcher + "')");
      s.dense.pm_stride = d.get("pm_stride", s.dense.pm_stride, Range::closed(1, 2));
      if (s.dense.pm_stride != 2 && s.dense.matcher != "patchmatch") throw d.error_at("pm_stride", "applies to matcher: patchmatch only");
      s.dense.pm_smoothing_px = d.get("pm_smoothing_px", s.dense.pm_smoothing_px, Range::closed(0.0, 5.0));
      if (s.dense.pm_smoothing_px != 0.0 && s.dense.matcher != "patchmatch")
        throw d.error_at("pm_smoothing_px", "applies to matcher: patchmatch only");
      s.dense.pm_bilateral_sigma = d.get("pm_bilateral_sigma", s.dense.pm_bilateral_sigma, Range::closed(0.0, 255.0));
      if (s.dense.pm_bilateral_sigma != 0.0 && s.dense.matcher != "patchmatch")
        throw d.error_at("pm_bilateral_sigma", "applies to matcher: patchmatch only");
      d.finish();
    }
  }
  if (auto c = root.child("cloud")) {
    const std::string clip = c->get<std::string>("clip", "extent");
    if (clip != "extent" && clip != "none") throw c->error_at("clip", "expected extent or none (got '" + clip + "')");
    s.cloud.clip = clip == "extent";
    if (c->has("outliers")) {
      if (c->yaml()["outliers"].IsScalar()) {
        const std::string v = c->require<std::string>("outliers");
        if (v != "none") throw c->error_at("outliers", "expected none or {neighbours, n_sigma} (got '" + v + "')");
        s.cloud.outliers = false;
      } else {
        const ConfigNode o = c->require_child("outliers");
        s.cloud.neighbours = o.get("neighbours", s.cloud.neighbours, Range::closed(1, 1000));
        s.cloud.n_sigma = o.get("n_sigma", s.cloud.n_sigma, Range::positive());
        o.finish();
      }
    }
    c->finish();
  }
  if (auto d = root.child("dsm")) {
    if (d->has("resolution_m")) s.dsm.resolution_m = d->require<double>("resolution_m", Range::positive());
    // auto: the TIN's default (5 x the mean point spacing), so that a sweep can undo a study's value.
    if (d->has("max_edge_m") && d->get<std::string>("max_edge_m", "") != "auto") s.dsm.max_edge_m = d->require<double>("max_edge_m", Range::positive());
    s.dsm.method = d->get<std::string>("method", s.dsm.method);
    if (s.dsm.method != "tin" && s.dsm.method != "mean" && s.dsm.method != "median" && s.dsm.method != "min" && s.dsm.method != "max")
      throw d->error_at("method", "expected tin, mean, median, min or max (got '" + s.dsm.method + "')");
    d->finish();
  }
  if (root.has("epoch")) {
    if (s.simulation == Simulation::Render && s.reconstruction.method != "pitlab")
      throw root.error_at("epoch", "a rendered two-epoch study reconstructs both flights with pitlab (an imported model or cloud covers one flight)");
    s.epoch = root.require<std::string>("epoch");
    const scenes::BuiltScene built = scenes::build_scene(scenes::load_scene(s.scene_file));
    std::string known;
    bool found = false;
    for (std::size_t e = 1; e < built.epochs.size(); ++e) known += (known.empty() ? "" : ", ") + built.epochs[e].name, found |= built.epochs[e].name == s.epoch;
    if (!found) throw root.error_at("epoch", fmt::format("the scene has no later epoch '{}' (epochs: {})", s.epoch, known.empty() ? "none" : known));
    YAML::Node later = YAML::Load(s.flight_yaml);
    later["seed"] = later["seed"] ? later["seed"].as<std::uint64_t>() + 1000 : 1001;
    s.flight_epoch_yaml = YAML::Dump(later) + "\n";
  }
  if (auto i = root.child("icp")) {
    if (s.epoch.empty()) throw root.error_at("icp", "ICP aligns a later epoch: give it as epoch");
    // stable: the ground ICP pairs on (pitlab icp --stable-area): all (the default), unchanged
    // (the scene's map of the works) or a polygon / GeoTIFF file.
    const std::string stable = i->get<std::string>("stable", "all");
    if (stable == "unchanged") s.icp_stable = "scene/epochs/" + s.epoch + "/stable.tif";
    else if (stable != "all") {
      s.icp_stable = (base / stable).lexically_normal().string();
      if (!fs::is_regular_file(s.icp_stable)) throw i->error_at("stable", "no such file: " + s.icp_stable);
    }
    i->finish();
  }
  if (auto m = root.child("m3c2")) {
    if (s.epoch.empty()) throw root.error_at("m3c2", "M3C2 compares two epochs: give the later one as epoch");
    M3C2Spec ms;
    if (m->has("normal_scale_m")) {
      if (m->yaml()["normal_scale_m"].IsSequence())
        ms.normal_scales_m = m->list<double>("normal_scale_m", Range::positive());
      else
        ms.normal_scales_m = {m->require<double>("normal_scale_m", Range::positive())};
      if (ms.normal_scales_m.empty()) throw m->error_at("normal_scale_m", "give at least one scale");
    }
    ms.projection_scale_m = m->get("projection_scale_m", ms.projection_scale_m, Range::positive());
    ms.max_depth_m = m->get("max_depth_m", ms.max_depth_m, Range::positive());
    ms.core_spacing_m = m->get("core_spacing_m", ms.core_spacing_m, Range::positive());
    if (m->has("external")) {
      if (m->yaml()["external"].IsScalar()) {
        const std::string v = m->require<std::string>("external");
        if (v != "none") throw m->error_at("external", "expected none or {rtk_sigma_xy_m, rtk_sigma_z_m, alpha} (got '" + v + "')");
        ms.external = false;
      } else {
        const ConfigNode e = m->require_child("external");
        ms.rtk_sigma_xy_m = e.get("rtk_sigma_xy_m", ms.rtk_sigma_xy_m, Range::closed(0, 10));
        ms.rtk_sigma_z_m = e.get("rtk_sigma_z_m", ms.rtk_sigma_z_m, Range::closed(0, 10));
        ms.alpha = e.get("alpha", ms.alpha, Range{0.0, 0.5, false, true});
        e.finish();
      }
    }
    m->finish();
    s.m3c2 = ms;
  }
  if (auto v = root.child("volume")) {
    VolumeSpec vs;
    vs.truth = s.epoch.empty() ? v->require<std::string>("truth") : v->get<std::string>("truth", "");
    vs.plane_z_m = v->get("plane_z_m", vs.plane_z_m);
    const std::string plane = v->get<std::string>("plane", "truth");
    if (plane != "truth" && plane != "surveyed") throw v->error_at("plane", "expected truth or surveyed (got '" + plane + "')");
    vs.plane_surveyed = plane == "surveyed";
    const std::string area = v->get<std::string>("area", "extent");
    if (area != "extent" && area != "mask") throw v->error_at("area", "expected extent or mask (got '" + area + "')");
    vs.inside_mask = area == "mask";
    if (v->has("stable")) {
      vs.stable = v->require<std::string>("stable");
      if (vs.stable == "outside_mask") {
        if (vs.inside_mask) throw v->error_at("stable", "stable: outside_mask needs area: extent (the mask is the volume's area)");
      } else if (vs.stable == "unchanged") {
        if (s.epoch.empty()) throw v->error_at("stable", "stable: unchanged needs a later epoch (epoch:) to compare with");
        vs.stable = "scene/epochs/" + s.epoch + "/stable.tif";
      } else {
        vs.stable = (base / vs.stable).lexically_normal().string();
        if (!fs::is_regular_file(vs.stable)) throw v->error_at("stable", "no such file: " + vs.stable);
      }
    }
    vs.correct_bias = v->get("correct_bias", false);
    if (vs.correct_bias && vs.stable.empty()) throw v->error_at("correct_bias", "correct_bias needs stable ground (stable:)");
    v->finish();
    s.volume = vs;
  }
  if (root.has("gates")) {
    s.gates = base / root.require<std::string>("gates");
    if (!fs::is_regular_file(s.gates)) throw root.error_at("gates", "no such file: " + s.gates.string());
    (void)validation::read_gates(s.gates);  // a malformed gates file fails before hours of work
  }
  root.finish();
  return s;
}

std::vector<Stage> plan_stages(const Study& s) {
  const bool render = s.simulation == Simulation::Render;
  std::vector<Stage> st;
  st.push_back({"scene", {"scene", "build", "config/scene.yaml", "-o", "scene"}, {"config/scene.yaml"}, {"scene/truth.json", "scene/dsm.tif", "scene/mask.geojson", "scene/extent.geojson"}});
  // A flight (folder `name`, config config/<name>.yaml): rendered, or ray-cast; `epoch` for a
  // later epoch of the scene.
  auto fly_stage = [render](const std::string& name, const std::string& epoch) {
    const std::string config = "config/" + name + ".yaml";
    Stage fly{name, {"fly", "config/scene.yaml", config}, {"config/scene.yaml", config}, {fs::path(name) / "plan.json"}};
    if (!epoch.empty()) fly.args.insert(fly.args.end(), {"--epoch", epoch});
    fly.args.insert(fly.args.end(), {"-o", name});
    if (render) {
      for (const char* f : {"images.csv", "gcps.csv", "truth/targets.csv", "flight.json"}) fly.outputs.push_back(fs::path(name) / f);
    } else {
      fly.args.push_back("--raycast");
      fly.outputs.push_back(fs::path(name) / "raycast.ply");
    }
    return fly;
  };
  st.push_back(fly_stage("flight", ""));
  fs::path cloud = "flight/raycast.ply";
  const bool imported_cloud = render && s.reconstruction.method == "cloud";
  if (imported_cloud) {
    Stage imp{"reconstruct", {"import", "ply", s.reconstruction.cloud.string(), "--to", s.scene_frame.to_string(), "-o", "reconstruct"},
              {s.reconstruction.cloud}, {"reconstruct/cloud.ply", "reconstruct/import.json"}};
    if (!s.reconstruction.cloud_frame.empty()) imp.args.insert(imp.args.end() - 2, {"--frame", s.reconstruction.cloud_frame});
    st.push_back(imp);
    cloud = "reconstruct/cloud.ply";
  }
  // Reconstruction, georeferencing and dense matching of one rendered flight (folder `flight`,
  // its config `flight_yaml`); stage names and folders end in `suffix` (the later epoch's
  // "_epoch"). Returns the cloud that goes on to the cloud stage.
  auto photogrammetry = [&st, &s](const std::string& suffix, const std::string& flight, const std::string& flight_yaml) -> fs::path {
    const auto& r = s.reconstruction;
    const std::string rec_dir = "reconstruct" + suffix, geo_dir = "georef" + suffix, dense_dir = "dense" + suffix;
    const fs::path images = fs::path(flight) / "images", images_csv = fs::path(flight) / "images.csv", gcps = fs::path(flight) / "gcps.csv";
    const std::vector<fs::path> rec_outputs{fs::path(rec_dir) / "reconstruction.json", fs::path(rec_dir) / "colmap", fs::path(rec_dir) / "targets.csv"};
    Stage rec;
    if (r.method == "colmap") {
      rec = {rec_dir,
             {"import", "colmap", r.model.string(), "--images", images.string(), "--images-csv", images_csv.string(), "--targets", gcps.string(),
              "--target-diameter-m", fmt::format("{}", s.target_size_m), "-o", rec_dir},
             {r.model, images, images_csv, gcps},
             rec_outputs};
      if (!r.fused.empty()) rec.args.insert(rec.args.end() - 2, {"--fused", r.fused.string()}), rec.inputs.push_back(r.fused);
    } else {
      rec = {rec_dir,
             {"reconstruct", images.string(), "--images-csv", images_csv.string(), "--camera", flight_yaml, "--targets", gcps.string(),
              "--target-diameter-m", fmt::format("{}", s.target_size_m),
              "--features", r.features, "--max-features", std::to_string(r.max_features), "--prior-sigma-h", fmt::format("{}", r.prior_sigma_h_m),
              "--prior-sigma-v", fmt::format("{}", r.prior_sigma_v_m), "--cache", "cache/features", "-o", rec_dir},
             {images, images_csv, gcps, flight_yaml},
             rec_outputs};
      if (!r.refine.empty()) rec.args.insert(rec.args.end() - 2, {"--refine", fmt::format("{}", fmt::join(r.refine, ","))});
      if (r.calibration == "nominal") rec.args.insert(rec.args.end() - 2, "--nominal-lens");
    }
    st.push_back(rec);
    const auto& g = s.georef;
    st.push_back({geo_dir,
                  {"georef", rec_dir, "--gcps", gcps.string(), "--method", g.method, "--gnss-sigma-h", fmt::format("{}", g.gnss_sigma_h_m),
                   "--gnss-sigma-v", fmt::format("{}", g.gnss_sigma_v_m), "-o", geo_dir},
                  {rec_outputs[0], rec_outputs[1], rec_outputs[2], gcps},
                  {fs::path(geo_dir) / "georef.json", fs::path(geo_dir) / "targets_estimated.csv", fs::path(geo_dir) / "model/sparse.ply"}});
    const fs::path model = fs::path(geo_dir) / "model";
    if (s.dense.imported) return model / "fused.ply";
    if (!s.dense.enabled) return model / "sparse.ply";
    st.push_back({dense_dir,
                  dense_args(model, s.dense, s.flight_area, dense_dir),
                  {model / "reconstruction.json", model / "colmap", images, s.flight_area},
                  {fs::path(dense_dir) / "dense.ply", fs::path(dense_dir) / "dense.json"}});
    return fs::path(dense_dir) / "dense.ply";
  };
  if (render && !imported_cloud) cloud = photogrammetry("", "flight", "config/flight.yaml");
  // The cloud stage of an epoch: the same cleaning for every epoch's cloud.
  auto clean_stage = [&s](const std::string& name, const fs::path& source) {
    const std::string dst = name + "/cloud.ply";
    Stage c{name, {"filter", source.string(), "-o", dst}, {source}, {dst}};
    if (s.cloud.clip) c.args.insert(c.args.end(), {"--clip", "scene/extent.geojson"}), c.inputs.push_back("scene/extent.geojson");
    if (s.cloud.outliers)
      c.args.insert(c.args.end(), {"--sor-k", std::to_string(s.cloud.neighbours), "--sor-sigma", fmt::format("{}", s.cloud.n_sigma)});
    else
      c.args.push_back("--no-sor");
    return c;
  };
  st.push_back(clean_stage("cloud", cloud));
  cloud = "cloud/cloud.ply";
  // With its points per cell: the volume's gap term counts the cells the grid bridged.
  Stage dsm{"dsm", {"dem", cloud.string(), "--method", s.dsm.method, "--counts", "dsm/counts.tif", "-o", "dsm/dsm.tif"}, {cloud},
            {"dsm/dsm.tif", "dsm/counts.tif"}};
  if (s.dsm.max_edge_m) dsm.args.insert(dsm.args.end(), {"--max-edge", fmt::format("{}", *s.dsm.max_edge_m)});
  if (s.dsm.resolution_m) {
    dsm.args.insert(dsm.args.end(), {"--res", fmt::format("{}", *s.dsm.resolution_m)});
  } else {
    dsm.args.insert(dsm.args.end(), {"--like", "scene/dsm.tif"});
    dsm.inputs.push_back("scene/dsm.tif");
  }
  st.push_back(dsm);
  if (render && !imported_cloud)
    st.push_back({"ortho", {"ortho", "georef/model", "dsm/dsm.tif", "-o", "ortho/ortho.tif"},
                  {"georef/model/reconstruction.json", "georef/model/colmap", "flight/images", "dsm/dsm.tif"}, {"ortho/ortho.tif"}});
  if (!s.epoch.empty()) {
    st.push_back(fly_stage("flight_epoch", s.epoch));
    st.push_back(clean_stage("cloud_epoch", render ? photogrammetry("_epoch", "flight_epoch", "config/flight_epoch.yaml") : fs::path("flight_epoch/raycast.ply")));
    st.push_back({"icp", {"icp", "cloud/cloud.ply", "cloud_epoch/cloud.ply", "-o", "icp"}, {"cloud/cloud.ply", "cloud_epoch/cloud.ply"},
                  {"icp/icp.json", "icp/aligned.ply"}});
    if (!s.icp_stable.empty())
      st.back().args.insert(st.back().args.end() - 2, {"--stable-area", s.icp_stable}), st.back().inputs.push_back(s.icp_stable);
    // On the first epoch's cells, so that the DoD compares the same cells.
    Stage d2{"dsm_epoch",
             {"dem", "icp/aligned.ply", "--method", s.dsm.method, "--counts", "dsm_epoch/counts.tif", "-o", "dsm_epoch/dsm.tif", "--like", "dsm/dsm.tif"},
             {"icp/aligned.ply", "dsm/dsm.tif"}, {"dsm_epoch/dsm.tif", "dsm_epoch/counts.tif"}};
    if (s.dsm.max_edge_m) d2.args.insert(d2.args.end(), {"--max-edge", fmt::format("{}", *s.dsm.max_edge_m)});
    st.push_back(d2);
  }
  if (s.volume && !s.epoch.empty()) {
    const std::string area = s.volume->inside_mask ? "scene/mask.geojson" : "scene/extent.geojson";
    st.push_back({"volume",
                  {"volume", "--before", "dsm/dsm.tif", "--after", "dsm_epoch/dsm.tif", "--counts-before", "dsm/counts.tif", "--counts-after",
                   "dsm_epoch/counts.tif", "--mask", area, "--systematic-from", "icp/icp.json", "-o", "volume"},
                  {"dsm/dsm.tif", "dsm_epoch/dsm.tif", "dsm/counts.tif", "dsm_epoch/counts.tif", area, "icp/icp.json"},
                  {"volume/volume.json", "volume/dod.tif"}});
    add_stable(st.back(), *s.volume);
  } else if (s.volume) {
    Stage v{"volume",
            {"volume", "--after", "dsm/dsm.tif", "--counts-after", "dsm/counts.tif", "--plane", fmt::format("{}", s.volume->plane_z_m), "-o", "volume"},
            {"dsm/dsm.tif", "dsm/counts.tif"}, {"volume/volume.json", "volume/dod.tif"}};
    const std::string area = s.volume->inside_mask ? "scene/mask.geojson" : "scene/extent.geojson";
    v.args.insert(v.args.end() - 2, {"--mask", area}), v.inputs.push_back(area);
    // The systematic part of its uncertainty: the datum's, as the georeferencing states it (none
    // for an imported cloud, whose georeferencing pitlab did not do).
    const std::string datum = !render ? "flight/georef.json" : imported_cloud ? "" : "georef/georef.json";
    if (s.volume->plane_surveyed) {
      // The plane from the DSM itself: the datum error cancels, so none is stated.
      v.args.insert(v.args.end() - 2, {"--plane-outside", "scene/mask.geojson"}), v.inputs.push_back("scene/mask.geojson");
    } else if (!datum.empty()) {
      v.args.insert(v.args.end() - 2, {"--systematic-from", datum}), v.inputs.push_back(datum);
    }
    add_stable(v, *s.volume);
    st.push_back(v);
  }
  if (s.m3c2) {
    const M3C2Spec& m = *s.m3c2;
    const std::string scales = fmt::format("{}", fmt::join(m.normal_scales_m, ","));
    Stage st_m{"m3c2",
               {"m3c2", "cloud/cloud.ply", "cloud_epoch/cloud.ply", "--normal-scale", scales, "--projection-scale", fmt::format("{}", m.projection_scale_m),
                "--max-depth", fmt::format("{}", m.max_depth_m), "--core", fmt::format("grid:{}", m.core_spacing_m), "-o", "m3c2/m3c2.ply"},
               {"cloud/cloud.ply", "cloud_epoch/cloud.ply"},
               {"m3c2/m3c2.ply", "m3c2/m3c2.json"}};
    // Each epoch's georeferencing record: the georeferencing's (render), or the ray-cast flight's.
    const std::string g1 = render ? "georef/georef.json" : "flight/georef.json", g2 = render ? "georef_epoch/georef.json" : "flight_epoch/georef.json";
    if (!imported_cloud) {
      // Their datum sigmas, propagated into each distance (M3C2-EP's registration term).
      st_m.args.insert(st_m.args.end() - 2, {"--registration-covariance", g1, g2});
      st_m.inputs.insert(st_m.inputs.end(), {g1, g2});
    }
    if (m.external) {
      // Their check-point accuracy, the seed's external test.
      st_m.args.insert(st_m.args.end() - 2, {"--external", g1, g2, "--rtk-sigma-xy", fmt::format("{}", m.rtk_sigma_xy_m), "--rtk-sigma-z",
                                              fmt::format("{}", m.rtk_sigma_z_m), "--alpha", fmt::format("{}", m.alpha)});
      if (imported_cloud) st_m.inputs.insert(st_m.inputs.end(), {g1, g2});
    }
    st.push_back(st_m);
  }
  return st;
}

int run_study(const Study& s, const fs::path& out, const RunOptions& options) {
  const auto& names = stage_names();
  if (!options.from.empty() && std::find(names.begin(), names.end(), options.from) == names.end())
    throw Error(fmt::format("study: --from: unknown stage '{}' (stages: {})", options.from, fmt::format("{}", fmt::join(names, ", "))));
  fs::create_directories(out / "config");
  // The resolved configs are the stages' inputs: written only when changed, so that their
  // content, not their time stamps, decides what re-runs.
  for (const auto& [name, text] : {std::pair{"scene.yaml", &s.scene_yaml}, std::pair{"flight.yaml", &s.flight_yaml},
                                   std::pair{"flight_epoch.yaml", &s.flight_epoch_yaml}})
    if (!text->empty() && (!fs::exists(out / "config" / name) || read_file(out / "config" / name) != *text))
      write_text_atomically(out / "config" / name, *text);
  write_text_atomically(out / "config" / "study.json", s.config.dump(1) + "\n");

  const std::vector<Stage> stages = plan_stages(s);
  if (!options.from.empty() && options.from != "report" &&
      std::none_of(stages.begin(), stages.end(), [&](const Stage& x) { return x.name == options.from; }))
    throw Error(fmt::format("study: --from: this study has no '{}' stage", options.from));
  const RunLock lock(out, "study");
  auto outputs_exist = [&out](const Stage& st) {
    return std::all_of(st.outputs.begin(), st.outputs.end(), [&](const fs::path& p) { return fs::exists(out / p); });
  };
  bool forced = false;
  json stage_log = json::array();
  fmt::print("study:   {} ({} simulation), {} stages, output {}\n", s.name, s.simulation == Simulation::Render ? "render" : "ray-cast",
             stages.size() + 1, out.string());
  std::vector<std::string> global{"--log-level", options.log_level};
  if (options.threads > 0) global.insert(global.end(), {"--threads", std::to_string(options.threads)});
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const Stage& st = stages[i];
    if (st.name == options.from) forced = true;
    const fs::path dir = out / st.name, manifest = dir / "manifest.json";
    const std::string key = stage_key(st, out);
    bool cached = !forced && fs::exists(manifest);
    if (cached) {
      const json m = read_json(manifest);
      cached = m.value("status", "") == "ok" && m.value("key", "") == key && outputs_exist(st);
      if (cached) {
        fmt::print("[{}/{}] {}: unchanged, skipped (ran {} in {:.1f} s)\n", i + 1, stages.size() + 1, st.name, m.value("finished_utc", "?"),
                   m.value("seconds", 0.0));
        stage_log.push_back({{"stage", st.name}, {"cached", true}, {"seconds", m.value("seconds", 0.0)}, {"command", shell_line(st.args)}});
        continue;
      }
    }
    const fs::path shared = options.shared_cache.empty() ? fs::path() : options.shared_cache / (st.name + "-" + key);
    if (!forced && !shared.empty() && !options.dry_run && fs::exists(shared / "manifest.json")) {
      // The same stage (same key: command and input contents) finished in another study: its
      // folder, hard-linked, is this one's.
      fs::remove_all(dir);
      fs::copy(shared, dir, fs::copy_options::recursive | fs::copy_options::create_hard_links);
      if (outputs_exist(st)) {
        const json m = read_json(manifest);
        fmt::print("[{}/{}] {}: taken from the shared stage cache (ran {} in {:.1f} s)\n", i + 1, stages.size() + 1, st.name,
                   m.value("finished_utc", "?"), m.value("seconds", 0.0));
        stage_log.push_back({{"stage", st.name}, {"cached", true}, {"shared", true}, {"seconds", m.value("seconds", 0.0)}, {"command", shell_line(st.args)}});
        continue;
      }
    }
    // A stage that runs invalidates what follows even when its outputs come out identical.
    forced = true;
    if (options.dry_run) {
      fmt::print("[{}/{}] {}: would run: {}\n", i + 1, stages.size() + 1, st.name, shell_line(st.args));
      continue;
    }
    if (interrupted()) end_as_interrupted();  // a signal between two stages: start no other
    fs::create_directories(dir);
    fs::remove(manifest);
    fs::remove(dir / "log.txt");  // a new file: the old one may be a hard link into the shared cache
    fmt::print("[{}/{}] {}: {}\n", i + 1, stages.size() + 1, st.name, shell_line(st.args));
    std::vector<std::string> args = global;
    args.insert(args.end(), st.args.begin(), st.args.end());
    // Rendered flights of one sweep share their renders: content-hashed, so a repetition that
    // differs only in its noise draws renders nothing again. Not part of the stage's key.
    if (!options.shared_cache.empty() && st.args.front() == "fly" && std::find(st.args.begin(), st.args.end(), "--raycast") == st.args.end())
      args.insert(args.end(), {"--render-cache", fs::absolute(options.shared_cache / "render").string()});
    const auto t0 = std::chrono::steady_clock::now();
    const ChildResult r = run_child(args, out, dir / "log.txt");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json m{{"schema", "pitlab.stage_manifest"}, {"schema_version", 1}, {"stage", st.name}, {"key", key},
           {"command", shell_line(st.args)}, {"working_directory", "the study directory"}, {"seconds", seconds},
           {"finished_utc", utc_now_iso8601()}, {"pitlab_version", kVersion}, {"git_revision", kGitRevision}, {"exit_code", r.exit_code}};
    json inputs = json::object();
    for (const auto& in : st.inputs) inputs[in.string()] = fs::exists(out / in) ? fmt::format("{:016x}", hash_path(out / in)) : "missing";
    m["inputs_fnv1a64"] = inputs;
    const bool produced = outputs_exist(st);
    m["status"] = r.exit_code == 0 && produced ? "ok" : interrupted() ? "interrupted" : "failed";
    if (r.exit_code != 0) m["error"] = r.error;
    write_text_atomically(manifest, m.dump(1) + "\n");
    if (interrupted() && m["status"] != "ok") {
      // Killed with the stage (or the stage alone): what finished is kept, and a re-run redoes this
      // stage and what follows (its manifest is not "ok").
      std::fprintf(stderr, "pitlab: study: interrupted by signal %d during stage '%s': finished stages are kept; run the same "
                   "command again to redo '%s' and what follows\n", static_cast<int>(interrupted()), st.name.c_str(), st.name.c_str());
      end_as_interrupted();
    }
    if (r.exit_code != 0 || !produced) {
      const std::string why = r.exit_code != 0 ? (r.error.empty() ? fmt::format("exit code {}", r.exit_code) : r.error)
                                               : "it did not write its outputs";
      throw Error(fmt::format("study: stage '{}' failed: {} (log: {}; earlier stages' outputs are kept)", st.name, why,
                              (dir / "log.txt").string()));
    }
    stage_log.push_back({{"stage", st.name}, {"cached", false}, {"seconds", seconds}, {"command", shell_line(st.args)}});
    if (!shared.empty() && !fs::exists(shared)) {
      // Stored under a temporary name and renamed: a concurrent study never sees half a folder
      // (and when two stored the same stage, the second's copy is dropped).
      const fs::path tmp = options.shared_cache / fmt::format("tmp-{}-{}", ::getpid(), st.name + "-" + key);
      fs::remove_all(tmp);
      fs::create_directories(options.shared_cache);
      fs::copy(dir, tmp, fs::copy_options::recursive | fs::copy_options::create_hard_links);
      std::error_code ec;
      fs::rename(tmp, shared, ec);
      if (ec) fs::remove_all(tmp);
    }
  }
  if (options.dry_run) {
    fmt::print("[{}/{}] report: would run\n", stages.size() + 1, stages.size() + 1);
    return 0;
  }
  if (interrupted()) end_as_interrupted();
  fmt::print("[{}/{}] report\n", stages.size() + 1, stages.size() + 1);
  const auto t0 = std::chrono::steady_clock::now();
  json report = build_report(s, out, stage_log);
  fmt::print("report:  {} ({:.1f} s)\n", (out / "report" / "report.html").string(),
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  print_headlines(report);
  if (s.gates.empty()) return 0;
  const auto results = validation::check_gates(report, validation::read_gates(s.gates));
  write_text_atomically(out / "report" / "gates.xml", validation::junit_xml(results, s.name));
  return print_gate_table(results) ? 0 : 1;
}

}  // namespace pitlab::cli::study

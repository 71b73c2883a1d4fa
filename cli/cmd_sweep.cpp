// pitlab sweep SWEEP.yaml -o DIR [-j N] [--slurm ...]: a parameter sweep of a study (cli/sweep.hpp,
// docs/sweeps.md); pitlab sweep collect DIR: the sweep's report from its finished runs;
// pitlab sweep run DIR --index I: one run (what a Slurm array task executes).
#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <thread>

#include "command.hpp"
#include "pitlab/core/error.hpp"
#include "sweep.hpp"

namespace pitlab::cli {

namespace {

void print_summary(const nlohmann::json& s, const std::filesystem::path& out) {
  const auto& c = s.at("counts");
  fmt::print("runs:    {} ok, {} failed, {} not run, of {}\n", c.at("ok").get<int>(), c.at("failed").get<int>(), c.at("not_run").get<int>(),
             c.at("runs").get<int>());
  if (s.at("coverage").contains("volume")) {
    const auto& v = s.at("coverage").at("volume");
    fmt::print("cover:   volume +- 1.96 sigma held the truth in {} of {} runs ({:.1f} %, {} independent trials; 95 % nominal: {})\n",
               v.at("inside").get<int>(), v.at("runs").get<int>(), 100 * v.at("coverage").get<double>(), v.at("independent_trials").get<int>(),
               v.at("consistent").get<bool>() ? "consistent" : "not consistent");
  }
  fmt::print("report:  {}\n", (out / "report/sweep.html").string());
}

}  // namespace

Runner add_sweep(CLI::App& app) {
  auto* sub = app.add_subcommand("sweep", "parameter sweep / Monte Carlo study of a study: runs locally (-j N) or as a Slurm job array");
  struct Args {
    std::string file, out, collect_dir, run_dir;
    int jobs = 1, index = -1, threads = 0;
    bool slurm = false, yes = false, wait = false, dry_run = false;
    sweep::SlurmOptions so;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("SWEEP", a->file, "sweep YAML (docs/sweeps.md)");
  sub->add_option("-o,--output", a->out, "sweep folder (runs/, cache/, report/); re-runs resume");
  sub->add_option("-j,--jobs", a->jobs, "runs at once on this machine")->check(CLI::PositiveNumber);
  sub->add_flag("--yes", a->yes, "run a sweep larger than its max_runs");
  sub->add_flag("--dry-run", a->dry_run, "check the sweep and write its plan and run studies (sweep.json, runs/*/study.yaml); run nothing");
  sub->add_flag("--slurm", a->slurm, "submit the runs as a Slurm job array (sbatch) instead of running them here");
  sub->add_option("--partition", a->so.partition, "Slurm partition");
  sub->add_option("--time", a->so.time, "Slurm time limit per run (HH:MM:SS)");
  sub->add_option("--cpus-per-task", a->so.cpus_per_task, "Slurm CPUs per run")->check(CLI::PositiveNumber);
  sub->add_option("--max-parallel", a->so.max_parallel, "Slurm: at most this many runs at once (0: no limit)")->check(CLI::NonNegativeNumber);
  sub->add_option("--sbatch", a->so.sbatch, "the sbatch program");
  sub->add_flag("--wait", a->wait, "Slurm: wait for the job array to finish, then collect");
  auto* collect = sub->add_subcommand("collect", "merge a sweep's finished runs into report/ (runs.csv, sweep.json, sweep.html)");
  collect->add_option("DIR", a->collect_dir, "sweep folder")->required();
  auto* run = sub->add_subcommand("run", "run one run of a prepared sweep (a Slurm array task)");
  run->add_option("DIR", a->run_dir, "sweep folder")->required();
  run->add_option("--index", a->index, "run index (SLURM_ARRAY_TASK_ID)")->required();
  run->add_option("--threads", a->threads, "threads for the run");
  return [=, &app]() {
    std::string log_level = "warn";
    if (const auto* l = app.get_option("--log-level"); !l->empty()) log_level = l->as<std::string>();
    if (collect->parsed()) {
      const auto s = sweep::collect(a->collect_dir);
      print_summary(s, a->collect_dir);
      return s.at("counts").at("failed").get<int>() > 0 || s.at("counts").at("not_run").get<int>() > 0 ? 1 : 0;
    }
    if (run->parsed()) return sweep::run_one(a->run_dir, a->index, log_level == "warn" ? "info" : log_level, a->threads);
    if (a->file.empty() || a->out.empty()) throw Error("sweep: give SWEEP.yaml and -o DIR (or: sweep collect DIR)");
    const sweep::Sweep s = sweep::load_sweep(a->file);
    const std::vector<sweep::Run> runs = sweep::expand(s);
    if (runs.size() > s.max_runs && !a->yes)
      throw Error(fmt::format("sweep: {} runs exceed the sweep's max_runs ({}): pass --yes to run them anyway", runs.size(), s.max_runs));
    sweep::prepare(s, runs, a->out);
    if (a->dry_run) {
      fmt::print("sweep:   {} runs planned in {} ({} configurations x {} repetitions{})\n", runs.size(), a->out,
                 std::count_if(runs.begin(), runs.end(), [](const sweep::Run& r) { return r.budget.empty(); }) / s.repetitions, s.repetitions,
                 s.budget.empty() ? "" : fmt::format(", and the error budget's {} variants", s.budget.size() + 1));
      for (const auto& r : runs) fmt::print("  {}  seed {}  {}\n", r.id, r.seed, r.values.dump());
      return 0;
    }
    if (a->slurm) {
      a->so.wait = a->wait;
      const std::string job = sweep::submit_slurm(runs, a->out, a->so);
      if (job.empty()) fmt::print("sweep:   every run is finished already\n");
      else fmt::print("sweep:   submitted Slurm job array {} ({} runs): {}\n", job, runs.size(), (std::filesystem::path(a->out) / "slurm/array.sh").string());
      if (!a->wait && !job.empty()) {
        fmt::print("collect: pitlab sweep collect {} (once the array has finished)\n", a->out);
        return 0;
      }
    } else {
      sweep::LocalOptions lo;
      lo.jobs = a->jobs;
      lo.log_level = log_level;
      if (const auto* t = app.get_option("--threads"); !t->empty()) lo.threads_per_run = t->as<int>();
      sweep::run_local(runs, a->out, lo);
    }
    const auto summary = sweep::collect(a->out);
    print_summary(summary, a->out);
    return summary.at("counts").at("failed").get<int>() > 0 ? 1 : 0;
  };
}

}  // namespace pitlab::cli

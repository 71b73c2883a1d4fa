// Parameter sweeps and Monte Carlo accuracy studies (docs/sweeps.md): a base study, axes of
// overrides and repetitions expand into runs, each an independent, reproducible study with its
// own derived seed; the runs execute on this machine (`run_local`, N at a time) or as a Slurm job
// array (`write_slurm`), share the stages they have in common through a stage cache, and
// `collect` merges their reports into the sweep's table, charts and Monte Carlo checks.
//
// Sweep folder: sweep.json (the expanded plan), runs/<id>/ (study.yaml, the study's stages,
// run.json: status, error, seconds), cache/stages/ (the shared stage cache), slurm/ (job
// script and logs), report/ (runs.csv, sweep.json, sweep.html).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pitlab::cli::sweep {

// One axis: a dotted key and its values (a list), or for random designs a range.
struct Axis {
  std::string key;                      // scene.*, flight.* (the study's `set`) or a study key
  std::vector<nlohmann::json> values;   // grid (and random without a range)
  std::optional<std::pair<double, double>> range;  // random: uniform in [min, max]
};

// A switch of the error budget: overrides that turn one error source off (budget_mode off) or on.
struct BudgetSource {
  std::string name;
  nlohmann::json overrides;  // dotted key -> value
};

struct Sweep {
  std::filesystem::path file;
  std::string name;
  std::filesystem::path study;        // the base study
  nlohmann::json set = nlohmann::json::object();  // overrides every run gets (dotted key -> value), before the axes'
  std::vector<Axis> axes;
  enum class Design { Grid, Random } design = Design::Grid;
  int random_points = 0;              // configurations drawn by a random design
  int repetitions = 1;
  std::uint64_t seed = 1;
  bool common_seeds = true;           // repetition r has the same seed in every configuration
  std::size_t max_runs = 200;         // a bigger sweep needs --yes
  std::vector<std::string> metrics;   // dotted report paths collected per run
  std::vector<BudgetSource> budget;   // error budget at the first configuration
  // off: configuration 0 has every source on, each budget run switches one off (the overrides
  // turn it off), then all; on: configuration 0 has every source off, each budget run switches one
  // on alone (the overrides turn it on), then all together (issue 12's budget).
  bool budget_on = false;
  nlohmann::json config;              // the sweep file as read
};

// One run: a configuration (axis values) and a repetition.
struct Run {
  std::string id;                     // c<config>_r<repetition>, or b<source>_r<repetition> for the budget
  int configuration = 0, repetition = 0;
  std::uint64_t seed = 0;
  nlohmann::json values;              // axis key -> value
  std::string budget;                 // budget variant ("" = not a budget run; "all" = every source on, "none" = all off)
  std::string study_yaml;             // the run's study file
};

// Reads and checks a sweep; axis keys are checked by loading the base study with each of their
// values (errors name the sweep file's line and the axis). Throws InputError.
Sweep load_sweep(const std::filesystem::path& file);

// The runs of a sweep in order (configurations x repetitions, then the budget runs).
std::vector<Run> expand(const Sweep& s);

// The seed of repetition r of configuration c: SplitMix64 of the sweep seed and r (common
// seeds) or of the seed, c and r (independent), so a run's draws depend on nothing else.
std::uint64_t run_seed(const Sweep& s, int configuration, int repetition);

// Writes sweep.json and every run's study.yaml into `out` (unchanged files are not rewritten).
void prepare(const Sweep& s, const std::vector<Run>& runs, const std::filesystem::path& out);

struct LocalOptions {
  int jobs = 1;                 // runs at once
  int threads_per_run = 0;      // 0: the cores / jobs
  std::string log_level = "warn";
};

// Runs every run not finished yet (run.json ok for the same study.yaml), `jobs` at a time, with
// an overall progress line; a failed run is recorded with its error and the rest go on.
// Returns the number of failed runs.
int run_local(const std::vector<Run>& runs, const std::filesystem::path& out, const LocalOptions& options);

// One run (a Slurm array task): the study of runs[index] with the shared stage cache.
int run_one(const std::filesystem::path& out, int index, const std::string& log_level, int threads);

struct SlurmOptions {
  std::string partition, time = "02:00:00", sbatch = "sbatch";
  int cpus_per_task = 2;
  int max_parallel = 0;         // %N of the array; 0: no limit
  bool wait = false;            // sbatch --wait
};

// Writes slurm/array.sh (one array task per run) and submits it with sbatch; returns the job id
// (or the exit code's failure as InputError naming sbatch). Throws Error when sbatch is missing.
std::string submit_slurm(const std::vector<Run>& runs, const std::filesystem::path& out, const SlurmOptions& options);

// Merges the runs' reports into report/ (runs.csv, sweep.json, sweep.html). Returns the sweep
// summary (schema pitlab.sweep).
nlohmann::json collect(const std::filesystem::path& out);

}  // namespace pitlab::cli::sweep

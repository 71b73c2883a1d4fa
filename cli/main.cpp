// pitlab: command-line entry point. Exit codes: 0 success, 1 runtime error (bad input, failed
// stage), 2 usage error. Errors are one line on stderr.
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <iostream>
#include <map>
#include <memory>

#include "command.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/log.hpp"
#include "pitlab/core/version.hpp"

namespace {

constexpr pitlab::cli::Command kCommands[] = {
    {"info", pitlab::cli::add_info},
    {"convert", pitlab::cli::add_convert},
    {"scene", pitlab::cli::add_scene},
    {"fly", pitlab::cli::add_fly},
    {"scan", pitlab::cli::add_scan},
    {"helmert", pitlab::cli::add_helmert},
    {"accuracy", pitlab::cli::add_accuracy},
    {"reconstruct", pitlab::cli::add_reconstruct},
    {"pose-accuracy", pitlab::cli::add_pose_accuracy},
    {"dense-score", pitlab::cli::add_dense_score},
    {"georef", pitlab::cli::add_georef},
    {"icp", pitlab::cli::add_icp},
    {"dem", pitlab::cli::add_dem},
    {"volume", pitlab::cli::add_volume},
    {"profile", pitlab::cli::add_profile},
    {"gate", pitlab::cli::add_gate},
    {"densify", pitlab::cli::add_densify},
    {"filter", pitlab::cli::add_filter},
    {"m3c2", pitlab::cli::add_m3c2},
    {"orient", pitlab::cli::add_orient},
    {"study", pitlab::cli::add_study},
    {"compare", pitlab::cli::add_compare},
    {"sweep", pitlab::cli::add_sweep},
    {"import", pitlab::cli::add_import},
    {"ortho", pitlab::cli::add_ortho},
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pitlab: how accurate is a UAV photogrammetry survey? Simulates flights over ground-truth\n"
               "scenes, runs the survey's estimators and compares the results with the truth."};
  // Every option's default in its --help line (issue 27: "--help shows no defaults").
  app.option_defaults()->always_capture_default();
  app.set_version_flag("--version", std::string("pitlab ") + pitlab::kVersion + " (" + pitlab::kGitRevision + ")");
  std::string log_level = "info";
  int threads = 0;
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_option("--threads", threads, "worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  app.require_subcommand(1, 1);

  std::map<const CLI::App*, pitlab::cli::Runner> runners;
  for (const auto& c : kCommands) {
    pitlab::cli::Runner run = c.add(app);
    runners[app.get_subcommand(c.name)] = std::move(run);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "pitlab: " << e.what() << " (run 'pitlab --help')\n";
    return 2;
  }

  try {
    pitlab::setup_logging(log_level);
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0)
      limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    static_cast<std::size_t>(threads));
    for (const CLI::App* sub : app.get_subcommands()) return runners.at(sub)();
    return 2;
  } catch (const pitlab::Error& e) {
    std::cerr << "pitlab: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "pitlab: internal error: " << e.what() << "\n";
    return 1;
  }
}

// The registry of pitlab subcommands. Each subcommand lives in its own cmd_*.cpp file and exposes
// one function that adds itself to the application and returns the function that runs it once the
// command line has been parsed. cli/ only parses arguments and calls library functions.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "pitlab/core/frame.hpp"

namespace pitlab::cli {

// Runs a parsed subcommand; returns the process exit code. Throws pitlab::Error on failure.
using Runner = std::function<int()>;

struct Command {
  const char* name;
  Runner (*add)(CLI::App& app);
};

// A --frame style option value as a Frame; a bad value is a pitlab::Error naming the option.
Frame frame_option(const std::string& text, const char* option);

// Defined in the cmd_*.cpp files; listed once in main.cpp.
Runner add_info(CLI::App& app);
Runner add_convert(CLI::App& app);
Runner add_scene(CLI::App& app);
Runner add_fly(CLI::App& app);
Runner add_scan(CLI::App& app);
Runner add_helmert(CLI::App& app);
Runner add_accuracy(CLI::App& app);
Runner add_reconstruct(CLI::App& app);
Runner add_pose_accuracy(CLI::App& app);
Runner add_georef(CLI::App& app);
Runner add_icp(CLI::App& app);
Runner add_dem(CLI::App& app);
Runner add_volume(CLI::App& app);
Runner add_profile(CLI::App& app);
Runner add_gate(CLI::App& app);
Runner add_filter(CLI::App& app);
Runner add_densify(CLI::App& app);
Runner add_m3c2(CLI::App& app);
Runner add_orient(CLI::App& app);
Runner add_study(CLI::App& app);
Runner add_compare(CLI::App& app);

}  // namespace pitlab::cli

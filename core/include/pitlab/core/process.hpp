// Runs another program (povray, gnuplot, sbatch) without a shell: the arguments reach it as they
// are, so no path or name in them can be read as a command (core/quote.hpp is for the files those
// programs read).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace pitlab {

struct ProcessOptions {
  std::filesystem::path cwd;     // working directory of the program; empty: this process's
  std::filesystem::path output;  // stdout and stderr written to this file; empty: see `capture`
  bool capture = false;          // stdout and stderr returned in ProcessResult::output (when `output` is empty)
};

struct ProcessResult {
  int exit_code = 0;   // the program's exit status; 128 + N when killed by signal N; 127 when it could not be started
  std::string output;  // with ProcessOptions::capture
};

// Runs argv[0] (looked up on PATH when it holds no '/') with argv[1..] via posix_spawnp and waits
// for it. Throws pitlab::Error only when argv is empty or the output file cannot be opened; a
// program that is missing or fails is an exit code, for the caller to word.
ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options = {});

}  // namespace pitlab

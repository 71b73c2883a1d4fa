// Runs the pitlab executable under test (PITLAB_EXE) from the cli and study tests: exit code,
// stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "../core/test_util.hpp"

namespace pitlab::test {

struct Result {
  int code;
  std::string out, err;
};

inline Result pitlab(const TempDir& dir, const std::string& args) {
  const auto out = dir / ".stdout", err = dir / ".stderr";
  const std::string cmd = std::string(PITLAB_EXE) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  Result r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(out), read_file(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

inline nlohmann::json read_json_file(const std::filesystem::path& p) { return nlohmann::json::parse(read_file(p)); }

}  // namespace pitlab::test

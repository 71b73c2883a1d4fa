// Atomic output: every file pitlab writes is first written to a temporary file in the target's
// directory and renamed over the target only when complete, so a crash or an error never leaves a
// half-written output (rename(2) within one file system is atomic on POSIX).
#pragma once

#include <filesystem>
#include <string_view>

namespace pitlab {

class AtomicOutput {
 public:
  // Creates the target's parent directories; does not create the temporary file itself.
  explicit AtomicOutput(std::filesystem::path target);
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  ~AtomicOutput();  // removes the temporary file unless committed

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  // Renames the temporary file onto the target. Throws pitlab::Error on failure.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// Writes `content` to `path` atomically.
void write_text_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace pitlab

// Progress of long work (images rendered, pairs matched, ICP iterations): a redrawn bar on a
// terminal, and periodic log lines (every 10 % or 10 s) when stderr is not a terminal (CI, Slurm
// logs). Thread-safe: workers call advance() concurrently.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace pitlab {

enum class ProgressStyle { Auto, Bar, Log, Silent };

class Progress {
 public:
  Progress(std::string label, std::size_t total, ProgressStyle style = ProgressStyle::Auto);
  ~Progress();  // calls finish()
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(std::size_t n = 1);
  // Prints the final state once ("label: 30/30 done in 12.3 s").
  void finish();
  std::size_t done() const { return done_.load(); }

 private:
  void report(std::size_t done, bool final);

  std::string label_;
  std::size_t total_;
  ProgressStyle style_;
  std::atomic<std::size_t> done_{0};
  std::atomic<bool> finished_{false};
  std::mutex print_;
  std::chrono::steady_clock::time_point start_, last_print_;
  std::size_t last_logged_decile_ = 0;
};

}  // namespace pitlab

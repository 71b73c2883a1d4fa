#include "pitlab/core/progress.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <fmt/format.h>

namespace pitlab {

Progress::Progress(std::string label, std::size_t total, ProgressStyle style)
    : label_(std::move(label)), total_(total), style_(style) {
  if (style_ == ProgressStyle::Auto) style_ = ::isatty(STDERR_FILENO) ? ProgressStyle::Bar : ProgressStyle::Log;
  start_ = last_print_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { finish(); }

void Progress::advance(std::size_t n) {
  const std::size_t d = done_.fetch_add(n) + n;
  if (style_ == ProgressStyle::Silent) return;
  std::unique_lock lock(print_, std::try_to_lock);  // a busy printer means someone reports already
  if (lock.owns_lock()) report(d, false);
}

void Progress::finish() {
  if (finished_.exchange(true) || style_ == ProgressStyle::Silent) return;
  std::lock_guard lock(print_);
  report(done_.load(), true);
}

void Progress::report(std::size_t d, bool final) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  const double frac = total_ ? static_cast<double>(d) / static_cast<double>(total_) : 1.0;
  if (style_ == ProgressStyle::Bar) {
    if (!final && since < 0.1) return;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(frac * kWidth);
    const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
    std::fprintf(stderr, "\r%s [%s%s] %zu/%zu %3.0f%% %s", label_.c_str(), std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(kWidth - filled), ' ').c_str(), d, total_, 100.0 * frac,
                 final ? fmt::format("done in {:.1f} s\n", elapsed).c_str() : fmt::format("ETA {:.0f} s ", eta).c_str());
    std::fflush(stderr);
  } else {
    const auto decile = static_cast<std::size_t>(frac * 10.0);
    if (!final && decile <= last_logged_decile_ && since < 10.0) return;
    last_logged_decile_ = decile;
    if (final) spdlog::info("{}: {}/{} done in {:.1f} s", label_, d, total_, elapsed);
    else spdlog::info("{}: {}/{} ({:.0f} %)", label_, d, total_, 100.0 * frac);
  }
  last_print_ = now;
}

}  // namespace pitlab

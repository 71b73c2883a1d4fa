#include "pitlab/core/atomic_file.hpp"

#include <atomic>
#include <cstdio>
#include <fmt/format.h>
#include <unistd.h>

#include "pitlab/core/error.hpp"

namespace pitlab {
namespace fs = std::filesystem;

AtomicOutput::AtomicOutput(fs::path target) : target_(std::move(target)) {
  static std::atomic<unsigned> counter{0};
  std::error_code ec;
  if (target_.has_parent_path()) fs::create_directories(target_.parent_path(), ec);
  if (ec) throw Error(fmt::format("{}: cannot create directory: {}", target_.parent_path().string(), ec.message()));
  temp_ = target_;
  temp_ += fmt::format(".tmp.{}.{}", static_cast<long>(::getpid()), counter++);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicOutput::commit() {
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) throw Error(fmt::format("{}: cannot write: {}", target_.string(), ec.message()));
  committed_ = true;
}

void write_text_atomically(const fs::path& path, std::string_view content) {
  AtomicOutput out(path);
  std::FILE* f = std::fopen(out.temp_path().c_str(), "wb");
  if (!f) throw Error(fmt::format("{}: cannot open for writing", path.string()));
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  if (std::fclose(f) != 0 || !ok) throw Error(fmt::format("{}: write failed", path.string()));
  out.commit();
}

}  // namespace pitlab

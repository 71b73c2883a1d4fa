// PLY read/write throughput (binary little-endian, float64 positions) at 1M and 20M points,
// against the cost of reading the same file bytes with fread (the page-cache ceiling).
// Reported as bytes/s and points/s; compare ratios within one run (the machines are noisy).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>
#include <filesystem>
#include <random>
#include <unistd.h>
#include <vector>

#include "pitlab/core/ply.hpp"

namespace {
namespace fs = std::filesystem;

// xyz only, or xyz + normals + colours + one float field (a typical survey cloud record, 43 bytes).
pitlab::PointCloud make_cloud(std::size_t n, bool attributes) {
  pitlab::PointCloud c;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-500.0, 500.0);
  c.positions.resize(n);
  for (auto& p : c.positions) p = {u(rng), u(rng), 0.01 * u(rng)};
  if (attributes) {
    c.normals.assign(n, Eigen::Vector3f(0, 0, 1));
    c.colors.assign(n, {100, 150, 200});
    c.fields.push_back({"sigma_m", std::vector<double>(n, 0.02), pitlab::ValueType::Float32});
  }
  return c;
}

fs::path bench_file(std::size_t n, bool attributes) {
  return fs::temp_directory_path() / ("pitlab_bench_" + std::to_string(::getpid()) + "_" + std::to_string(n) +
                                      (attributes ? "_attr" : "_xyz") + ".ply");
}

// Writes the input file once per (size, layout) and removes it at exit.
const fs::path& input_file(std::size_t n, bool attributes) {
  static std::map<std::pair<std::size_t, bool>, fs::path> files;
  auto [it, inserted] = files.try_emplace({n, attributes}, bench_file(n, attributes));
  if (inserted) {
    pitlab::write_ply(it->second, make_cloud(n, attributes));
    static struct Cleanup {
      ~Cleanup() {
        for (const auto& [k, p] : files) fs::remove(p);
      }
    } cleanup;
  }
  return it->second;
}

void BM_PlyRead(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool attributes = state.range(1) != 0;
  const fs::path& file = input_file(n, attributes);
  for (auto _ : state) {
    pitlab::PointCloud c = pitlab::read_ply(file);
    benchmark::DoNotOptimize(c.positions.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * fs::file_size(file)));
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(n * state.iterations()), benchmark::Counter::kIsRate);
}

void BM_PlyWrite(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool attributes = state.range(1) != 0;
  const pitlab::PointCloud c = make_cloud(n, attributes);
  const fs::path out = bench_file(n, attributes).replace_extension(".out.ply");
  for (auto _ : state) pitlab::write_ply(out, c);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * fs::file_size(out)));
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(n * state.iterations()), benchmark::Counter::kIsRate);
  fs::remove(out);
}

// The ceiling: fread of the same bytes into one buffer, from the page cache.
void BM_FreadSameFile(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const fs::path& file = input_file(n, state.range(1) != 0);
  std::vector<char> buf(fs::file_size(file));
  for (auto _ : state) {
    std::FILE* f = std::fopen(file.c_str(), "rb");
    benchmark::DoNotOptimize(std::fread(buf.data(), 1, buf.size(), f));
    std::fclose(f);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * buf.size()));
}

// Page-cache read speed proper: the file in 1 MiB reads into one reused buffer (what `cat` does).
void BM_FreadChunked(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const fs::path& file = input_file(n, state.range(1) != 0);
  std::vector<char> buf(1 << 20);
  for (auto _ : state) {
    std::FILE* f = std::fopen(file.c_str(), "rb");
    while (std::fread(buf.data(), 1, buf.size(), f) == buf.size()) benchmark::ClobberMemory();
    std::fclose(f);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * fs::file_size(file)));
}

// The same with a freshly allocated buffer per read, as any reader producing a new cloud must do:
// includes the first-touch page faults of the destination memory.
void BM_FreadFreshBuffer(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const fs::path& file = input_file(n, state.range(1) != 0);
  const std::size_t size = fs::file_size(file);
  for (auto _ : state) {
    std::unique_ptr<char[]> buf(new char[size]);
    std::FILE* f = std::fopen(file.c_str(), "rb");
    benchmark::DoNotOptimize(std::fread(buf.get(), 1, size, f));
    std::fclose(f);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * size));
}

#define PITLAB_IO_ARGS ->Args({1000000, 0})->Args({1000000, 1})->Args({20000000, 0})->Args({20000000, 1})->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_FreadSameFile) PITLAB_IO_ARGS;
BENCHMARK(BM_FreadFreshBuffer) PITLAB_IO_ARGS;
BENCHMARK(BM_FreadChunked) PITLAB_IO_ARGS;
BENCHMARK(BM_PlyRead) PITLAB_IO_ARGS;
BENCHMARK(BM_PlyWrite) PITLAB_IO_ARGS;

}  // namespace

BENCHMARK_MAIN();  // one main for all bench/*.cpp

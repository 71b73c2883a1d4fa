// Shared helpers: atomic output, seeded RNG streams (against published reference values), progress.
#include <thread>

#include <gtest/gtest-spi.h>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/log.hpp"
#include "pitlab/core/progress.hpp"
#include "pitlab/core/rng.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {
using test::TempDir;

TEST(AtomicOutput, TargetAppearsOnlyOnCommit) {
  TempDir dir;
  {
    AtomicOutput out(dir / "sub" / "a.txt");
    test::write_file(out.temp_path(), "partial");
    EXPECT_FALSE(std::filesystem::exists(dir / "sub" / "a.txt"));
    // not committed: as if the writer had failed half way
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir / "sub"));
  write_text_atomically(dir / "sub" / "a.txt", "complete");
  EXPECT_EQ(test::read_file(dir / "sub" / "a.txt"), "complete");
  write_text_atomically(dir / "sub" / "a.txt", "replaced");
  EXPECT_EQ(test::read_file(dir / "sub" / "a.txt"), "replaced");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir / "sub"), {}), 1);
}

// Reference values: SplitMix64 seeded with 0 yields 0xE220A8397B1DCDAF first (Vigna's splitmix64.c);
// FNV-1a 64 of "" is the offset basis and of "a" is 0xAF63DC4C8601EC8C (Fowler/Noll/Vo test vectors).
TEST(Rng, BuildingBlocksMatchPublishedValues) {
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(fnv1a64(""), 0xCBF29CE484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xAF63DC4C8601EC8Cull);
}

TEST(Rng, StreamsAreReproducibleAndIndependent) {
  EXPECT_EQ(derive_seed(42, "render"), derive_seed(42, "render"));
  EXPECT_NE(derive_seed(42, "render"), derive_seed(42, "gnss"));
  EXPECT_NE(derive_seed(42, "render"), derive_seed(43, "render"));
  Rng a = make_rng(7, "noise"), b = make_rng(7, "noise");
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a(), b());
}

TEST(Progress, CountsConcurrentAdvances) {
  Progress p("work", 4000, ProgressStyle::Silent);
  std::vector<std::thread> workers;
  for (int t = 0; t < 4; ++t)
    workers.emplace_back([&p] {
      for (int i = 0; i < 1000; ++i) p.advance();
    });
  for (auto& w : workers) w.join();
  EXPECT_EQ(p.done(), 4000u);
}

TEST(Progress, LogStyleReportsWithoutATerminal) {
  setup_logging("info");
  testing::internal::CaptureStderr();
  {
    Progress p("images rendered", 20, ProgressStyle::Log);
    for (int i = 0; i < 20; ++i) p.advance();
  }
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, ::testing::HasSubstr("images rendered: 20/20 done"));
  EXPECT_EQ(err.find('\r'), std::string::npos);  // no bar redraws in logs
}

// The test helper itself must fail when it should: no exception, a different one, or a message
// without the expected part.
TEST(TestHelpers, ExpectInputErrorCatchesMistakes) {
  EXPECT_NONFATAL_FAILURE(PITLAB_EXPECT_INPUT_ERROR((void)0, "x"), "expected pitlab::InputError");
  EXPECT_NONFATAL_FAILURE(PITLAB_EXPECT_INPUT_ERROR(throw InputError({"f.csv", 3}, "bad value"), "f.csv:4"), "f.csv:4");
  EXPECT_NONFATAL_FAILURE(PITLAB_EXPECT_INPUT_ERROR(throw InputError({"f.csv"}, "two\nlines"), "two"), "not one line");
  PITLAB_EXPECT_INPUT_ERROR(throw InputError({"f.csv", 3, 7, "column 'z'"}, "bad value"), "f.csv:3:7", "column 'z'", "bad value");
}

}  // namespace
}  // namespace pitlab

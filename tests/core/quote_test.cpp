// Strings that reach another program's language stay data (core/quote.hpp), and programs run
// without a shell (core/process.hpp). The truth is the other program itself: /bin/sh must print
// back exactly the string it was given as one quoted word.
#include <fmt/format.h>

#include <fstream>

#include "pitlab/core/error.hpp"
#include "pitlab/core/process.hpp"
#include "pitlab/core/quote.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {
using test::TempDir;
using ::testing::HasSubstr;

// Hostile strings: quotes of each kind, a newline that would start a new command, backquotes and
// $(...) command substitution, a trailing backslash, gnuplot's and the shell's comment characters.
const std::vector<std::string> kHostile = {
    "plain", "", "it's", "b' 1)\nsystem \"touch FILE\"\nset xtics ('c", "`touch FILE`", "$(touch FILE)", "a\\", "\"; rm -rf x; \"",
    "#comment", "tab\there", "'''", "$HOME ${PATH} !! * ? [a]", "semi;colon && or || pipe | amp & <in >out"};

TEST(Quote, ShellQuotedWordsReachTheProgramUnchanged) {
  TempDir dir;
  for (const auto& s : kHostile) {
    ProcessOptions o;
    o.capture = true;
    o.cwd = dir.path();
    const ProcessResult r = run_process({"/bin/sh", "-c", "printf %s " + shell_quote(s)}, o);
    EXPECT_EQ(r.exit_code, 0) << s;
    EXPECT_EQ(r.output, s);
  }
  EXPECT_TRUE(dir.entries().empty());  // nothing touched
  EXPECT_THROW(shell_quote(std::string("a\0b", 3)), Error);
}

TEST(Quote, GnuplotAndPovRayLiterals) {
  EXPECT_EQ(gnuplot_string("it's"), "'it'.\"'\".'s'");
  EXPECT_EQ(gnuplot_string("a\nb\r"), "'a b '");  // a newline would end the command
  EXPECT_EQ(gnuplot_data_string("say \"hi\"\n"), "\"say 'hi' \"");
  EXPECT_EQ(povray_string("/data/a \"b\" \\c"), "\"/data/a \\\"b\\\" \\c\"");
  EXPECT_THROW(povray_string("a\nb"), Error);
  EXPECT_THROW(povray_string("ends\\"), Error);
  EXPECT_THROW(povray_string("a\\\"b"), Error);
}

TEST(Process, ArgumentsExitCodesOutputAndWorkingDirectory) {
  TempDir dir;
  ProcessOptions o;
  o.cwd = dir.path();
  o.output = dir / "log.txt";
  // The argument is one argv entry: its ';' and '$(...)' are never read by a shell.
  EXPECT_EQ(run_process({"printf", "%s|", "x; touch injected $(touch injected2)"}, o).exit_code, 0);
  EXPECT_EQ(test::read_file(dir / "log.txt"), "x; touch injected $(touch injected2)|");
  EXPECT_FALSE(std::filesystem::exists(dir / "injected"));
  EXPECT_EQ(run_process({"/bin/sh", "-c", "pwd; echo err >&2; exit 3"}, o).exit_code, 3);
  EXPECT_EQ(test::read_file(dir / "log.txt"), std::filesystem::canonical(dir.path()).string() + "\nerr\n");
  EXPECT_EQ(run_process({"/bin/sh", "-c", "kill -TERM $$"}).exit_code, 128 + 15);
  EXPECT_EQ(run_process({"pitlab-no-such-program"}).exit_code, 127);
  EXPECT_THROW(run_process({}), Error);
  o.output = dir / "missing-folder" / "log.txt";
  try {
    run_process({"true"}, o);
    ADD_FAILURE() << "expected an error for an unwritable log";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing-folder/log.txt"));
  }
}

}  // namespace
}  // namespace pitlab

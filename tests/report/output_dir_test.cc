// report::OutputDir (src/report/output_dir.*), in process: owned-name patterns, the refusal of
// an earlier run's result-dependent files, --force's clean-up of stale ones, the guard against
// staging a file the policy does not name, the umask, and a hard link planted at the lock.
#include "report/output_dir.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "common/errors.h"

namespace quadtune::report {
namespace {

namespace fs = std::filesystem;

class OutputDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("quadtune_output_dir_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Plant(const std::string& name, const std::string& text = "old\n") const {
    fs::create_directories(dir_);
    std::ofstream(dir_ / name) << text;
  }
  fs::path dir_;
};

TEST(OwnedNameMatches, OneStarStandsForOneOrMoreCharacters) {
  EXPECT_TRUE(OwnedNameMatches("trace.csv", "trace.csv"));
  EXPECT_FALSE(OwnedNameMatches("trace.csv", "trace.csv.bak"));
  EXPECT_TRUE(OwnedNameMatches("trace_*.csv", "trace_hover.csv"));
  EXPECT_FALSE(OwnedNameMatches("trace_*.csv", "trace_.csv"));  // the star is not empty
  EXPECT_FALSE(OwnedNameMatches("trace_*.csv", "trace.csv"));
  EXPECT_FALSE(OwnedNameMatches("trace_*.csv", "trace_hover.yaml"));
  EXPECT_TRUE(OwnedNameMatches("*.svg", "a.svg"));
  EXPECT_FALSE(OwnedNameMatches("*.svg", ".svg"));
}

// A result-dependent file of an earlier run (here a trace of a scenario this run may not
// have) means an earlier run: refused without --force, and named.
TEST_F(OutputDirTest, AnEarlierRunsPatternFileIsRefusedAndNamed) {
  Plant("trace_gust.csv");
  try {
    OutputDir d(dir_.string(), {.owns = {"trace.csv"}, .owns_patterns = {"trace_*.csv"},
                                .command = "quadtune stress"});
    FAIL() << "an earlier run's trace was not noticed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trace_gust.csv"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(dir_ / "trace_gust.csv"));  // refused: nothing touched
}

// Under --force the run replaces the earlier one: a pattern file it did not write goes, one it
// wrote is the new one, and files of no pattern are left alone.
TEST_F(OutputDirTest, ForceRemovesStalePatternFilesAtCommitAndNothingElse) {
  Plant("trace_gust.csv");
  Plant("trace_hover.csv");
  Plant("notes.txt");
  {
    OutputDir d(dir_.string(),
                {.owns = {"trace.csv"}, .owns_patterns = {"trace_*.csv"}, .force = true});
    d.Stage("trace_hover.csv", "new\n");
    EXPECT_TRUE(fs::exists(dir_ / "trace_gust.csv"));  // nothing removed before Commit
    d.Commit();
  }
  EXPECT_FALSE(fs::exists(dir_ / "trace_gust.csv"));
  std::ifstream in(dir_ / "trace_hover.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "new");
  EXPECT_TRUE(fs::exists(dir_ / "notes.txt"));
}

// A name from the user (init --out 'gains*.yaml') is literal: its '*' matches nothing else, so
// other files are neither an earlier run nor removed under --force (found in review: a pattern
// there deleted gains_old.yaml).
TEST_F(OutputDirTest, AStarInALiteralOwnedNameIsJustACharacter) {
  Plant("gains_old.yaml");
  {
    OutputDir d(dir_.string(), {.owns = {"gains*.yaml"}});  // no --force: nothing is in the way
    d.Stage("gains*.yaml", "K1: [1, 1, 1]\n");
    d.Commit();
  }
  EXPECT_TRUE(fs::exists(dir_ / "gains_old.yaml"));
  {
    OutputDir d(dir_.string(), {.owns = {"gains*.yaml"}, .force = true});
    d.Stage("gains*.yaml", "K1: [2, 2, 2]\n");
    d.Commit();
  }
  EXPECT_TRUE(fs::exists(dir_ / "gains_old.yaml"));
  EXPECT_TRUE(fs::exists(dir_ / "gains*.yaml"));
}

// A command that stages a file its policy does not name has a bug: the file would escape the
// earlier-run check. Refused at Stage, and nothing is written.
TEST_F(OutputDirTest, StagingAFileThePolicyDoesNotNameIsAProgrammingError) {
  {
    OutputDir d(dir_.string(), {.owns = {"a.json"}});
    EXPECT_THROW(d.Stage("b.json", "{}\n"), std::logic_error);
    EXPECT_NO_THROW(d.Stage("problem.yaml", "x: 1\n"));  // every command may write it
  }
  EXPECT_FALSE(fs::exists(dir_ / "b.json"));
}

// Files get 0666 less the umask, as open(2) would give, not a fixed 0644.
TEST_F(OutputDirTest, NewFilesFollowTheUmask) {
  const mode_t old = ::umask(077);
  {
    OutputDir d(dir_.string(), {.owns = {"a.json"}});
    d.Stage("a.json", "{}\n");
    d.Commit();
  }
  ::umask(old);
  struct stat st {};
  ASSERT_EQ(::stat((dir_ / "a.json").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  fs::remove(dir_ / "a.json");
  ::umask(022);
  {
    OutputDir d(dir_.string(), {.owns = {"a.json"}});
    d.Stage("a.json", "{}\n");
    d.Commit();
  }
  ::umask(old);
  ASSERT_EQ(::stat((dir_ / "a.json").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
}

// The lock file is truncated and written: a hard link planted at its name must not make the
// run do that to another file.
TEST_F(OutputDirTest, AHardLinkAtTheLockIsRefusedAndItsTargetUntouched) {
  fs::create_directories(dir_);
  const fs::path victim = dir_.parent_path() / ("quadtune_victim_" + std::to_string(::getpid()));
  std::ofstream(victim) << "precious\n";
  fs::create_hard_link(victim, dir_ / kLockFileName);
  EXPECT_THROW(OutputDir(dir_.string(), {.owns = {"a.json"}}), InputError);
  std::ifstream in(victim);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "precious");
  fs::remove(victim);
}

}  // namespace
}  // namespace quadtune::report

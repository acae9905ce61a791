// quadtune under mpirun (the MPI build, QUADTUNE_MPI=ON; issue 20): the class guarantee's
// members split over 1, 2 and 3 ranks give the bytes of the plain run; a command that is not
// distributed runs on rank 0 alone with the same bytes; a refusal that only rank 0 sees (its
// output directory) ends every rank at once; bad input is said once; a rank that dies ends the
// job and nothing is written. This machine has 2 cores: 3 ranks are oversubscribed (correctness
// only; speed is in tests/bench).
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "integration/quadtune_process.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using quadtune::testing::ProcessResult;
using quadtune::testing::QuadtuneBinary;
using quadtune::testing::ReadText;
using quadtune::testing::RunQuadtune;
using quadtune::testing::ShellQuote;
using quadtune::testing::TempDir;

const char* const kProblem = "tests/data/assure/smoke_class.yaml";

/// `mpirun -np RANKS quadtune ARGS` (with `env` before it), under a time limit: a job that
/// hangs (a rank waiting for one that left) fails the test instead of the suite.
ProcessResult Mpirun(int ranks, const std::vector<std::string>& args, const fs::path& capture,
                     const std::string& env = "") {
  ProcessResult r;
  // 120 s: the guarantee below takes about 5 s of CPU on one core; a hang is the only way to
  // reach it. --allow-run-as-root: CI runs as root; --oversubscribe: 3 ranks on 2 cores.
  r.command = env + " timeout 120 " + ShellQuote(QUADTUNE_TEST_MPIEXEC) +
              " --allow-run-as-root --oversubscribe -np " + std::to_string(ranks) + " " +
              ShellQuote(QuadtuneBinary());
  for (const auto& a : args) r.command += " " + ShellQuote(a);
  const fs::path out = capture / "stdout.txt", err = capture / "stderr.txt";
  const std::string full = r.command + " </dev/null >" + ShellQuote(out.string()) + " 2>" +
                           ShellQuote(err.string());
  const int status = std::system(full.c_str());
  if (status != -1 && WIFEXITED(status)) {
    r.exited = true;
    r.exit_code = WEXITSTATUS(status);
  }
  r.out = ReadText(out);
  r.err = ReadText(err);
  return r;
}

json Untimed(const fs::path& file) {
  json j = json::parse(ReadText(file));
  j.erase("wall_seconds");
  j.erase("threads");
  return j;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(MpiCli, TheGuaranteeGivesThePlainRunsBytesOnOneTwoAndThreeRanks) {
  TempDir plain, cap;
  const ProcessResult ref = RunQuadtune(
      {"guarantee", kProblem, "--threads", "1", "--no-report", "--out", (plain / "o").string()},
      cap.path());
  ASSERT_TRUE(ref.exited) << ref.Describe();
  ASSERT_LE(ref.exit_code, 1) << ref.Describe();
  const json reference = Untimed(plain / "o" / "guarantee.json");
  for (int ranks : {1, 2, 3}) {
    TempDir run;
    const ProcessResult r = Mpirun(ranks, {"guarantee", kProblem, "--threads", "1", "--no-report",
                                           "--out", (run / "o").string()},
                                   cap.path());
    ASSERT_TRUE(r.exited) << r.Describe();
    EXPECT_EQ(r.exit_code, ref.exit_code) << r.Describe();
    EXPECT_EQ(Untimed(run / "o" / "guarantee.json"), reference) << ranks << " ranks";
    EXPECT_EQ(ReadText(run / "o" / "worst.yaml"), ReadText(plain / "o" / "worst.yaml"));
    EXPECT_EQ(ReadText(run / "o" / "metrics.json"), ReadText(plain / "o" / "metrics.json"));
    // Printed once (rank 0), and saying how the work was split.
    EXPECT_EQ(Count(r.out, "quadtune guarantee "), 1) << r.out;
    if (ranks > 1) {
      EXPECT_NE(r.out.find(std::to_string(ranks) + " ranks x 1 threads"), std::string::npos) << r.out;
    }
  }
}

TEST(MpiCli, ACommandThatIsNotDistributedRunsOnRankZeroWithTheSameBytes) {
  TempDir plain, run, cap;
  const ProcessResult ref = RunQuadtune(
      {"simulate", "problems/smoke.yaml", "--no-report", "--out", (plain / "o").string()}, cap.path());
  ASSERT_EQ(ref.exit_code, 0) << ref.Describe();
  const ProcessResult r = Mpirun(
      2, {"simulate", "problems/smoke.yaml", "--no-report", "--out", (run / "o").string()}, cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_EQ(ReadText(run / "o" / "metrics.json"), ReadText(plain / "o" / "metrics.json"));
  EXPECT_NE(r.err.find("runs on rank 0 alone"), std::string::npos) << r.err;
}

// Only rank 0 takes the output directory: when it refuses (an earlier run is there), the other
// ranks must learn it before the distributed work, or they would wait for rank 0 forever.
TEST(MpiCli, ARefusedOutputDirectoryEndsEveryRankAtOnce) {
  TempDir run, cap;
  const std::vector<std::string> args = {"guarantee", kProblem, "--threads", "1", "--no-report",
                                         "--out", (run / "o").string()};
  ASSERT_LE(Mpirun(2, args, cap.path()).exit_code, 1);
  const ProcessResult again = Mpirun(2, args, cap.path());
  ASSERT_TRUE(again.exited) << again.Describe();
  EXPECT_EQ(again.exit_code, 2) << again.Describe();
  EXPECT_EQ(Count(again.err, "holds an earlier run"), 1) << again.err;
}

TEST(MpiCli, BadInputIsRefusedOnceWithExit2) {
  TempDir run, cap;
  const ProcessResult r = Mpirun(
      3, {"guarantee", kProblem, "--epsilon", "5", "--out", (run / "o").string()}, cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_EQ(Count(r.err, "quadtune: error"), 1) << r.err;
  EXPECT_NE(r.err.find("epsilon"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(run / "o" / "guarantee.json"));
}

// A rank killed in the middle of the work (QUADTUNE_FAULT_KILL_RANK, cluster::FaultPoint):
// mpirun ends the whole job with a failure, and no result is written.
TEST(MpiCli, ARankThatDiesEndsTheJobAndNothingIsWritten) {
  TempDir run, cap;
  const ProcessResult r = Mpirun(2, {"guarantee", kProblem, "--threads", "1", "--no-report",
                                     "--out", (run / "o").string()},
                                 cap.path(), "QUADTUNE_FAULT_KILL_RANK=1");
  ASSERT_TRUE(r.exited) << r.Describe();  // timeout exits 124 on a hang: the job must end by itself
  EXPECT_NE(r.exit_code, 0) << r.Describe();
  EXPECT_NE(r.exit_code, 124) << "the job hung: " << r.Describe();
  EXPECT_FALSE(fs::exists(run / "o" / "guarantee.json"));
  EXPECT_FALSE(fs::exists(run / "o" / "worst.yaml"));
}

}  // namespace

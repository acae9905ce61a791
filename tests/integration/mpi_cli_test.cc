// quadtune under mpirun (the MPI build, QUADTUNE_MPI=ON; issue 20): the class guarantee's
// members split over 1, 2 and 3 ranks give the bytes of the plain run; a command that is not
// distributed runs on rank 0 alone with the same bytes; a refusal that only rank 0 sees (its
// output directory) ends every rank at once; bad input is said once; a rank that dies ends the
// job and nothing is written. This machine has 2 cores: 3 ranks are oversubscribed (correctness
// only; speed is in tests/bench).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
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

/// A run file without what measures time or the machine.
json UntimedRun(const fs::path& file) {
  json j = json::parse(ReadText(file));
  for (const char* k : {"wall_seconds", "cpu_seconds", "threads"}) j.erase(k);
  return j;
}

/// `quadtune ARGS --out DIR` plainly and at 2 and 3 ranks: the same `run_file` (timings aside),
/// the same bytes of `files`, the same exit code.
void ExpectSameAcrossRanks(const std::vector<std::string>& args, const std::string& run_file,
                           const std::vector<std::string>& files) {
  TempDir plain, cap;
  std::vector<std::string> with_out = args;
  with_out.insert(with_out.end(), {"--out", (plain / "o").string()});
  const ProcessResult ref = RunQuadtune(with_out, cap.path());
  ASSERT_TRUE(ref.exited) << ref.Describe();
  ASSERT_LE(ref.exit_code, 1) << ref.Describe();
  for (int ranks : {2, 3}) {
    TempDir run;
    with_out = args;
    with_out.insert(with_out.end(), {"--out", (run / "o").string()});
    const ProcessResult r = Mpirun(ranks, with_out, cap.path());
    ASSERT_TRUE(r.exited) << r.Describe();
    EXPECT_EQ(r.exit_code, ref.exit_code) << r.Describe();
    EXPECT_EQ(UntimedRun(run / "o" / run_file), UntimedRun(plain / "o" / run_file)) << ranks << " ranks";
    for (const std::string& f : files) {
      EXPECT_EQ(ReadText(run / "o" / f), ReadText(plain / "o" / f)) << f << ", " << ranks << " ranks";
    }
  }
}

// The default search (IPOP-CMA-ES then the minimax stage): each generation's points are split
// over the ranks and their evaluations gathered bit for bit, so the search takes the plain
// run's path exactly.
TEST(MpiCli, TheDefaultSearchGivesThePlainRunsBytesOnTwoAndThreeRanks) {
  ExpectSameAcrossRanks({"tune", "problems/quad_450.yaml", "--budget", "100", "--threads", "1",
                         "--quiet", "--no-report"},
                        "tune.json", {"gains.yaml", "metrics.json", "journal.jsonl"});
}

// Robust tuning (rounds of tune and stress, a journal per round) and stress (NLopt stages,
// every rank following the same search) give the plain run's bytes too.
TEST(MpiCli, RobustTuningAndStressGiveThePlainRunsBytes) {
  ExpectSameAcrossRanks({"tune", kProblem, "--threads", "1", "--quiet", "--no-report"}, "tune.json",
                        {"gains.yaml", "metrics.json", "journal.jsonl", "journal_round1.jsonl"});
  ExpectSameAcrossRanks({"stress", kProblem, "--threads", "1", "--quiet", "--no-report"},
                        "stress.json", {"worst.yaml", "metrics.json", "journal.jsonl"});
  // Two threads: the plain run gives each of its 2 starts a thread, 2 ranks give each start
  // both (its scenarios on them), 3 ranks run the starts in series with each evaluation's
  // scenarios split; the journal's order then follows the threads, its records do not.
  ExpectSameAcrossRanks({"tune", kProblem, "--threads", "2", "--quiet", "--no-report"}, "tune.json",
                        {"gains.yaml", "metrics.json"});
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

// A failure on one rank only (MPMD: rank 1 is given a file that does not exist, as a node
// that cannot see it would be): every rank ends at once with exit 2, the failing rank says
// why, and rank 0 says which rank failed; nothing is written.
TEST(MpiCli, AFailureOnOneRankOnlyEndsEveryRankAndIsSaidByThatRank) {
  TempDir run, cap;
  ProcessResult r;
  const std::string out = (run / "o").string();
  r.command = "timeout 120 " + ShellQuote(QUADTUNE_TEST_MPIEXEC) + " --allow-run-as-root --oversubscribe -np 1 " +
              ShellQuote(QuadtuneBinary()) + " guarantee " + kProblem + " --threads 1 --out " + ShellQuote(out) +
              " : -np 1 " + ShellQuote(QuadtuneBinary()) + " guarantee no/such/problem.yaml --threads 1 --out " +
              ShellQuote(out);
  const fs::path o = cap.path() / "stdout.txt", e = cap.path() / "stderr.txt";
  const int status = std::system((r.command + " >" + ShellQuote(o.string()) + " 2>" + ShellQuote(e.string())).c_str());
  ASSERT_TRUE(WIFEXITED(status)) << r.command;
  const int code = WEXITSTATUS(status);
  r.err = ReadText(e);
  EXPECT_EQ(code, 2) << r.err;
  EXPECT_NE(r.err.find("quadtune (rank 1)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rank 1 of the MPI job"), std::string::npos) << r.err;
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

/// `quadtune ARGS --out DIR` at `ranks` ranks with rank 1 killed where it finishes its share of
/// the split work named `work` (cluster::FaultPoint): true when the job ended with a failure of
/// its own (no hang, `result` not written), false when it finished (writing `result`), which it
/// does only if no such share ever reached rank 1.
bool KilledAtItsShareOf(const char* work, int ranks, const std::vector<std::string>& args,
                        const std::string& result) {
  TempDir run, cap;
  std::vector<std::string> with_out = args;
  with_out.insert(with_out.end(), {"--out", (run / "o").string()});
  const ProcessResult r = Mpirun(ranks, with_out, cap.path(),
                                 std::string("QUADTUNE_FAULT_KILL_RANK=1 QUADTUNE_FAULT_AT=") + work);
  EXPECT_TRUE(r.exited) << r.Describe();
  EXPECT_NE(r.exit_code, 124) << "the job hung: " << r.Describe();
  if (r.exit_code <= 1) {
    EXPECT_TRUE(fs::exists(run / "o" / result)) << r.Describe();
    return false;
  }
  EXPECT_FALSE(fs::exists(run / "o" / result)) << r.Describe();
  // The planted kill, not some other failure: mpirun names the signal.
  EXPECT_NE((r.out + r.err).find("signal 9"), std::string::npos) << r.Describe();
  return true;
}

// What each kind of split reaches (the runs above check the bytes):
// - the scenarios of one evaluation, robust tuning's members among them: smoke_class's tuning
//   set is the problem's scenario and one member's, split at 2 ranks;
// - the starts: smoke_class's tuning has 2 starts, split over 2 ranks; at 3 ranks (more ranks
//   than starts) they run in series on every rank, so no start split reaches rank 1;
// - tune's sensitivity runs around the optimum, after the search;
// - a stress search's scenarios: each member of the smoke class has one scenario, so there is
//   nothing to split (a share of one evaluation never reaches rank 1).
TEST(MpiCli, EachKindOfIndependentWorkReachesTheOtherRanks) {
  const std::vector<std::string> tune = {"tune", kProblem, "--threads", "1", "--quiet", "--no-report"};
  EXPECT_TRUE(KilledAtItsShareOf("scenarios", 2, tune, "tune.json"));
  EXPECT_TRUE(KilledAtItsShareOf("starts", 2, tune, "tune.json"));
  EXPECT_FALSE(KilledAtItsShareOf("starts", 3, tune, "tune.json"));
  EXPECT_TRUE(KilledAtItsShareOf("sensitivity", 2, tune, "tune.json"));
  EXPECT_FALSE(KilledAtItsShareOf("scenarios", 2, {"stress", kProblem, "--threads", "1", "--quiet", "--no-report"},
                                  "stress.json"));
}

// verify (Theorem 1) under mpirun: the refutation runs (ha_park_2022 has two scenarios) and the
// set-sampled suprema's samples and local maximisations (hover_450_certified: 2000 samples)
// are split over the ranks, and the certificate is the plain run's, byte for byte.
TEST(MpiCli, VerifySplitsItsRunsAndSamplesAndGivesThePlainRunsBytes) {
  const std::vector<std::string> hover = {"verify", "problems/hover_450_certified.yaml", "--threads", "1", "--no-report"};
  const std::vector<std::string> paper = {"verify", "problems/ha_park_2022.yaml", "--threads", "1", "--no-report"};
  ExpectSameAcrossRanks(hover, "certificate.json", {"lyapunov.csv"});
  ExpectSameAcrossRanks(paper, "certificate.json", {"lyapunov.csv"});
  EXPECT_TRUE(KilledAtItsShareOf("samples", 2, hover, "certificate.json"));
  EXPECT_TRUE(KilledAtItsShareOf("region", 2, hover, "certificate.json"));
  EXPECT_TRUE(KilledAtItsShareOf("local", 2, hover, "certificate.json"));
  EXPECT_TRUE(KilledAtItsShareOf("runs", 2, paper, "certificate.json"));
}

/// Starts `command` (a shell command line) as a child, waits until `journal` holds more than
/// `lines` lines, and sends `signal` to it; returns once it has ended. False if it finished first.
/// With `kill_pattern` (an extended regular expression), the signal goes to every process
/// whose command line matches it.
bool InterruptOnceJournaled(const std::string& command, const fs::path& journal, int lines, int signal,
                            const std::string& kill_pattern = "") {
  const pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + command + " >/dev/null 2>&1").c_str(),
            static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(journal);
    int n = 0;
    for (std::string l; std::getline(in, l);) ++n;
    if (n > lines) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const std::string& pattern = kill_pattern;
  if (kill_pattern.empty()) {
    ::kill(pid, signal);
  } else {
    // Every process of the job at once (mpirun and its ranks): a signal to mpirun alone leaves
    // its ranks running on for seconds before they notice.
    (void)std::system(("pkill -" + std::to_string(signal) + " -f " + ShellQuote(pattern)).c_str());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  for (int i = 0; i < 200 && !kill_pattern.empty(); ++i) {  // until no rank is left (10 s at most)
    if (std::system(("pgrep -f " + ShellQuote(pattern) + " >/dev/null").c_str()) != 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

/// A regular expression for `text` that the command line of the shell running pkill or pgrep
/// (which holds the expression itself) does not match: "[/]tmp/...".
std::string OnlyOthers(const std::string& text) { return "[" + text.substr(0, 1) + "]" + text.substr(1); }

json UntimedTune(const fs::path& file) {
  json j = json::parse(ReadText(file));
  for (const char* k : {"wall_seconds", "cpu_seconds", "threads", "replayed_from_journal"}) j.erase(k);
  return j;
}

// The journal is the same file whether rank 0 of a job or a plain process wrote it: a tune
// started under mpirun and killed a third of the way in resumes without MPI to the
// uninterrupted result, and a plain run killed resumes under mpirun to it too; each resumed
// run replays part of the work and computes the rest.
TEST(MpiCli, ATuneResumesAcrossTheMpiAndThePlainRun) {
  // A search long enough (about 2 s) to be interrupted a third of the way in.
  const std::vector<std::string> base = {"tune", "problems/quad_450.yaml", "--budget", "100",
                                         "--quiet", "--no-report", "--threads", "1"};
  TempDir ref, a, b, cap;
  std::vector<std::string> args = base;
  args.insert(args.end(), {"--out", (ref / "o").string()});
  ASSERT_EQ(RunQuadtune(args, cap.path()).exit_code, 0);
  const json reference = UntimedTune(ref / "o" / "tune.json");
  const int total = reference["evaluations"].get<int>();
  std::string tail;
  for (const auto& s : base) tail += " " + ShellQuote(s);
  const std::string mpirun = ShellQuote(QUADTUNE_TEST_MPIEXEC) +
                             " --allow-run-as-root --oversubscribe -np 2 " + ShellQuote(QuadtuneBinary());
  // The whole job killed (a node lost, a job cancelled with SIGKILL): its ranks and mpirun.
  ASSERT_TRUE(InterruptOnceJournaled(mpirun + tail + " --out " + ShellQuote((a / "o").string()),
                                     a / "o" / "journal.jsonl", total / 3, SIGKILL,
                                     OnlyOthers((a / "o").string())))
      << "the MPI run finished before it was killed";
  auto resumed_computes = [&](const fs::path& file) {  // the resumed run did part of the work
    const json j = json::parse(ReadText(file));
    const int replayed = j["replayed_from_journal"].get<int>();
    EXPECT_GT(replayed, 0) << file;
    EXPECT_LT(replayed, total) << file << ": the first run was not interrupted";
  };
  args = base;
  args.insert(args.end(), {"--resume", "--out", (a / "o").string()});
  ASSERT_EQ(RunQuadtune(args, cap.path()).exit_code, 0);
  EXPECT_EQ(UntimedTune(a / "o" / "tune.json"), reference);
  resumed_computes(a / "o" / "tune.json");
  ASSERT_TRUE(InterruptOnceJournaled(ShellQuote(QuadtuneBinary()) + tail + " --out " +
                                         ShellQuote((b / "o").string()),
                                     b / "o" / "journal.jsonl", total / 3, SIGKILL))
      << "the plain run finished before it was killed";
  args = base;
  args.insert(args.end(), {"--resume", "--out", (b / "o").string()});
  const ProcessResult r = Mpirun(2, args, cap.path());
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_EQ(UntimedTune(b / "o" / "tune.json"), reference);
  resumed_computes(b / "o" / "tune.json");
}

// A SIGINT to every rank (as srun passes a Ctrl-C on) reaches them at different moments; the
// ranks stop at the evaluation they agree on, rank 0 writes the interrupted run (exit 130),
// and --resume ends at the uninterrupted result.
TEST(MpiCli, AnInterruptStopsEveryRankAtTheSameEvaluation) {
  const std::vector<std::string> base = {"tune", "problems/quad_450.yaml", "--budget", "100",
                                         "--quiet", "--no-report", "--threads", "1"};
  TempDir ref, a, cap;
  std::vector<std::string> args = base;
  args.insert(args.end(), {"--out", (ref / "o").string()});
  ASSERT_EQ(RunQuadtune(args, cap.path()).exit_code, 0);
  const json reference = UntimedTune(ref / "o" / "tune.json");
  const int total = reference["evaluations"].get<int>();
  std::string tail;
  for (const auto& s : base) tail += " " + ShellQuote(s);
  const std::string out = (a / "o").string();
  // The ranks' command lines start with the binary; mpirun's does not.
  const std::string ranks_only = "^" + OnlyOthers(QuadtuneBinary()) + " tune .*" + out;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = "exec " + ShellQuote(QUADTUNE_TEST_MPIEXEC) +
                            " --allow-run-as-root --oversubscribe -np 2 " + ShellQuote(QuadtuneBinary()) +
                            tail + " --out " + ShellQuote(out) + " >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(a / "o" / "journal.jsonl");
    int n = 0;
    for (std::string l; std::getline(in, l);) ++n;
    if (n > total / 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  (void)std::system(("pkill -INT -f " + ShellQuote(ranks_only)).c_str());
  int status = 0;
  ::waitpid(pid, &status, 0);  // a hang here (ranks waiting for each other) fails by timeout
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const json stopped = json::parse(ReadText(a / "o" / "tune.json"));
  EXPECT_TRUE(stopped["interrupted"].get<bool>());
  EXPECT_LT(stopped["evaluations"].get<int>(), total);
  args = base;
  args.insert(args.end(), {"--resume", "--out", out});
  const ProcessResult r = Mpirun(2, args, cap.path());
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_EQ(UntimedTune(a / "o" / "tune.json"), reference);
}

// Split starts (as many starts as ranks): rank 0 journals its own start as it goes and the
// other rank's after the gather. A job killed midway keeps rank 0's records only, and a
// resumed plain run replays those and computes the rest; a SIGINT to the ranks stops each at
// its own point, rank 0 writes the interrupted run (exit 130), and a resume under mpirun ends
// at the uninterrupted result too.
TEST(MpiCli, ASplitStartsTuneResumesAfterAKillAndAnInterrupt) {
  TempDir data, ref, a, b, cap;
  // quad_450 with two starts (the starts then split over 2 ranks), 50 evaluations each.
  std::string yaml = ReadText("problems/quad_450.yaml");
  const std::string one = "\n  starts: 1\n";
  const std::size_t at = yaml.find(one);
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, one.size(), "\n  starts: 2\n");
  const fs::path problem = data / "two_starts.yaml";
  { std::ofstream(problem) << yaml; }
  const std::vector<std::string> base = {"tune", problem.string(), "--budget", "100",
                                         "--quiet", "--no-report", "--threads", "1"};
  std::vector<std::string> args = base;
  args.insert(args.end(), {"--out", (ref / "o").string()});
  ASSERT_EQ(RunQuadtune(args, cap.path()).exit_code, 0);
  const json reference = UntimedTune(ref / "o" / "tune.json");
  const int total = reference["evaluations"].get<int>();
  std::string tail;
  for (const auto& s : base) tail += " " + ShellQuote(s);
  const std::string mpirun = ShellQuote(QUADTUNE_TEST_MPIEXEC) +
                             " --allow-run-as-root --oversubscribe -np 2 " + ShellQuote(QuadtuneBinary());
  auto resumed_computes = [&](const fs::path& file) {
    const json j = json::parse(ReadText(file));
    const int replayed = j["replayed_from_journal"].get<int>();
    EXPECT_GT(replayed, 0) << file;
    EXPECT_LT(replayed, total) << file << ": the first run was not interrupted";
  };
  // Killed while rank 0 is inside its start (its journal a quarter of the whole).
  ASSERT_TRUE(InterruptOnceJournaled(mpirun + tail + " --out " + ShellQuote((a / "o").string()),
                                     a / "o" / "journal.jsonl", total / 4, SIGKILL,
                                     OnlyOthers((a / "o").string())))
      << "the MPI run finished before it was killed";
  args = base;
  args.insert(args.end(), {"--resume", "--out", (a / "o").string()});
  ASSERT_EQ(RunQuadtune(args, cap.path()).exit_code, 0);
  EXPECT_EQ(UntimedTune(a / "o" / "tune.json"), reference);
  resumed_computes(a / "o" / "tune.json");
  // SIGINT to the ranks only (their command lines start with the binary; mpirun's does not).
  const std::string out = (b / "o").string();
  ASSERT_TRUE(InterruptOnceJournaled(mpirun + tail + " --out " + ShellQuote(out), b / "o" / "journal.jsonl",
                                     total / 4, SIGINT, "^" + OnlyOthers(QuadtuneBinary()) + " tune .*" + out))
      << "the MPI run finished before it was interrupted";
  const json stopped = json::parse(ReadText(b / "o" / "tune.json"));
  EXPECT_TRUE(stopped["interrupted"].get<bool>());
  EXPECT_LT(stopped["evaluations"].get<int>(), total);
  args = base;
  args.insert(args.end(), {"--resume", "--out", out});
  const ProcessResult r = Mpirun(2, args, cap.path());
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_EQ(UntimedTune(b / "o" / "tune.json"), reference);
  resumed_computes(b / "o" / "tune.json");
}

}  // namespace
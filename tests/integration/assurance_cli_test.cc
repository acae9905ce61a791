// quadtune stress, quadtune guarantee and tuning.robust end to end on
// tests/data/assure/smoke_class.yaml (problems/smoke.yaml with an uncertainty class): the same
// bytes for 1 and 2 threads, a killed stress run resumed to the uninterrupted result, the worst
// member replayed bit for bit by simulate, the guarantee's N, verdict and exit code consistent,
// and the robust rounds chained (round r + 1 starts from round r's stress result, which a
// standalone stress run of the same gains reproduces).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "assure/uncertainty.h"
#include "integration/quadtune_process.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using quadtune::testing::ReadText;
using quadtune::testing::RunQuadtune;
using quadtune::testing::TempDir;

const char* const kProblem = "tests/data/assure/smoke_class.yaml";

json Load(const fs::path& p) { return json::parse(ReadText(p)); }

/// A run file without what measures time or the machine.
json Untimed(json j) {
  j.erase("wall_seconds");
  j.erase("threads");
  return j;
}

/// `quadtune ARGS` (split at blanks; no argument here holds one), output captured apart from
/// the directories a test inspects.
quadtune::testing::ProcessResult Quadtune(const std::string& args) {
  static const fs::path capture = [] {
    const fs::path d = fs::temp_directory_path() / ("quadtune_capture_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  std::vector<std::string> argv;
  std::istringstream in(args);
  for (std::string a; in >> a;) argv.push_back(a);
  return RunQuadtune(argv, capture);
}

int ExitCodeOf(const std::string& args) {
  const auto r = Quadtune(args);
  EXPECT_TRUE(r.exited) << r.Describe();
  return r.exit_code;
}

TEST(StressCli, SameBytesForOneAndTwoThreads) {
  TempDir a, b;
  const int ra = ExitCodeOf(std::string("stress ") + kProblem + " --quiet --no-report --threads 1 --out " + (a / "o").string());
  const int rb = ExitCodeOf(std::string("stress ") + kProblem + " --quiet --no-report --threads 2 --out " + (b / "o").string());
  ASSERT_EQ(ra, rb);
  ASSERT_TRUE(ra == 0 || ra == 1) << ra;
  EXPECT_EQ(Untimed(Load(a / "o" / "stress.json")), Untimed(Load(b / "o" / "stress.json")));
  EXPECT_EQ(ReadText(a / "o" / "worst.yaml"), ReadText(b / "o" / "worst.yaml"));
  EXPECT_EQ(ReadText(a / "o" / "metrics.json"), ReadText(b / "o" / "metrics.json"));
  // Exit code 1 exactly when the worst member violates a requirement.
  const json s = Load(a / "o" / "stress.json");
  EXPECT_EQ(ra == 1, s["violated"].get<bool>());
  EXPECT_EQ(s["violated"].get<bool>(), s["worst"]["outcome"]["margin"].get<double>() <= 0.0);
}

TEST(StressCli, WorstMemberReplaysBitForBitWithSimulate) {
  TempDir d;
  ExitCodeOf(std::string("stress ") + kProblem + " --quiet --no-report --out " + (d / "s").string());
  ASSERT_TRUE(fs::exists(d / "s" / "worst.yaml"));
  ASSERT_EQ(ExitCodeOf("simulate " + (d / "s" / "worst.yaml").string() + " --no-report --out " +
                (d / "r").string()),
            0);
  EXPECT_EQ(ReadText(d / "s" / "metrics.json"), ReadText(d / "r" / "metrics.json"));
  EXPECT_EQ(ReadText(d / "s" / "trace.csv"), ReadText(d / "r" / "trace.csv"));
  // And the stress record of that member is the replayed run's.
  const json s = Load(d / "s" / "stress.json"), m = Load(d / "r" / "metrics.json");
  EXPECT_EQ(s["worst"]["outcome"]["runs"][0]["rmse_steady"].get<double>(),
            m["scenarios"][0]["rmse_steady"].get<double>());
}

TEST(StressCli, KilledRunResumesToTheUninterruptedResult) {
  TempDir ref, cut;
  // A larger budget than the file's, so that the run lasts long enough to be killed.
  const std::string args = std::string(" ") + kProblem + " --quiet --no-report --budget 400 --out ";
  ExitCodeOf("stress" + args + (ref / "o").string());
  const json reference = Untimed(Load(ref / "o" / "stress.json"));
  const int total = reference["evaluations"].get<int>();
  const fs::path out = cut / "o";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string bin = quadtune::testing::QuadtuneBinary(), o = out.string();
    ::execl(bin.c_str(), bin.c_str(), "stress", kProblem, "--quiet", "--no-report", "--budget",
            "400", "--out", o.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(out / "journal.jsonl");
    std::string l;
    int lines = 0;
    while (std::getline(in, l)) ++lines;
    if (lines > total / 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  EXPECT_FALSE(fs::exists(out / "stress.json"));  // nothing half-written
  ExitCodeOf("stress" + args + out.string() + " --resume");
  json resumed = Untimed(Load(out / "stress.json"));
  EXPECT_GT(resumed["replayed_from_journal"].get<int>(), 0);
  resumed.erase("replayed_from_journal");
  json expected = reference;
  expected.erase("replayed_from_journal");
  EXPECT_EQ(resumed, expected);
}

TEST(StressCli, BadRequestsExit2AndWriteNothing) {
  TempDir d;
  const auto no_class = Quadtune("stress problems/smoke.yaml --out " + (d / "o").string());
  EXPECT_EQ(no_class.exit_code, 2) << no_class.Describe();
  EXPECT_NE(no_class.err.find("uncertainty: missing section"), std::string::npos) << no_class.err;
  const auto budget = Quadtune(std::string("stress ") + kProblem + " --budget 2 --out " + (d / "o").string());
  EXPECT_EQ(budget.exit_code, 2) << budget.Describe();
  EXPECT_NE(budget.err.find("--budget"), std::string::npos) << budget.err;
  const auto seed = Quadtune(std::string("stress ") + kProblem + " --seed -5 --out " + (d / "o").string());
  EXPECT_EQ(seed.exit_code, 2) << seed.Describe();
  const auto eps = Quadtune(std::string("guarantee ") + kProblem + " --epsilon 0 --out " + (d / "o").string());
  EXPECT_EQ(eps.exit_code, 2) << eps.Describe();
  EXPECT_NE(eps.err.find("--epsilon"), std::string::npos) << eps.err;
  EXPECT_TRUE(d.Entries().empty()) << "a refused request left files behind";
}

// Issue 16's class "silently wrong": numbers from the command line are read at full width and
// range-checked; nothing is truncated, wrapped, clamped or ignored, and nothing is written.
TEST(CommandLineNumbers, AreRangeCheckedNotTruncatedOrIgnored) {
  TempDir d;
  const std::string out = " --out " + (d / "o").string();
  const struct {
    std::string args, says;
  } cases[] = {
      {"tune problems/smoke.yaml --threads 100000", "--threads: expected an integer in [0, 256]"},
      {"tune problems/smoke.yaml --threads -1", "--threads"},
      {"tune problems/smoke.yaml --seed -5", "--seed: expected an integer in [0, 18446744073709551615], got '-5'"},
      {"tune problems/smoke.yaml --seed 18446744073709551616", "got '18446744073709551616'"},
      {"tune problems/smoke.yaml --seed 1.5", "--seed"},
      {"tune problems/smoke.yaml --budget 10000000000", "--budget: expected a number of evaluations in [1, 1000000000]"},
      {"tune problems/smoke.yaml --budget -3", "--budget"},
      {std::string("stress ") + kProblem + " --threads 300", "--threads"},
      {std::string("stress ") + kProblem + " --seed -1", "--seed"},
      {std::string("guarantee ") + kProblem + " --seed x", "--seed"},
      {std::string("guarantee ") + kProblem + " --violations 100000", "--violations"},
      {"verify problems/smoke.yaml --threads 0", "--threads: expected an integer in [1, 256]"},
      {"reproduce --threads 100000", "--threads"},
  };
  for (const auto& c : cases) {
    const auto r = Quadtune(c.args + out);
    EXPECT_EQ(r.exit_code, 2) << r.Describe();
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_TRUE(d.Entries().empty()) << "a refused request left files behind";
}

// Issue 16's class "crashes": tune with --gains of another controller than the one the tuning
// section tunes was an abort on an internal check (exit 134); now a clear input error.
TEST(CommandLineNumbers, GainsOfAnotherControllerAreAnInputErrorNotACrash) {
  TempDir d;
  const auto r = Quadtune("tune problems/smoke.yaml --gains tests/data/assure/rb_smc_gains.yaml --out " +
                          (d / "o").string());
  EXPECT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_NE(r.err.find("tuning.gains.K1: no gain 'K1' in controller 'rb_smc'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("from --gains tests/data/assure/rb_smc_gains.yaml"), std::string::npos) << r.err;
  EXPECT_TRUE(d.Entries().empty());
}

// Issue 16's exit codes: simulate returns 1 when a scenario stopped early (here the tilt limit
// of 1 degree stops the paper's trajectory at once), and still writes its files.
TEST(CommandLineNumbers, SimulateExits1WhenAScenarioStopsEarly) {
  TempDir d;
  std::string text = ReadText("problems/smoke.yaml");
  const std::string from = "tilt_limit_deg: 85";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "tilt_limit_deg: 1");
  quadtune::testing::WriteText(d / "tilt.yaml", text);
  const auto r = Quadtune("simulate " + (d / "tilt.yaml").string() + " --no-report --out " + (d / "o").string());
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
  EXPECT_NE(r.err.find("stopped early"), std::string::npos) << r.err;
  const json m = Load(d / "o" / "metrics.json");
  EXPECT_EQ(m["scenarios"][0]["status"].get<std::string>(), "tilt_limit");
  // And a run that completes exits 0.
  EXPECT_EQ(ExitCodeOf("simulate problems/smoke.yaml --no-report --out " + (d / "ok").string()), 0);
}

TEST(GuaranteeCli, NVerdictAndExitCodeAgreeAndThreadsDoNotMatter) {
  TempDir a, b;
  const int ra = ExitCodeOf(std::string("guarantee ") + kProblem + " --no-report --threads 1 --out " + (a / "o").string());
  const int rb = ExitCodeOf(std::string("guarantee ") + kProblem + " --no-report --threads 2 --out " + (b / "o").string());
  EXPECT_EQ(ra, rb);
  const json g = Load(a / "o" / "guarantee.json");
  EXPECT_EQ(Untimed(g), Untimed(Load(b / "o" / "guarantee.json")));
  EXPECT_EQ(ReadText(a / "o" / "worst.yaml"), ReadText(b / "o" / "worst.yaml"));
  const double eps = g["epsilon"].get<double>(), beta = g["beta"].get<double>();
  const int k = g["violations_allowed"].get<int>();
  EXPECT_EQ(g["n"].get<long long>(), quadtune::assure::ScenarioSampleSize(eps, beta, k));
  EXPECT_EQ(g["members"].size(), g["n"].get<std::size_t>());
  std::size_t violating = 0;
  for (const auto& m : g["members"]) violating += m["margin"].get<double>() <= 0.0;
  EXPECT_EQ(violating, g["violating"].size());
  EXPECT_EQ(g["holds"].get<bool>(), violating <= static_cast<std::size_t>(k));
  EXPECT_EQ(ra, g["holds"].get<bool>() ? 0 : 1);
  // Every violation is written out as a problem that loads.
  for (const auto& i : g["violating"]) {
    if (i.get<int>() >= 20) continue;
    EXPECT_TRUE(fs::exists(a / "o" / ("violation_member_" + std::to_string(i.get<int>()) + ".yaml")));
  }
}

TEST(RobustTuneCli, RoundsChainAndMatchStandaloneStress) {
  TempDir d;
  const int rc = ExitCodeOf(std::string("tune ") + kProblem + " --quiet --no-report --out " + (d / "t").string());
  ASSERT_TRUE(rc == 0 || rc == 1) << rc;
  const json t = Load(d / "t" / "tune.json");
  ASSERT_TRUE(t.contains("robust"));
  const json& rounds = t["robust"]["rounds"];
  ASSERT_GE(rounds.size(), 1u);
  for (std::size_t r = 1; r < rounds.size(); ++r) {
    // A round starts where the previous stress left it, and only after a violation.
    EXPECT_TRUE(rounds[r - 1]["violated_after"].get<bool>());
    EXPECT_EQ(rounds[r]["worst_margin_before"].get<double>(),
              rounds[r - 1]["worst_margin_after"].get<double>());
    EXPECT_EQ(rounds[r]["members"].get<int>(), rounds[r - 1]["members"].get<int>() + 1);
  }
  // The last round's worst margin is what `quadtune stress` says of the tuned gains at the
  // same budget and seed.
  ExitCodeOf(std::string("stress ") + kProblem + " --gains " + (d / "t" / "gains.yaml").string() +
      " --budget 30 --quiet --no-report --out " + (d / "s").string());
  const json s = Load(d / "s" / "stress.json");
  EXPECT_EQ(rounds.back()["worst_margin_after"].get<double>(),
            s["worst"]["outcome"]["margin"].get<double>());
  EXPECT_EQ(t["robust"]["stopped_clean"].get<bool>(), !s["violated"].get<bool>());
}

// A robust run resumed after it was stopped before a later round began (its journal missing)
// redoes that round and ends as the uninterrupted run; resuming a finished run replays it all.
TEST(RobustTuneCli, ResumeWithoutALaterRoundsJournalEndsAsTheUninterruptedRun) {
  TempDir d;
  const std::string args = std::string("tune ") + kProblem + " --quiet --no-report --out " + (d / "t").string();
  ExitCodeOf(args);
  const json reference = Untimed(Load(d / "t" / "tune.json"));
  ASSERT_GE(reference["robust"]["rounds"].size(), 2u) << "the test needs a second round";
  ASSERT_TRUE(fs::exists(d / "t" / "journal_round1.jsonl"));
  fs::remove(d / "t" / "journal_round1.jsonl");
  ExitCodeOf(args + " --resume");
  json resumed = Untimed(Load(d / "t" / "tune.json"));
  EXPECT_GT(resumed["replayed_from_journal"].get<int>(), 0);
  resumed.erase("replayed_from_journal");
  json expected = reference;
  expected.erase("replayed_from_journal");
  EXPECT_EQ(resumed, expected);
}

}  // namespace

// The quadtune command line end to end: the binary (QUADTUNE_BIN) is run as a child process
// and its exit code, stdout, stderr and output files are checked.
//
// The numbers of the full paper run come from an independent implementation of
// the controller as src/control/dob_dsc_controller.h states it (RK4 at 1 ms, the unstated
// choices of problems/ha_park_2022.yaml; issue 2, "How you know it is right"), so they are a legitimate
// oracle for the whole chain problem file -> loader -> closed loop -> metrics -> metrics.json.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "integration/quadtune_process.h"
#include "problem/problem.h"
#include "sim/trace.h"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ProcessResult;
using testing::ReadText;
using testing::RunQuadtune;
using testing::SourceDir;
using testing::TempDir;
using testing::WriteText;

fs::path PaperFile() { return SourceDir() / "problems" / "ha_park_2022.yaml"; }

bool Contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

/// The paper problem shortened to `duration` s with the window from `t_ss`, written to `path`.
problem::Problem WriteShortPaperProblem(const fs::path& path, double duration, double t_ss) {
  problem::Problem p = problem::LoadProblemFile(PaperFile().string());
  p.simulation.duration = duration;
  p.metrics.t_ss = t_ss;
  WriteText(path, problem::SaveProblemString(p));
  return problem::LoadProblemFile(path.string());
}

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in);
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<std::string> problems;  ///< Cells that are not finite numbers, ragged rows.
};

Csv ReadCsv(const fs::path& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    return cells;
  };
  if (!std::getline(in, line)) return csv;
  csv.header = split(line);
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != csv.header.size()) {
      csv.problems.push_back("line " + std::to_string(number) + " has " +
                             std::to_string(cells.size()) + " cells");
    }
    std::vector<double> row;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      char* end = nullptr;
      const double v = std::strtod(cells[i].c_str(), &end);
      if (cells[i].empty() || *end != '\0' || !std::isfinite(v)) {
        csv.problems.push_back("line " + std::to_string(number) + " column " +
                               (i < csv.header.size() ? csv.header[i] : std::to_string(i)) +
                               ": '" + cells[i] + "'");
      }
      row.push_back(v);
    }
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

// ------------------------------------------------------------------------------------------------
// Help, version, usage errors.

TEST(CliUsage, HelpExits0AndListsTheSubcommands) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir cap;
  for (const char* flag : {"--help", "-h"}) {
    const ProcessResult r = RunQuadtune({flag}, cap.path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
    for (const char* s : {"simulate", "check", "--version", "--help", "Exit codes"}) {
      EXPECT_TRUE(Contains(r.out, s)) << "no '" << s << "' in\n" << r.out;
    }
    EXPECT_TRUE(r.err.empty()) << r.err;
  }
}

TEST(CliUsage, TopLevelHelpMentionsTheSimulateOptions) {
  // Issue 2, item 9: "quadtune --help and quadtune simulate --help explain everything".
  QUADTUNE_REQUIRE_BINARY();
  TempDir cap;
  const ProcessResult r = RunQuadtune({"--help"}, cap.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
  for (const char* s : {"--gains", "--out", "--scenario", "quadtune simulate PROBLEM",
                        "quadtune check-certificate FILE", "quadtune report RUN_DIR", "--help-all"}) {
    EXPECT_TRUE(Contains(r.out, s)) << "no '" << s << "' in\n" << r.out;
  }
  // --help-all prints every subcommand's own help too.
  const ProcessResult all = RunQuadtune({"--help-all"}, cap.path());
  ASSERT_TRUE(all.exited && all.exit_code == 0) << all.Describe();
  for (const char* s : {"--gains", "--scenario", "--resume", "--evidence", "metrics.json"}) {
    EXPECT_TRUE(Contains(all.out, s)) << "no '" << s << "' in\n" << all.out;
  }
  EXPECT_TRUE(all.err.empty()) << all.err;
}

TEST(CliUsage, SimulateHelpExits0AndExplainsEveryOption) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir cap;
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"simulate", "--help"}, {"simulate", "-h"}, {"--help", "simulate"}}) {
    const ProcessResult r = RunQuadtune(args, cap.path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
    for (const char* s : {"PROBLEM", "--gains", "--out", "--scenario", "metrics.json", "trace.csv",
                          "problem.yaml"}) {
      EXPECT_TRUE(Contains(r.out, s)) << "no '" << s << "' in\n" << r.Describe();
    }
  }
}

TEST(CliCheck, CheckHelpExits0AndExplainsEveryOption) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir cap;
  const ProcessResult r = RunQuadtune({"check", "--help"}, cap.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
  for (const char* s : {"PROBLEM", "--gains"}) EXPECT_TRUE(Contains(r.out, s)) << r.out;
}

TEST(CliUsage, VersionPrintsTheProjectVersion) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir cap;
  const ProcessResult r = RunQuadtune({"--version"}, cap.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
  EXPECT_EQ(r.out, "quadtune " QUADTUNE_EXPECTED_VERSION "\n");
}

/// A usage error: exit 2, a message on stderr containing `want`, nothing on stdout, no files.
void ExpectUsageError(const std::vector<std::string>& args, const std::vector<std::string>& want) {
  TempDir work, cap;
  std::vector<std::string> full = args;
  for (auto& a : full) {
    if (a == "OUT") a = (work / "out").string();
  }
  const ProcessResult r = RunQuadtune(full, cap.path());
  SCOPED_TRACE(r.Describe());
  ASSERT_TRUE(r.exited);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(r.err.empty());
  for (const auto& w : want) EXPECT_TRUE(Contains(r.err, w)) << "stderr lacks '" << w << "'";
  EXPECT_FALSE(Contains(r.out, "wrote"));
  EXPECT_TRUE(work.Entries().empty()) << "files left behind";
}

TEST(CliUsage, NoSubcommandExits2) {
  QUADTUNE_REQUIRE_BINARY();
  ExpectUsageError({}, {"quadtune --help"});
}

TEST(CliUsage, UnknownSubcommandExits2) {
  QUADTUNE_REQUIRE_BINARY();
  ExpectUsageError({"frobnicate", "problems/ha_park_2022.yaml"}, {"quadtune --help"});
  TempDir cap;
  const ProcessResult r = RunQuadtune({"frobnicate", "problems/ha_park_2022.yaml"}, cap.path());
  EXPECT_TRUE(Contains(r.err, "unknown command 'frobnicate'")) << r.Describe();
  EXPECT_TRUE(Contains(r.err, "simulate, verify, check-certificate, certify-map, check, init, pareto, tune, stress, guarantee, evaluate, report, reproduce"))
      << r.Describe();
  // After a top-level flag too.
  ExpectUsageError({"--version", "frobnicate"}, {"'frobnicate'", "quadtune --help"});
}

TEST(CliUsage, SimulateWithoutProblemExits2) {
  QUADTUNE_REQUIRE_BINARY();
  ExpectUsageError({"simulate", "--out", "OUT"}, {"PROBLEM", "required"});
}

TEST(CliUsage, OptionWithoutItsValueExits2) {
  QUADTUNE_REQUIRE_BINARY();
  ExpectUsageError({"simulate", PaperFile().string(), "--out"}, {"--out"});
  ExpectUsageError({"simulate", PaperFile().string(), "--out", "OUT", "--gains"}, {"--gains"});
}

TEST(CliUsage, UnknownOptionExits2) {
  QUADTUNE_REQUIRE_BINARY();
  ExpectUsageError({"simulate", PaperFile().string(), "--out", "OUT", "--frobnicate"},
                   {"--frobnicate"});
}

TEST(CliUsage, NonexistentProblemFileExits2) {
  QUADTUNE_REQUIRE_BINARY();
  ExpectUsageError({"simulate", "problems/no_such_problem.yaml", "--out", "OUT"},
                   {"problems/no_such_problem.yaml"});
  ExpectUsageError({"check", "problems/no_such_problem.yaml"}, {"problems/no_such_problem.yaml"});
}

TEST(CliUsage, NonexistentGainsFileExits2) {
  QUADTUNE_REQUIRE_BINARY();
  ExpectUsageError({"simulate", PaperFile().string(), "--gains", "no_such_gains.yaml", "--out", "OUT"},
                   {"no_such_gains.yaml"});
}

TEST(CliUsage, UnknownScenarioExits2AndListsTheValidOnes) {
  QUADTUNE_REQUIRE_BINARY();
  ExpectUsageError({"simulate", PaperFile().string(), "--scenario", "windy", "--out", "OUT"},
                   {"--scenario", "'windy'", "nominal, noise"});
}

TEST(CliUsage, OutputPathThatIsAFileExits2AndLeavesTheFileAlone) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  const fs::path file = work / "taken";
  WriteText(file, "precious\n");
  const ProcessResult r =
      RunQuadtune({"simulate", PaperFile().string(), "--scenario", "nominal", "--out", file.string()},
                  cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(Contains(r.err, file.string())) << r.Describe();
  EXPECT_TRUE(Contains(r.err, "not a directory")) << r.Describe();
  EXPECT_EQ(ReadText(file), "precious\n");
  EXPECT_EQ(work.Entries(), std::vector<std::string>{"taken"});
}

TEST(CliUsage, OutputDirectoryThatCannotBeCreatedExits2) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  WriteText(work / "file", "x\n");
  const fs::path out = work / "file" / "out";  // a directory below a regular file
  const ProcessResult r =
      RunQuadtune({"simulate", PaperFile().string(), "--scenario", "nominal", "--out", out.string()},
                  cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(Contains(r.err, "cannot create the output directory")) << r.Describe();
  EXPECT_EQ(work.Entries(), std::vector<std::string>{"file"});
}

TEST(CliUsage, OutputThatCannotBeMovedIntoPlaceLeavesNoNewFile) {
  // Issue 7, item 3: nothing half-written. Here the last rename of the commit fails (a directory
  // is in the way of metrics.json): the command must fail without leaving a new trace.csv.
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  const fs::path out = work / "out";
  fs::create_directories(out / "metrics.json");
  // --force: past the refusal of an earlier run's files, to the rename that fails.
  const ProcessResult r = RunQuadtune(
      {"simulate", PaperFile().string(), "--scenario", "nominal", "--force", "--out", out.string()},
      cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(Contains(r.err, "metrics.json")) << r.Describe();
  std::vector<std::string> left = work.Entries();
  std::sort(left.begin(), left.end());
  const std::vector<std::string> want = {"out", "out/metrics.json"};
  EXPECT_EQ(left, want);
}

TEST(CliUsage, OutputThatCannotBeMovedIntoPlaceRestoresTheFilesItReplaced) {
  // As above, over the files of an earlier run: trace.csv is renamed into place before the
  // rename of metrics.json fails, and must come back as it was (no backup left behind).
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  const fs::path out = work / "out";
  fs::create_directories(out / "metrics.json");
  WriteText(out / "trace.csv", "old trace\n");
  WriteText(out / "problem.yaml", "old problem\n");
  const ProcessResult r = RunQuadtune(
      {"simulate", PaperFile().string(), "--scenario", "nominal", "--force", "--out", out.string()},
      cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(Contains(r.err, "metrics.json")) << r.Describe();
  EXPECT_EQ(ReadText(out / "trace.csv"), "old trace\n");
  EXPECT_EQ(ReadText(out / "problem.yaml"), "old problem\n");
  std::vector<std::string> left = work.Entries();
  std::sort(left.begin(), left.end());
  const std::vector<std::string> want = {"out", "out/metrics.json", "out/problem.yaml",
                                         "out/trace.csv"};
  EXPECT_EQ(left, want);
}

TEST(CliUsage, BadProblemLeavesAnExistingOutputDirectoryUntouched) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  const fs::path out = work / "out";
  fs::create_directories(out);
  WriteText(out / "metrics.json", "{\"old\": true}\n");
  std::string text = ReadText(PaperFile());
  text.replace(text.find("  mass: 4.34"), 12, "  mass: -1");
  WriteText(work / "bad.yaml", text);
  const ProcessResult r =
      RunQuadtune({"simulate", (work / "bad.yaml").string(), "--out", out.string()}, cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(Contains(r.err, "airframe.mass")) << r.Describe();
  EXPECT_EQ(ReadText(out / "metrics.json"), "{\"old\": true}\n");
  EXPECT_EQ(work.Entries({"bad.yaml"}), (std::vector<std::string>{"out", "out/metrics.json"}));
}

// A directory another run is writing is refused, naming the holder; the lock dies with its
// holder (here the test process holds it, then lets go) and leaves no file behind.
TEST(CliUsage, AnOutputDirectoryInUseIsRefusedAndFreedWhenItsHolderEnds) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  const fs::path out = work / "out";
  fs::create_directories(out);
  const int fd = ::open((out / ".quadtune.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const std::string who = "pid 12345: quadtune tune";
  ASSERT_EQ(::write(fd, who.data(), who.size()), static_cast<ssize_t>(who.size()));
  const std::vector<std::string> args = {"simulate", PaperFile().string(), "--scenario", "nominal",
                                         "--no-report", "--out", out.string()};
  const ProcessResult busy = RunQuadtune(args, cap.path());
  ASSERT_TRUE(busy.exited) << busy.Describe();
  EXPECT_EQ(busy.exit_code, 2) << busy.Describe();
  EXPECT_TRUE(Contains(busy.err, "another quadtune run")) << busy.err;
  EXPECT_TRUE(Contains(busy.err, who)) << busy.err;
  EXPECT_FALSE(fs::exists(out / "metrics.json"));
  ::close(fd);  // the holder ends
  const ProcessResult ok = RunQuadtune(args, cap.path());
  ASSERT_TRUE(ok.exited) << ok.Describe();
  EXPECT_EQ(ok.exit_code, 0) << ok.Describe();
  EXPECT_FALSE(fs::exists(out / ".quadtune.lock")) << "the lock file is removed with the lock";
}

// `--out` where the input lives: an input is never overwritten (refused before the run).
TEST(CliUsage, AnInputInsideTheOutputDirectoryIsNeverOverwritten) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  const fs::path dir = work / "run";
  fs::create_directories(dir);
  const std::string original = ReadText(PaperFile());
  WriteText(dir / "problem.yaml", original);
  const ProcessResult r = RunQuadtune({"simulate", (dir / "problem.yaml").string(), "--scenario",
                                       "nominal", "--force", "--out", dir.string()},
                                      cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(Contains(r.err, "would overwrite the input")) << r.err;
  EXPECT_EQ(ReadText(dir / "problem.yaml"), original);
  EXPECT_EQ(work.Entries(), (std::vector<std::string>{"run", "run/problem.yaml"}));
}

// A link planted at an output name is replaced, never followed: its target is untouched.
TEST(CliUsage, APlantedLinkAtAnOutputNameIsReplacedNotFollowed) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  const fs::path out = work / "out", target = work / "precious.txt";
  fs::create_directories(out);
  WriteText(target, "keep me\n");
  fs::create_symlink(target, out / "metrics.json");
  const ProcessResult r = RunQuadtune(
      {"simulate", PaperFile().string(), "--scenario", "nominal", "--no-report", "--force", "--out",
       out.string()},
      cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_EQ(ReadText(target), "keep me\n");
  EXPECT_FALSE(fs::is_symlink(out / "metrics.json"));
}

// `report` on a directory that holds no run is bad input, and writes nothing there.
TEST(CliUsage, ReportOnADirectoryWithoutARunExits2) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  const ProcessResult r = RunQuadtune({"report", work.path().string()}, cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(Contains(r.err, "not a run directory")) << r.err;
  EXPECT_TRUE(work.Entries().empty());
}

// Issue 16: a request whose work is certainly absurd (here a 1e-9 s RK4 step over the smoke
// problem's horizon, capped by max_steps at 1e9 steps per run, times a 1e6-evaluation budget) is
// refused before it starts, with its arithmetic, exit 2 and nothing written.
TEST(CliUsage, AnAbsurdAmountOfWorkIsRefusedBeforeTheRunStarts) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  problem::Problem p = problem::LoadProblemFile((SourceDir() / "problems" / "smoke.yaml").string());
  p.simulation.integrator = sim::IntegratorType::kRk4;
  p.simulation.step = 1e-9;
  p.simulation.max_steps = 1'000'000'000;
  const fs::path file = work.path() / "absurd.yaml";
  WriteText(file, problem::SaveProblemString(p));
  const fs::path out = work.path() / "out";
  const ProcessResult r = RunQuadtune(
      {"tune", file.string(), "--budget", "1000000", "--out", out.string(), "--quiet"}, cap.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(Contains(r.err, "integrator steps")) << r.err;
  EXPECT_TRUE(Contains(r.err, "evaluations x 1 scenario x 1e+09 steps per run")) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// ------------------------------------------------------------------------------------------------
// check

// A device or an oversized file is refused at once, not read until memory runs out.
TEST(CliCheck, RefusesDevicesAndOversizedFiles) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir tmp;
  const ProcessResult dev = RunQuadtune({"check", "/dev/zero"}, tmp.path());
  ASSERT_TRUE(dev.exited) << dev.Describe();
  EXPECT_EQ(dev.exit_code, 2);
  EXPECT_TRUE(Contains(dev.err, "/dev/zero: not a regular file")) << dev.err;
  const fs::path big = tmp.path() / "big.yaml";
  {
    std::ofstream f(big, std::ios::binary);
    const std::string line(1023, '#');
    for (int i = 0; i < 17 * 1024; ++i) f << line << "\n";  // 17 MiB of comments
  }
  const ProcessResult r = RunQuadtune({"check", big.string()}, tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "larger than 16 MiB")) << r.err;
}

TEST(CliCheck, CheckPrintsTheResolvedProblemThatLoadsBackEqual) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work;
  const ProcessResult r = RunQuadtune({"check", PaperFile().string()}, work.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
  EXPECT_TRUE(r.err.empty()) << r.err;
  const problem::Problem want = problem::LoadProblemFile(PaperFile().string());
  problem::Problem got;
  try {
    got = problem::LoadProblemString(r.out, "check output");
  } catch (const InputError& e) {
    FAIL() << e.what() << "\n" << r.out;
  }
  EXPECT_TRUE(got == want) << r.out;
  // The resolved problem, then the derived quantities as comments only.
  const std::string saved = problem::SaveProblemString(want);
  ASSERT_GE(r.out.size(), saved.size());
  EXPECT_EQ(r.out.substr(0, saved.size()), saved);
  const std::string rest = r.out.substr(saved.size());
  EXPECT_EQ(rest.rfind("# Derived quantities", 0), 0u) << rest;
  std::istringstream lines(rest);
  for (std::string line; std::getline(lines, line);) EXPECT_EQ(line.rfind('#', 0), 0u) << line;
}

TEST(CliCheck, CheckWithGainsPrintsTheNewGains) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work;
  problem::ControllerSpec c;
  c.dob_dsc.K1 = Eigen::Vector3d(2.0, 2.5, 3.5);
  c.dob_dsc.eps2 = 0.75;
  WriteText(work / "gains.yaml", problem::SaveGainsString(c));
  const ProcessResult r =
      RunQuadtune({"check", PaperFile().string(), "--gains", (work / "gains.yaml").string()},
                  work.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
  const problem::Problem got = problem::LoadProblemString(r.out, "check output");
  EXPECT_EQ(got.controller, c);
}

TEST(CliCheck, CheckOnABadProblemExits2WithTheMessage) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work;
  std::string text = ReadText(PaperFile());
  text.replace(text.find("    eps2: 0.5"), 13, "    eps2: -2");
  WriteText(work / "bad.yaml", text);
  const ProcessResult r = RunQuadtune({"check", (work / "bad.yaml").string()}, work.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "bad.yaml:")) << r.err;
  EXPECT_TRUE(Contains(r.err, "controller.gains.eps2")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// ------------------------------------------------------------------------------------------------
// simulate

constexpr double kShortDuration = 5.0, kShortSteadyFrom = 2.0;

class CliSimulate : public ::testing::Test {
 protected:
  void SetUp() override {
    if (testing::QuadtuneBinary().empty()) GTEST_FAIL() << "QUADTUNE_BIN is not set";
    problem_file_ = work_ / "short.yaml";
    problem_ = WriteShortPaperProblem(problem_file_, kShortDuration, kShortSteadyFrom);
  }
  ProcessResult Run(const std::vector<std::string>& extra, const fs::path& out) {
    std::vector<std::string> args = {"simulate", problem_file_.string(), "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunQuadtune(args, capture_.path());
  }
  TempDir work_, capture_;
  fs::path problem_file_;
  problem::Problem problem_;
};

TEST_F(CliSimulate, WritesMetricsTraceAndTheResolvedProblem) {
  const fs::path out = work_ / "out";
  const ProcessResult r = Run({}, out);
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
  EXPECT_TRUE(Contains(r.out, "wrote")) << r.out;
  EXPECT_TRUE(Contains(r.out, "scenario nominal")) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;

  // Exactly the promised files: nothing staged is left under a temporary name. The run's
  // report comes last (report.html, report.md with its figures, report.json).
  std::vector<std::string> files = work_.Entries({"short.yaml", "out"});
  std::sort(files.begin(), files.end());
  // The figures: the first screen's response, the disturbance rejection, and the
  // time-response set of each scenario (the second's ids end in _noise).
  std::vector<std::string> expected = {"out/figures", "out/figures/disturbance_rejection.svg", "out/figures/response.svg",
                                       "out/metrics.json", "out/problem.yaml", "out/report.html", "out/report.json",
                                       "out/report.md", "out/trace.csv", "out/trace_noise.csv"};
  for (const char* f : {"attitude", "attitude_error", "inputs", "observer_errors", "position_error", "rotor_speeds",
                        "trajectory", "velocities"}) {
    expected.push_back("out/figures/" + std::string(f) + ".svg");
    expected.push_back("out/figures/" + std::string(f) + "_noise.svg");
  }
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(files, expected);
  EXPECT_TRUE(Contains(r.out, "report: ")) << r.out;
  // The report records the command that made the run.
  EXPECT_TRUE(Contains(ReadText(out / "report.md"), "simulate " + problem_file_.string()))
      << "report.md does not show the command line";
}

TEST_F(CliSimulate, NoReportWritesOnlyTheResults) {
  const fs::path out = work_ / "out";
  const ProcessResult r = Run({"--no-report"}, out);
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
  std::vector<std::string> files = work_.Entries({"short.yaml", "out"});
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"out/metrics.json", "out/problem.yaml",
                                             "out/trace.csv", "out/trace_noise.csv"}));
  EXPECT_FALSE(Contains(r.out, "report: ")) << r.out;
}

// A report that cannot be drawn (no gnuplot on PATH) leaves the complete results, says why on
// stderr with the command that writes the report later, and keeps the command's exit code.
TEST_F(CliSimulate, ReportFailureKeepsTheResults) {
  const fs::path out = work_ / "out";
  // The shell is /bin/sh and QUADTUNE_BIN an absolute path, so only quadtune's own lookup of
  // gnuplot on PATH sees the empty PATH.
  const char* old_path = std::getenv("PATH");
  const std::string saved = old_path != nullptr ? old_path : "";
  ::setenv("PATH", "/nonexistent", 1);
  const ProcessResult r = Run({}, out);
  ::setenv("PATH", saved.c_str(), 1);
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_TRUE(fs::exists(out / "metrics.json"));
  EXPECT_TRUE(fs::exists(out / "trace.csv"));
  EXPECT_FALSE(fs::exists(out / "report.html"));
  EXPECT_TRUE(Contains(r.err, "gnuplot")) << r.err;
  EXPECT_TRUE(Contains(r.err, "quadtune report " + out.string())) << r.err;

  // metrics.json: every stable key, of the documented shape.
  const json m = ReadJson(out / "metrics.json");
  for (const char* key : {"status", "sim_seconds", "rmse_steady", "err_max_steady", "thrust_min",
                          "thrust_max", "tilt_max_deg", "settling_time_attitude",
                          "saturation_fraction"}) {
    ASSERT_TRUE(m.contains(key)) << key << " missing in\n" << m.dump(2);
    if (std::string(key) != "status") {
      EXPECT_TRUE(m[key].is_number()) << key << " = " << m[key].dump();
    }
  }
  for (const char* key : {"rmse_steady_axis", "dtilde_max_steady", "tautilde_max_steady",
                          "torque_abs_max"}) {
    ASSERT_TRUE(m.contains(key)) << key << " missing";
    ASSERT_TRUE(m[key].is_array()) << key;
    ASSERT_EQ(m[key].size(), 3u) << key;
    for (const auto& v : m[key]) EXPECT_TRUE(v.is_number()) << key << " = " << m[key].dump();
  }
  EXPECT_EQ(m["status"], "ok");
  EXPECT_EQ(m["sim_seconds"].get<double>(), kShortDuration);
  EXPECT_GT(m["rmse_steady"].get<double>(), 0.0);
  EXPECT_LE(m["rmse_steady"].get<double>(), m["err_max_steady"].get<double>());
  EXPECT_LE(m["thrust_min"].get<double>(), m["thrust_max"].get<double>());
  EXPECT_GE(m["saturation_fraction"].get<double>(), 0.0);
  EXPECT_LE(m["saturation_fraction"].get<double>(), 1.0);
  ASSERT_TRUE(m.contains("scenarios"));
  ASSERT_EQ(m["scenarios"].size(), 2u);
  EXPECT_EQ(m["scenarios"][0]["scenario"], "nominal");
  EXPECT_EQ(m["scenarios"][1]["scenario"], "noise");
  EXPECT_EQ(m["scenarios"][0]["rmse_steady"], m["rmse_steady"]);

  // trace.csv: the documented columns, one row per trace period, every value finite.
  const Csv csv = ReadCsv(out / "trace.csv");
  EXPECT_EQ(csv.header, sim::TraceColumns());
  for (const char* col : {"t_s", "x_m", "y_m", "z_m", "phi_rad", "theta_rad", "psi_rad", "F_N",
                          "tau1_Nm", "tau2_Nm", "tau3_Nm", "ex_m", "ey_m", "ez_m", "xr_m", "yr_m",
                          "zr_m", "dtilde1", "dtilde2", "dtilde3", "tautilde1", "tautilde2",
                          "tautilde3"}) {
    EXPECT_NE(std::find(csv.header.begin(), csv.header.end(), col), csv.header.end()) << col;
  }
  ASSERT_FALSE(csv.header.empty());
  EXPECT_EQ(csv.header[0], "t_s");
  const double period = problem_.output.trace_period;
  const auto expected_rows = static_cast<std::size_t>(std::llround(kShortDuration / period)) + 1;
  EXPECT_EQ(csv.rows.size(), expected_rows);
  for (std::size_t i = 0; i < std::min<std::size_t>(csv.problems.size(), 10); ++i) {
    ADD_FAILURE() << csv.problems[i];
  }
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    ASSERT_NEAR(csv.rows[k][0], static_cast<double>(k) * period, 1e-9) << "row " << k;
    if (k > 0) {
      ASSERT_NEAR(csv.rows[k][0] - csv.rows[k - 1][0], period, 1e-9) << "row " << k;
    }
  }
  EXPECT_EQ(ReadCsv(out / "trace_noise.csv").rows.size(), expected_rows);

  // problem.yaml: the problem that was run.
  const problem::Problem resolved = problem::LoadProblemFile((out / "problem.yaml").string());
  EXPECT_TRUE(resolved == problem_);
}

TEST_F(CliSimulate, ScenarioOptionRunsOnlyThatScenario) {
  const fs::path out = work_ / "out";
  const ProcessResult r = Run({"--scenario", "noise"}, out);
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
  const json m = ReadJson(out / "metrics.json");
  EXPECT_EQ(m["scenario"], "noise");
  EXPECT_EQ(m["scenarios"].size(), 1u);
  EXPECT_TRUE(fs::exists(out / "trace.csv"));
  EXPECT_FALSE(fs::exists(out / "trace_noise.csv"));
}

TEST_F(CliSimulate, GainsFileChangesTheResultAndTheResolvedProblem) {
  const fs::path base_out = work_ / "base", gains_out = work_ / "gains";
  problem::ControllerSpec c;
  c.type = "dob_dsc";
  c.dob_dsc = control::DobDscGains::HaPark2022();
  c.dob_dsc.K1 = Eigen::Vector3d(1.5, 1.5, 1.5);
  c.dob_dsc.L1 = Eigen::Vector3d(6.0, 6.0, 6.0);
  c.dob_dsc.eps2 = 0.3;
  const fs::path gains = work_ / "gains.yaml";
  WriteText(gains, problem::SaveGainsString(c));

  const ProcessResult a = Run({"--scenario", "nominal"}, base_out);
  const ProcessResult b = Run({"--scenario", "nominal", "--gains", gains.string()}, gains_out);
  ASSERT_TRUE(a.exited && a.exit_code == 0) << a.Describe();
  ASSERT_TRUE(b.exited && b.exit_code == 0) << b.Describe();
  const json ma = ReadJson(base_out / "metrics.json"), mb = ReadJson(gains_out / "metrics.json");
  ASSERT_EQ(ma["status"], "ok");
  ASSERT_EQ(mb["status"], "ok");
  const double ra = ma["rmse_steady"].get<double>(), rb = mb["rmse_steady"].get<double>();
  EXPECT_GT(std::abs(ra - rb), 1e-3 * ra) << "rmse_steady " << ra << " (paper gains) vs " << rb;
  EXPECT_NE(ma["thrust_max"], mb["thrust_max"]);

  const problem::Problem resolved = problem::LoadProblemFile((gains_out / "problem.yaml").string());
  EXPECT_EQ(resolved.controller, c);
  problem::Problem want = problem_;
  want.controller = c;
  EXPECT_TRUE(resolved == want);
  const problem::Problem base = problem::LoadProblemFile((base_out / "problem.yaml").string());
  EXPECT_EQ(base.controller.dob_dsc, control::DobDscGains::HaPark2022());
}

TEST_F(CliSimulate, SameCommandTwiceGivesByteIdenticalOutputs) {
  const fs::path out1 = work_ / "one", out2 = work_ / "two";
  const ProcessResult a = Run({}, out1);
  const ProcessResult b = Run({}, out2);
  ASSERT_TRUE(a.exited && a.exit_code == 0) << a.Describe();
  ASSERT_TRUE(b.exited && b.exit_code == 0) << b.Describe();
  const std::string m1 = ReadText(out1 / "metrics.json");
  ASSERT_FALSE(m1.empty());
  EXPECT_EQ(m1, ReadText(out2 / "metrics.json"));
  EXPECT_EQ(ReadText(out1 / "trace.csv"), ReadText(out2 / "trace.csv"));
  EXPECT_EQ(ReadText(out1 / "trace_noise.csv"), ReadText(out2 / "trace_noise.csv"));
  EXPECT_EQ(ReadText(out1 / "problem.yaml"), ReadText(out2 / "problem.yaml"));
}

TEST_F(CliSimulate, RerunIntoTheSameDirectoryNeedsForceAndThenReplacesTheFiles) {
  const fs::path out = work_ / "a" / "b" / "out";  // parents are created
  ASSERT_EQ(Run({"--scenario", "nominal"}, out).exit_code, 0);
  const std::string first = ReadText(out / "metrics.json");
  // Without --force the earlier run is kept and the refusal names its files.
  const ProcessResult refused = Run({"--scenario", "noise"}, out);
  EXPECT_EQ(refused.exit_code, 2) << refused.Describe();
  EXPECT_TRUE(Contains(refused.err, "metrics.json")) << refused.err;
  EXPECT_TRUE(Contains(refused.err, "--force")) << refused.err;
  EXPECT_EQ(ReadText(out / "metrics.json"), first);
  ASSERT_EQ(Run({"--scenario", "noise", "--force"}, out).exit_code, 0);
  EXPECT_NE(ReadText(out / "metrics.json"), first);
  EXPECT_EQ(ReadJson(out / "metrics.json")["scenario"], "noise");
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_FALSE(Contains(e.path().filename().string(), ".tmp")) << e.path();
  }
}

TEST_F(CliSimulate, RunThatStopsEarlyIsAResultWithItsStatus) {
  // p(0) is 5.1 m from p_r(0): with a 1 m position-error limit the run stops at once. That is a
  // result (issue 7, item 2): the files are written and the status says why.
  problem::Problem p = problem_;
  p.simulation.position_error_limit = 1.0;
  const fs::path file = work_ / "stops.yaml", out = work_ / "out";
  WriteText(file, problem::SaveProblemString(p));
  const ProcessResult r = RunQuadtune(
      {"simulate", file.string(), "--scenario", "nominal", "--out", out.string()}, capture_.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  // Exit 1: a negative answer (the run did not complete), not bad input (2).
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
  ASSERT_TRUE(fs::exists(out / "metrics.json")) << r.Describe();
  const json m = ReadJson(out / "metrics.json");
  EXPECT_EQ(m["status"], "position_error_limit") << m.dump(2);
  EXPECT_LT(m["sim_seconds"].get<double>(), kShortDuration);
  EXPECT_TRUE(m["rmse_steady"].is_null()) << "no steady-state window was reached";
}

// ------------------------------------------------------------------------------------------------
// verify's terminal text

/// The lines of `text` (without their '\n').
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// The words of `text`, joined by single spaces (so a wrapped text and its one-line form compare
/// equal).
std::string Words(const std::string& text) {
  std::istringstream in(text);
  std::string out;
  for (std::string w; in >> w;) out += (out.empty() ? "" : " ") + w;
  return out;
}

TEST(CliVerify, AFailureIsExplainedOneReasonPerLineWithinTheTerminalWidth) {
  // A user reported about 900 characters on one line: the reasons of a failed verify are now
  // one per line, wrapped at 100 columns with an indent, the failing condition and its margin
  // first. certificate.json keeps the explanation as it was.
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, capture;
  // quad_450_rotors also declares actuation: rotors, which adds verify's long note on stderr.
  for (const char* name : {"ha_park_2022.yaml", "quad_450_rotors.yaml"}) {
    SCOPED_TRACE(name);
    // Run in `work` with a short relative --out: the "wrote DIR/certificate.json" line holds a
    // path, which is not wrapped.
    const std::string dir = fs::path(name).stem().string();
    const fs::path out = work / dir;
    ASSERT_TRUE(fs::path(testing::QuadtuneBinary()).is_absolute());
    const ProcessResult r =
        RunQuadtune({"verify", (SourceDir() / "problems" / name).string(), "--out", dir, "--no-report"},
                    capture.path(), "/dev/null", work.path());
    ASSERT_TRUE(r.exited) << r.Describe();
    ASSERT_EQ(r.exit_code, 1) << r.Describe();  // not certified
    // The terminal text is wrapped at 100 columns (common/text.h kTerminalWidth); a column is a
    // character, not a byte (the explanations hold μ and ≤, two and three bytes in UTF-8).
    constexpr std::size_t kColumns = 100;
    const auto columns = [](const std::string& line) {
      return static_cast<std::size_t>(std::count_if(line.begin(), line.end(), [](char c) {
        return (static_cast<unsigned char>(c) & 0xC0) != 0x80;  // not a UTF-8 continuation byte
      }));
    };
    for (const std::string& text : {r.out, r.err}) {
      for (const std::string& line : Lines(text)) EXPECT_LE(columns(line), kColumns) << line;
    }
    const std::vector<std::string> lines = Lines(r.out);
    ASSERT_GE(lines.size(), 6u) << r.out;
    // The verdict, then which condition fails and by how much, then one reason per line (a
    // reason's continuation lines are indented further).
    EXPECT_TRUE(Contains(lines[0], ": NOT CERTIFIED (mode strict, evidence set-sampled)")) << r.out;
    EXPECT_EQ(lines[1].rfind("  first failing condition: zeta_positive_on_set (margin -", 0), 0u) << r.out;
    std::vector<std::string> reasons;
    std::size_t i = 1;
    for (; i < lines.size() && lines[i].rfind("  c0 = ", 0) != 0; ++i) {
      if (lines[i].rfind("    ", 0) == 0) {
        ASSERT_FALSE(reasons.empty()) << r.out;
        reasons.back() += " " + lines[i];
      } else {
        ASSERT_EQ(lines[i].rfind("  ", 0), 0u) << lines[i];
        reasons.push_back(lines[i]);
      }
    }
    ASSERT_EQ(reasons.size(), 4u) << r.out;
    EXPECT_EQ(Words(reasons[1]).rfind("zeta = eps_1 reaches 0 on {V_T <= mu_2}", 0), 0u) << reasons[1];
    EXPECT_EQ(Words(reasons[2]).rfind("A certificate needs mu_2 >= V_T(0) = ", 0), 0u) << reasons[2];
    EXPECT_EQ(Words(reasons[3]).rfind("What would change it: smaller disturbance rates", 0), 0u) << reasons[3];
    // The rest of the summary is still there.
    EXPECT_TRUE(Contains(r.out, "\n  claim: nothing is claimed: the verdict is not_certified\n")) << r.out;
    EXPECT_TRUE(Contains(r.out, "\n  refutation: 2 runs, ")) << r.out;
    EXPECT_TRUE(Contains(r.out, "wrote " + dir + "/certificate.json")) << r.out;
    // certificate.json: the same words, in one explanation, and the same margin.
    const json cert = ReadJson(out / "certificate.json");
    std::string joined;
    for (const std::string& reason : reasons) joined += (joined.empty() ? "" : " ") + reason;
    EXPECT_EQ(Words(joined), Words(cert["explanation"].get<std::string>()));
    EXPECT_EQ(cert["verdict"], "not_certified");
    if (std::string(name) == "quad_450_rotors.yaml") {
      EXPECT_TRUE(Contains(Words(r.err), "quadtune verify: note: Theorem 1 is about the paper's plant, which takes "
                                         "(F, tau) exactly; this problem declares actuation: rotors"))
          << r.err;
      EXPECT_GE(Lines(r.err).size(), 2u) << r.err;  // wrapped
    } else {
      EXPECT_TRUE(r.err.empty()) << r.err;
    }
  }
}

// ------------------------------------------------------------------------------------------------
// The full paper problem against the independent implementation.

TEST(CliPaperRun, MatchesTheIndependentImplementation) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work, cap;
  const fs::path out = work / "out";
  const ProcessResult r = RunQuadtune(
      {"simulate", PaperFile().string(), "--scenario", "nominal", "--out", out.string()},
      cap.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
  const json m = ReadJson(out / "metrics.json");
  ASSERT_EQ(m["status"], "ok") << m.dump(2);
  EXPECT_EQ(m["sim_seconds"].get<double>(), 60.0);

  // The independent reference trace: RMS of ||p - p_r|| over [20, 60] s = 0.0088983, i.e. 0.00890 to three
  // significant digits; per axis 0.00629, 0.00629 and below 1e-4 (issue 2).
  auto three_digits = [](double v, double want) { return std::abs(v - want) < 0.5e-5; };
  const double rmse = m["rmse_steady"].get<double>();
  EXPECT_PRED2(three_digits, rmse, 0.00890);
  EXPECT_NEAR(rmse, 0.0088983, 1e-6);
  EXPECT_PRED2(three_digits, m["rmse_steady_axis"][0].get<double>(), 0.00629);
  EXPECT_PRED2(three_digits, m["rmse_steady_axis"][1].get<double>(), 0.00629);
  EXPECT_LT(m["rmse_steady_axis"][2].get<double>(), 1e-4);
  // Thrust range of the reference run: 32.10 to 53.97 N.
  EXPECT_NEAR(m["thrust_min"].get<double>(), 32.10, 0.005 + 1e-9);
  EXPECT_NEAR(m["thrust_max"].get<double>(), 53.97, 0.005 + 1e-9);

  // max |tautilde_d| over the window is "about [6.55, 2.03, 3.29]": quoted to three digits (a
  // rounding of up to 0.25 % for 2.03), and a maximum over a sampled signal that oscillates at
  // 4 Hz, so it moves with the sample grid and the integration details of each implementation.
  // 0.5 % relative covers both and still catches a real change of the observer (a wrong gain or
  // sign moves these by tens of percent).
  const double want[3] = {6.55, 2.03, 3.29};
  for (int i = 0; i < 3; ++i) {
    const double got = m["tautilde_max_steady"][i].get<double>();
    EXPECT_NEAR(got, want[i], 0.005 * want[i]) << "tautilde_max_steady[" << i << "]";
  }
}

}  // namespace
}  // namespace quadtune

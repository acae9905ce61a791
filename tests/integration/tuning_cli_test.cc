// End to end: the default search of `quadtune tune` (no stages list) and `quadtune evaluate`,
// the objective as a line protocol for outside optimisers.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "integration/quadtune_process.h"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ProcessResult;
using testing::RunQuadtune;
using testing::SourceDir;
using testing::TempDir;

std::string Read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// problems/smoke.yaml with its stages list replaced by `evaluations: N` (the default search).
fs::path SmokeWithDefaultSearch(const fs::path& dir, int evaluations) {
  // Plain string search, not std::regex: gcc 12 at -O1 (the asan preset) reports a false
  // maybe-uninitialized inside <regex>, which -Werror turns into a build failure.
  const std::string text = Read(SourceDir() / "problems" / "smoke.yaml");
  const std::size_t a = text.find("  stages:\n");
  const std::size_t b = text.find("\nscenarios:\n");
  EXPECT_TRUE(a != std::string::npos && b != std::string::npos && a < b);
  const std::string out = text.substr(0, a) + "  evaluations: " + std::to_string(evaluations) + "\n" +
                          text.substr(b + 1);
  const fs::path p = dir / "smoke_default.yaml";
  std::ofstream(p) << out;
  return p;
}

std::vector<json> JsonLines(const std::string& text) {
  std::vector<json> lines;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) lines.push_back(json::parse(line));
  return lines;
}

// The default search runs cmaes then minimax, spends the budget it was given (the initial point
// included), and gives the same journal bytes for one and two threads.
TEST(DefaultSearch, RunsCmaesThenMinimaxWithTheSameBytesForOneAndTwoThreads) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir tmp;
  const fs::path problem = SmokeWithDefaultSearch(tmp.path(), 60);
  std::string journal[2], trace[2];
  double best[2] = {0, 0};
  for (int t = 1; t <= 2; ++t) {
    const fs::path out = tmp.path() / ("run" + std::to_string(t));
    const ProcessResult r = RunQuadtune({"tune", problem.string(), "--out", out.string(), "--threads",
                                         std::to_string(t), "--quiet", "--no-report"},
                                        tmp.path());
    ASSERT_TRUE(r.exited && (r.exit_code == 0 || r.exit_code == 1)) << r.Describe();
    const json j = json::parse(Read(out / "tune.json"));
    ASSERT_EQ(j["stages"].size(), 2u);
    EXPECT_EQ(j["stages"][0]["algorithm"], "cmaes");
    EXPECT_EQ(j["stages"][1]["algorithm"], "minimax");
    // The stages get 47 (cmaes) and min(60/5, 5 * 9) = 12 (minimax); smoke.yaml has two
    // starts, each with half a stage's budget rounded up: 1 + 2 * 24 + 2 * 6 = 61.
    EXPECT_EQ(j["stages"][0]["evaluations"].get<int>(), 48);
    EXPECT_EQ(j["stages"][1]["evaluations"].get<int>(), 12);
    EXPECT_EQ(j["evaluations"].get<int>(), 61);
    journal[t - 1] = Read(out / "journal.jsonl");
    best[t - 1] = j["best_cost"].get<double>();
    // The problem written into the run directory names the stages that ran.
    EXPECT_NE(Read(out / "problem.yaml").find("algorithm: cmaes"), std::string::npos);
    // The tuned gains' trace of every scenario: what `simulate problem.yaml` writes, byte for
    // byte (the report draws them; the same gains, problem and integrator give the same run).
    trace[t - 1] = Read(out / "trace.csv");
    EXPECT_GT(std::count(trace[t - 1].begin(), trace[t - 1].end(), '\n'), 10) << "trace.csv of the tuned gains";
    const fs::path sim = tmp.path() / ("sim" + std::to_string(t));
    const ProcessResult s = RunQuadtune({"simulate", (out / "problem.yaml").string(), "--out", sim.string(), "--no-report"}, tmp.path());
    ASSERT_TRUE(s.exited && s.exit_code == 0) << s.Describe();
    EXPECT_EQ(trace[t - 1], Read(sim / "trace.csv"));
    for (const auto& e : fs::directory_iterator(sim)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("trace_", 0) == 0) {
        EXPECT_EQ(Read(out / name), Read(e.path())) << name;
      }
    }
  }
  EXPECT_EQ(trace[0], trace[1]) << "the same trace for 1 and 2 threads";
  // The starts run in parallel with two threads, so the journal's lines come in another
  // order; as a set they are the same bytes.
  const auto sorted = [](const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream is(text);
    for (std::string l; std::getline(is, l);) lines.push_back(l);
    std::sort(lines.begin(), lines.end());
    return lines;
  };
  EXPECT_TRUE(sorted(journal[0]) == sorted(journal[1]));
  EXPECT_EQ(best[0], best[1]);
}

// `evaluate` answers with the tuner's objective: at u0 the cost is tune's initial cost, bit for
// bit, and x is the problem's gains.
TEST(Evaluate, AnswersWithTheTunersObjective) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir tmp;
  const fs::path problem = SmokeWithDefaultSearch(tmp.path(), 50);
  const fs::path out = tmp.path() / "run";
  const ProcessResult t = RunQuadtune(
      {"tune", problem.string(), "--out", out.string(), "--threads", "1", "--quiet", "--no-report"}, tmp.path());
  ASSERT_TRUE(t.exited && (t.exit_code == 0 || t.exit_code == 1)) << t.Describe();
  const json tune = json::parse(Read(out / "tune.json"));
  // First ask for the header alone, to learn u0.
  const fs::path none = tmp.path() / "none.txt";
  std::ofstream(none) << "";
  const ProcessResult h = RunQuadtune({"evaluate", problem.string(), "--threads", "1"}, tmp.path(), none);
  ASSERT_TRUE(h.exited && h.exit_code == 0) << h.Describe();
  const json head = JsonLines(h.out).at(0);
  ASSERT_EQ(head["n"].get<int>(), 8);
  ASSERT_EQ(head["parameters"][0]["name"], "K1");
  std::ostringstream u0;
  u0.precision(17);
  for (double v : head["u0"]) u0 << v << " ";
  const fs::path in = tmp.path() / "points.txt";
  std::ofstream(in) << "# the problem's gains, twice\n" << u0.str() << "\n\n" << u0.str() << "\n";
  const ProcessResult r = RunQuadtune({"evaluate", problem.string(), "--threads", "1"}, tmp.path(), in);
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.Describe();
  const std::vector<json> lines = JsonLines(r.out);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1]["index"], 0);
  // The tuner's first evaluation (start -1 in its journal) is at u0 too, so the costs are
  // equal bit for bit. (tune.json's initial_cost is at the gains as written, x0, which the
  // round trip x0 -> u0 -> x changes in the last bits.)
  std::istringstream journal(Read(out / "journal.jsonl"));
  std::string header, first;
  std::getline(journal, header);
  std::getline(journal, first);
  const json initial = json::parse(first);
  ASSERT_EQ(initial["start"], -1);
  EXPECT_EQ(lines[1]["cost"].get<double>(), initial["cost"].get<double>());
  EXPECT_NEAR(lines[1]["cost"].get<double>(), tune["initial_cost"].get<double>(), 1e-9 * tune["initial_cost"].get<double>());
  EXPECT_EQ(lines[1]["cost"], lines[2]["cost"]);
  // K1 of smoke.yaml is 3; u0 -> x is a log-scale round trip (1e-12 relative).
  EXPECT_NEAR(lines[1]["x"][0].get<double>(), 3.0, 3e-12);
  EXPECT_EQ(lines[1]["feasible"].get<bool>(), lines[1]["violation"].get<double>() == 0.0);
}

TEST(Evaluate, ABadLineIsAnInputErrorNamingTheLineAfterTheGoodOnesAreAnswered) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir tmp;
  const fs::path in = tmp.path() / "points.txt";
  std::ofstream(in) << "0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5\n0.5, 0.5\n";
  const ProcessResult r = RunQuadtune(
      {"evaluate", (SourceDir() / "problems" / "smoke.yaml").string(), "--threads", "1"}, tmp.path(), in);
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("stdin:2: expected 8 numbers (one per tuned parameter), got 2"), std::string::npos) << r.err;
  EXPECT_EQ(JsonLines(r.out).size(), 2u);  // the header and the first point
  std::ofstream(in) << "0.5 0.5 0.5 0.5 0.5 0.5 0.5 1.5\n";
  const ProcessResult o = RunQuadtune(
      {"evaluate", (SourceDir() / "problems" / "smoke.yaml").string(), "--threads", "1"}, tmp.path(), in);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("stdin:1: coordinate 7 is 1.5; expected u in [0, 1]"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace quadtune

namespace quadtune {
namespace {

/// The number in column `column` (1-based, after the label) of the README table row that
/// starts with `label`: its leading decimal ("0.835 (499 evaluations, ...)" -> 0.835).
double ReadmeNumber(const std::string& label, int column) {
  const std::string readme = testing::ReadText(testing::SourceDir() / "README.md");
  const std::size_t at = readme.find("\n" + label);
  if (at == std::string::npos) {
    ADD_FAILURE() << "README.md has no row starting with " << label;
    return std::nan("");
  }
  const std::string row = readme.substr(at + 1, readme.find('\n', at + 1) - at - 1);
  std::size_t p = 0;
  for (int k = 0; k < column; ++k) p = row.find('|', p + 1);
  if (p == std::string::npos) {
    ADD_FAILURE() << "no column " << column << " in " << row;
    return std::nan("");
  }
  const std::string cell = row.substr(p + 1);
  const std::size_t digit = cell.find_first_of("0123456789");
  return std::strtod(cell.c_str() + (digit == std::string::npos ? 0 : digit), nullptr);
}

TEST(TuneCliDocumented, TheReadmesDefaultSearchResultForQuad450IsWhatTuneGives) {
  // The README's tuning results are a command and its number; a change of the search path
  // that moves the number fails here, so the README is re-measured with it (issue: the
  // crazyflie command no longer reproduced its shipped result, and nothing noticed).
  QUADTUNE_REQUIRE_BINARY();
  const double documented = ReadmeNumber("| `quadtune tune ... --budget 500 --threads 1` (default search)", 2);
  ASSERT_TRUE(std::isfinite(documented));
  TempDir work;
  const ProcessResult r = RunQuadtune({"tune", (SourceDir() / "problems" / "quad_450.yaml").string(), "--out",
                                       (work / "t").string(), "--budget", "500", "--threads", "1", "--quiet",
                                       "--no-report"},
                                      work.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json t = json::parse(Read(work / "t" / "tune.json"));
  // The README writes three decimals: half a unit of the third. The run is bit-reproducible for
  // one build (seeded, any thread count), so this is a change detector for this toolchain:
  // another compiler or libm may move the search's path, and then the README is re-measured.
  EXPECT_NEAR(t["best_cost"].get<double>(), documented, 0.0005);
}

}  // namespace
}  // namespace quadtune

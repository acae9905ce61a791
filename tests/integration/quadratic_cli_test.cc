// `quadtune verify --theorem quadratic` and `check-certificate` on its output, end to end: bad
// option combinations exit 2 and write nothing; the paper problem is not certified, with its
// reason, and its certificate checks as consistent (exit 1, not 2).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "integration/quadtune_process.h"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ProcessResult;
using testing::ReadText;
using testing::RunQuadtune;
using testing::SourceDir;
using testing::TempDir;

bool Contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

std::string Problem(const char* name) { return (SourceDir() / "problems" / name).string(); }

TEST(QuadraticCli, BadOptionCombinationsExit2AndWriteNothing) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work;
  const std::string hover = Problem("hover_450_practical.yaml");
  const std::vector<std::vector<std::string>> cases = {
      {"verify", hover, "--theorem", "theorem2", "--out", (work / "a").string()},
      {"verify", hover, "--any-start", "--out", (work / "b").string()},
      {"verify", hover, "--theorem", "quadratic", "--mode", "paper", "--out", (work / "c").string()},
      {"verify", hover, "--theorem", "quadratic", "--evidence", "interval", "--out",
       (work / "d").string()},
      {"verify", hover, "--search", "10", "--out", (work / "e").string()},
      {"verify", hover, "--theorem", "quadratic", "--search", "-3", "--out", (work / "f").string()}};
  const char* expect[] = {"--theorem", "--any-start", "--mode", "--mode", "--search", "--search"};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const ProcessResult r = RunQuadtune(cases[i], work.path());
    ASSERT_TRUE(r.exited) << r.Describe();
    EXPECT_EQ(r.exit_code, 2) << i << " " << r.err;
    EXPECT_TRUE(Contains(r.err, expect[i])) << r.err;
  }
  EXPECT_TRUE(work.Entries().empty());
}

TEST(QuadraticCli, PaperProblemIsNotCertifiedWithItsReasonAndItsCertificateChecks) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work;
  const ProcessResult r = RunQuadtune(
      {"verify", Problem("ha_park_2022.yaml"), "--theorem", "quadratic", "--out",
       (work / "out").string()},
      work.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(Contains(r.out, "not_certified")) << r.out;
  EXPECT_TRUE(Contains(r.out, "unbounded")) << r.out;  // the 5 m start: zeta may vanish
  const fs::path file = work / "out" / "certificate_quadratic.json";
  ASSERT_TRUE(fs::exists(file));
  EXPECT_TRUE(fs::exists(work / "out" / "problem.yaml"));
  const json j = json::parse(ReadText(file));
  EXPECT_EQ(j["theorem"], "quadratic");
  EXPECT_EQ(j["verdict"], "not_certified");
  EXPECT_GT(j["lyapunov"]["lambda"].get<double>(), 0.0);
  const ProcessResult check = RunQuadtune({"check-certificate", file.string()}, work.path());
  ASSERT_TRUE(check.exited) << check.Describe();
  EXPECT_EQ(check.exit_code, 1) << check.err;
  EXPECT_TRUE(Contains(check.out, "consistent; verdict not_certified")) << check.out;
}

// tuning.certificate: quadratic as a hard goal. From Gamma2 = 30 ms (not proved: the remainder
// outgrows the decay at every level) the tuner must end at gains the quadratic certificate
// proves; the initial point's record says why it was infeasible; the tuned certificate checks.
TEST(QuadraticCli, TuningWithAQuadraticGoalEndsProvedAndItsCertificateChecks) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work;
  const fs::path out = work / "out";
  const ProcessResult r = RunQuadtune(
      {"tune", (SourceDir() / "tests" / "data" / "tune" / "hover_quadratic_goal.yaml").string(),
       "--quiet", "--no-report", "--threads", "1", "--out", out.string()},
      work.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(ReadText(out / "tune.json"));
  EXPECT_TRUE(j["feasible"].get<bool>());
  EXPECT_TRUE(j["certified"].get<bool>());  // the goal's theorem
  EXPECT_TRUE(j["certificate_quadratic"]["goal"].get<bool>());
  EXPECT_FALSE(j["certificate"]["goal"].get<bool>());  // Theorem 1 is written, not the goal
  EXPECT_GE(j["certificate_quadratic"]["margin"].get<double>(), 0.0);
  EXPECT_LT(j["best_gains"]["Gamma2"][0].get<double>(), 0.03);
  const json initial = [&] {
    std::istringstream in(ReadText(out / "journal.jsonl"));
    std::string line;
    while (std::getline(in, line)) {
      const json rec = json::parse(line);
      if (rec.contains("start") && rec["start"].get<int>() == -1) return rec;
    }
    return json();
  }();
  ASSERT_FALSE(initial.is_null());
  EXPECT_FALSE(initial["feasible"].get<bool>());
  EXPECT_GT(initial["constraints"].back().get<double>(), 0.0);
  EXPECT_EQ(initial["detail"]["certificate"]["theorem"], "quadratic");
  EXPECT_EQ(initial["detail"]["certificate"]["verdict"], "not_certified");
  const fs::path cert = out / "certificate_quadratic.json";
  ASSERT_TRUE(fs::exists(cert));
  EXPECT_EQ(json::parse(ReadText(cert))["verdict"], "certified");
  const ProcessResult check = RunQuadtune({"check-certificate", cert.string()}, work.path());
  ASSERT_TRUE(check.exited) << check.Describe();
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
}

}  // namespace
}  // namespace quadtune

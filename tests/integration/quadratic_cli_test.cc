// `quadtune verify --theorem quadratic` and `check-certificate` on its output, end to end: bad
// option combinations exit 2 and write nothing; the paper problem is not certified, with its
// reason, and its certificate checks as consistent (exit 1, not 2).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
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
       (work / "d").string()}};
  const char* expect[] = {"--theorem", "--any-start", "--mode", "--mode"};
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

}  // namespace
}  // namespace quadtune

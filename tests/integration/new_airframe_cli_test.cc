// The new-airframe path, end to end through the binary: init -> check -> tune -> pareto ->
// verify -> report on a generated 2.2 kg quad, each step's output asserted; init's refusals; and a tune
// that cannot be feasible explains itself (which hard goal, where, when, what to change).
#include <algorithm>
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
using testing::TempDir;
using testing::WriteText;

bool Contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

TEST(NewAirframeCli, InitCheckTuneVerifyReportOnAGeneratedQuad) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work;
  const std::string file = (work / "q550.yaml").string();
  ProcessResult r = RunQuadtune({"init", "--mass", "2.2", "--arm-length", "0.275", "--name", "q550", "--out", file},
                                work.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "wrote " + file)) << r.out;
  EXPECT_TRUE(Contains(r.out, "inertia")) << r.out;  // estimated, and said so
  EXPECT_TRUE(Contains(r.out, "quadtune check finds no pitfall")) << r.out;
  const std::string yaml = ReadText(file);
  EXPECT_TRUE(Contains(yaml, "ESTIMATED")) << yaml;
  EXPECT_FALSE(Contains(yaml, "\n  stages:")) << yaml;  // the default search

  r = RunQuadtune({"check", file}, work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "thrust_to_weight: 2 ")) << r.out;
  EXPECT_TRUE(Contains(r.out, "# No pitfall found.")) << r.out;

  const std::string tune_dir = (work / "tune").string();
  r = RunQuadtune({"tune", file, "--out", tune_dir, "--budget", "60", "--threads", "1", "--quiet"}, work.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json tune = json::parse(ReadText(fs::path(tune_dir) / "tune.json"));
  EXPECT_TRUE(tune["feasible"].get<bool>());
  EXPECT_TRUE(tune["infeasibility"].empty());
  EXPECT_LT(tune["best_cost"].get<double>(), tune["initial_cost"].get<double>());
  EXPECT_TRUE(fs::exists(fs::path(tune_dir) / "report.html"));
  // The tune report: the before/after response first, then the rest; every scenario of the
  // generated problem (nominal and its noisy copy) has its figures; the goal chart, every
  // evaluation, the parallel coordinates of the gains and the disturbance rejection are drawn.
  const json report = json::parse(ReadText(fs::path(tune_dir) / "report.json"));
  ASSERT_FALSE(report["sections"].empty());
  EXPECT_EQ(report["sections"][0]["id"], "response");
  std::vector<std::string> figure_ids;
  for (const auto& f : report["figures"]) figure_ids.push_back(f["id"].get<std::string>());
  const auto has = [&figure_ids](const std::string& id) {
    return std::find(figure_ids.begin(), figure_ids.end(), id) != figure_ids.end();
  };
  for (const char* id : {"response", "goal_chart", "trials", "parallel_gains", "disturbance_rejection", "rotor_speeds"}) {
    EXPECT_TRUE(has(id)) << id << " missing from " << report["figures"].dump();
  }
  EXPECT_TRUE(std::any_of(figure_ids.begin(), figure_ids.end(),
                          [](const std::string& id) { return id.rfind("rotor_speeds_", 0) == 0; }))
      << "the second scenario's figures: " << report["figures"].dump();
  EXPECT_TRUE(fs::exists(fs::path(tune_dir) / "trace.csv"));

  // Any Pareto point exports as a gains file that loads with the problem.
  r = RunQuadtune({"pareto", tune_dir}, work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // tune's answer is marked by its gains: on this front (three soft goals, the third of which
  // is met at zero) it is a point of the front.
  EXPECT_TRUE(Contains(r.out, "<- tune's gains.yaml") || Contains(r.out, "is not on this front")) << r.out;
  const std::string p0 = (work / "p0.yaml").string();
  r = RunQuadtune({"pareto", tune_dir, "--point", "0", "--out", p0}, work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(ReadText(p0), "# Pareto point 0 of")) << ReadText(p0);
  r = RunQuadtune({"check", file, "--gains", p0}, work.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = RunQuadtune({"pareto", tune_dir, "--point", "-1"}, work.path());
  EXPECT_EQ(r.exit_code, 2);
  r = RunQuadtune({"pareto", tune_dir, "--point", "100000"}, work.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--point 100000")) << r.err;

  const std::string verify_dir = (work / "verify").string();
  r = RunQuadtune({"verify", file, "--gains", tune_dir + "/gains.yaml", "--out", verify_dir, "--no-report"},
                  work.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;  // a verdict, either way
  const json cert = json::parse(ReadText(fs::path(verify_dir) / "certificate.json"));
  EXPECT_EQ(cert["verdict"].get<std::string>(), r.exit_code == 0 ? "certified" : "not_certified");

  r = RunQuadtune({"report", verify_dir}, work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(fs::path(verify_dir) / "report.html"));
}

TEST(NewAirframeCli, WithoutOutACommandWritesToOutNameCommand) {
  // One default directory per problem and command: two problems never share a run directory.
  QUADTUNE_REQUIRE_BINARY();
  ASSERT_TRUE(fs::path(testing::QuadtuneBinary()).is_absolute());
  TempDir work, capture;
  ProcessResult r = RunQuadtune({"init", "--mass", "1.2", "--arm-length", "0.2", "--name", "small", "--mission", "hover"},
                                capture.path(), "/dev/null", work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(work / "small.yaml"));
  r = RunQuadtune({"simulate", "small.yaml", "--no-report"}, capture.path(), "/dev/null", work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(work / "out" / "small" / "simulate" / "metrics.json"));
  EXPECT_TRUE(Contains(r.out, "out/small/simulate/metrics.json")) << r.out;
}

TEST(NewAirframeCli, InitRefusesBadNumbersAndAnExistingFileAndWritesNothing) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work;
  const std::string file = (work / "a.yaml").string();
  ProcessResult r = RunQuadtune({"init", "--mass", "-2", "--arm-length", "0.2", "--out", file}, work.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--mass")) << r.err;
  r = RunQuadtune({"init", "--mass", "1", "--arm-length", "0.2", "--thrust-to-weight", "0.8", "--out", file},
                  work.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--thrust-to-weight")) << r.err;
  r = RunQuadtune({"init", "--mass", "1", "--arm-length", "0.2", "--mission", "loop", "--out", file}, work.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--mission")) << r.err;
  EXPECT_TRUE(work.Entries().empty());
  // An existing file is kept without --force, replaced with it.
  WriteText(file, "mine\n");
  r = RunQuadtune({"init", "--mass", "1", "--arm-length", "0.2", "--out", file}, work.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(ReadText(file), "mine\n");
  r = RunQuadtune({"init", "--mass", "1", "--arm-length", "0.2", "--out", file, "--force"}, work.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(ReadText(file), "schema_version: 1"));
}

TEST(NewAirframeCli, AnInfeasibleTuneSaysWhichHardGoalWhereWhenAndWhatWouldChangeIt) {
  QUADTUNE_REQUIRE_BINARY();
  TempDir work;
  const std::string file = (work / "fast.yaml").string();
  ProcessResult r = RunQuadtune({"init", "--mass", "2.2", "--arm-length", "0.275", "--name", "fast", "--mission",
                                 "figure8", "--speed", "6.4", "--out", file},
                                work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The pitfall of the issue: the path already at speed, the vehicle at rest.
  // Plain string edits, not std::regex: gcc 12 at -O1 (the asan preset) reports a false
  // maybe-uninitialized inside <regex>, which -Werror turns into a build failure.
  std::string yaml = ReadText(file);
  for (const std::string key : {"p_dot: [", "q_deg: ["}) {
    for (std::size_t at = yaml.find(key); at != std::string::npos; at = yaml.find(key, at + 1)) {
      const std::size_t end = yaml.find(']', at);
      ASSERT_NE(end, std::string::npos);
      yaml.replace(at, end + 1 - at, key + "0, 0, 0]");
    }
  }
  WriteText(file, yaml);
  r = RunQuadtune({"check", file}, work.path());
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.out, "warning: scenarios[0].initial_state.p_dot")) << r.out;
  const std::string dir = (work / "tune").string();
  r = RunQuadtune({"tune", file, "--out", dir, "--budget", "40", "--threads", "1", "--quiet", "--no-report"},
                  work.path());
  ASSERT_TRUE(r.exited) << r.Describe();
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(Contains(r.out, "Why no point is feasible")) << r.out;
  EXPECT_TRUE(Contains(r.out, "hard goal saturation_fraction fails in scenario 'nominal'")) << r.out;
  EXPECT_TRUE(Contains(r.out, "saturated from t = ")) << r.out;
  EXPECT_TRUE(Contains(r.out, "scenarios[0].initial_state.p_dot")) << r.out;
  const json tune = json::parse(ReadText(fs::path(dir) / "tune.json"));
  ASSERT_FALSE(tune["infeasibility"].empty());
  EXPECT_TRUE(Contains(tune["infeasibility"][0].get<std::string>(), "saturation_fraction"));
}

}  // namespace
}  // namespace quadtune

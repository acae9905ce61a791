// The certify: section of a problem file round-trips and is strict; the CLI exit codes.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "common/errors.h"
#include "problem/problem.h"

namespace quadtune {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(CertifySection, RoundTripsThroughSave) {
  problem::Problem p = problem::LoadProblemFile("problems/hover_450_certified.yaml");
  EXPECT_EQ(p.certify.samples, 2000);
  EXPECT_EQ(p.certify.mu2_max, 10.0);
  p.certify.mode = certify::Mode::kPaper;
  p.certify.evidence = certify::Evidence::kTrajectory;
  p.certify.delta_tau = 0.125;
  p.certify.mu_1 = 3.5;
  p.certify.seed = 42;
  const problem::Problem back = problem::LoadProblemString(problem::SaveProblemString(p));
  EXPECT_TRUE(back == p);
  EXPECT_EQ(back.certify.delta_tau, 0.125);
  EXPECT_FALSE(back.certify.delta_d.has_value());
}

TEST(CertifySection, UnknownKeysAndBadValuesAreErrors) {
  const std::string text = ReadText("problems/hover_450_certified.yaml");
  for (const std::string& bad : {std::string("  mode: loose\n"), std::string("  sampels: 10\n"),
                                 std::string("  declared: {delta_tau: -1}\n"),
                                 std::string("  mu2_range: [1, 0.5]\n")}) {
    std::string t = text;
    const std::size_t at = t.find("  seed: 1\n");
    ASSERT_NE(at, std::string::npos);
    t.insert(at, bad);
    EXPECT_THROW((void)problem::LoadProblemString(t), InputError) << bad;
  }
}

TEST(Cli, VerifyAndCheckCertificateExitCodes) {
  const char* bin = std::getenv("QUADTUNE_BIN");
  if (bin == nullptr) GTEST_SKIP() << "QUADTUNE_BIN not set";
  const std::string q = bin;
  // A directory of this process: a second verify into an earlier run's directory is refused.
  const std::string dir = ::testing::TempDir() + "/certify_cli_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  auto run = [](const std::string& cmd) {
    const int s = std::system((cmd + " > /dev/null 2>&1").c_str());
    return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  };
  EXPECT_EQ(run(q + " verify problems/ha_park_2022.yaml --out " + dir), 1);
  EXPECT_EQ(run(q + " check-certificate " + dir + "/certificate.json"), 1);
  EXPECT_EQ(run(q + " verify problems/ha_park_2022.yaml --mode loose --out " + dir), 2);
  std::ofstream(dir + "/broken.json") << "{\"verdict\": \"certified\"}";
  EXPECT_EQ(run(q + " check-certificate " + dir + "/broken.json"), 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace quadtune

// RB-SMC in problem files: problems/ha_park_2022_rbsmc.yaml is the paper problem with only the
// controller changed; the rb_smc controller block (gains and options) round-trips through
// SaveProblemString / SaveGainsString; bad rb_smc input is reported with file, line and key.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "common/errors.h"
#include "control/rb_smc_controller.h"
#include "integration/quadtune_process.h"
#include "problem/problem.h"
#include "test_utils/paper_problem.h"

namespace quadtune::problem {
namespace {

namespace fs = std::filesystem;
using control::RbSmcAttitudeDerivatives;
using control::RbSmcGains;
using control::RbSmcSwitching;
using control::RbSmcThrustInversion;
using quadtune::testing::ReadText;
using quadtune::testing::SourceDir;

fs::path RbSmcFile() { return SourceDir() / "problems" / "ha_park_2022_rbsmc.yaml"; }
fs::path PaperFile() { return SourceDir() / "problems" / "ha_park_2022.yaml"; }

TEST(RbSmcProblemFileTest, IsThePaperProblemFlownByRbSmcWithTheStartingGains) {
  const Problem p = LoadProblemFile(RbSmcFile().string());
  const Problem paper = LoadProblemFile(PaperFile().string());
  EXPECT_EQ(p.controller.type, "rb_smc");
  EXPECT_EQ(p.controller.rb_smc, RbSmcGains::StartingGains());
  // Everything but the controller (and the names) is the paper problem's.
  EXPECT_EQ(p.airframe, paper.airframe);
  EXPECT_EQ(p.airframe, quadtune::testing::PaperAirframe());
  EXPECT_EQ(p.simulation, paper.simulation);
  EXPECT_EQ(p.metrics, paper.metrics);
  EXPECT_EQ(p.output, paper.output);
  EXPECT_EQ(p.scenarios, paper.scenarios);
  // It says what it is.
  const std::string text = ReadText(RbSmcFile());
  EXPECT_NE(text.find("RECONSTRUCTION"), std::string::npos);
  EXPECT_NE(text.find("Chen"), std::string::npos);
}

/// Gains with digits that a lossy writer would lose, and the given options.
RbSmcGains OddGains(RbSmcSwitching sw, RbSmcThrustInversion inv, RbSmcAttitudeDerivatives der) {
  RbSmcGains g;
  g.l1 = {1.0 / 3.0, 2.718281828459045, 0.1};
  g.l2 = {0.2, 1e-7, 123.456};
  g.eta = {0.0, 2.5000000000000004, 7.0};  // eta = 0 is valid (pure backstepping)
  g.delta_p = 0.07;
  g.c = {19.999999999999996, 20.0, 1.0 / 7.0};
  g.eps = {0.0, 8.1, 6.83};
  g.k = {21.0, 0.3, 1e3};
  g.delta_a = 0.011;
  g.omega_n = 61.5;
  g.zeta = 0.7071067811865476;
  g.options = {.switching = sw, .thrust_inversion = inv, .attitude_derivatives = der};
  return g;
}

TEST(RbSmcProblemFileTest, RoundTripsThroughTheWriterForEveryOptionCombination) {
  const Problem file = LoadProblemFile(RbSmcFile().string());
  {
    const Problem again = LoadProblemString(SaveProblemString(file), "resaved.yaml");
    EXPECT_TRUE(again == file);
    EXPECT_EQ(again.controller, file.controller);
  }
  for (auto sw : {RbSmcSwitching::kTanh, RbSmcSwitching::kSgn}) {
    for (auto inv : {RbSmcThrustInversion::kAttitudeCoupled, RbSmcThrustInversion::kExact}) {
      for (auto der : {RbSmcAttitudeDerivatives::kFilter, RbSmcAttitudeDerivatives::kZero}) {
        Problem p = file;
        p.controller.rb_smc = OddGains(sw, inv, der);
        const std::string saved = SaveProblemString(p);
        const Problem again = LoadProblemString(saved, "resaved.yaml");
        EXPECT_TRUE(again == p) << saved;
        EXPECT_EQ(again.controller.rb_smc, p.controller.rb_smc);
        // And as a gains file.
        EXPECT_EQ(LoadGainsString(SaveGainsString(p.controller), "gains.yaml"), p.controller);
      }
    }
  }
}

/// The text of the RB-SMC problem file with `from` (which must occur once) replaced by `to`.
std::string Edited(const std::string& from, const std::string& to) {
  std::string text = ReadText(RbSmcFile());
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from << " occurs twice";
  return text.replace(at, from.size(), to);
}

/// 1-based line of the first occurrence of `needle` in `text`.
int LineOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

/// Loads `text` and expects an InputError with an error at `key_path` whose message contains
/// each of `parts`, at line `line` (0: any) of "bad.yaml"; and that its what() says all of it.
void ExpectError(const std::string& text,
                 const std::string& key_path,
                 int line,
                 const std::vector<std::string>& parts) {
  try {
    (void)LoadProblemString(text, "bad.yaml");
    ADD_FAILURE() << "no error for " << key_path;
  } catch (const InputError& e) {
    bool found = false;
    for (const ValidationError& v : e.errors()) {
      if (v.key_path != key_path) continue;
      found = true;
      EXPECT_EQ(v.file, "bad.yaml");
      if (line > 0) {
        EXPECT_EQ(v.line, line) << v.ToString();
      }
      for (const std::string& part : parts) {
        EXPECT_NE(v.message.find(part), std::string::npos) << v.ToString() << "\nwanted: " << part;
      }
      const std::string where = "bad.yaml:" + std::to_string(v.line) + ":";
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(key_path + ": "), std::string::npos) << e.what();
    }
    EXPECT_TRUE(found) << "no error at " << key_path << " in:\n" << e.what();
  }
}

TEST(RbSmcProblemFileTest, UnknownOptionValuesNameTheKeyTheLineAndTheChoices) {
  {
    const std::string text = Edited("switching: tanh", "switching: sign");
    ExpectError(text,
                "controller.options.switching",
                LineOf(text, "switching: sign"),
                {"unknown value 'sign'", "tanh, sgn"});
  }
  {
    const std::string text =
        Edited("thrust_inversion: attitude_coupled", "thrust_inversion: coupled");
    ExpectError(text,
                "controller.options.thrust_inversion",
                LineOf(text, "thrust_inversion: c"),
                {"unknown value 'coupled'", "attitude_coupled, exact"});
  }
  {
    const std::string text = Edited("attitude_derivatives: filter", "attitude_derivatives: [0]");
    ExpectError(text,
                "controller.options.attitude_derivatives",
                LineOf(text, "attitude_derivatives: [0]"),
                {"expected a string"});
  }
}

TEST(RbSmcProblemFileTest, RbSmcBlocksAreReadStrictly) {
  // Missing option.
  {
    const std::string text = Edited("    attitude_derivatives: filter", "");
    ExpectError(text, "controller.options.attitude_derivatives", 0, {"missing required key"});
  }
  // Missing options block.
  {
    std::string text = ReadText(RbSmcFile());
    const std::size_t from = text.find("  options:\n"), to = text.find("simulation:\n");
    ASSERT_NE(from, std::string::npos);
    text.erase(from, to - from);
    ExpectError(text, "controller.options", 0, {"missing required key"});
  }
  // Unknown and missing gain.
  {
    const std::string text = Edited("    zeta: 1 ", "    zetta: 1 ");
    ExpectError(text,
                "controller.gains.zetta",
                LineOf(text, "zetta"),
                {"unknown key", "did you mean 'zeta'?"});
    ExpectError(text, "controller.gains.zeta", 0, {"missing required key"});
  }
  // Out-of-range gain: Validate()'s message, located at the gain's line.
  {
    const std::string text = Edited("l1: [3, 3, 3]", "l1: [3, -1, 3]");
    ExpectError(text,
                "controller.gains.l1[1]",
                LineOf(text, "l1: [3, -1, 3]"),
                {"expected a finite gain > 0"});
  }
  // Wrong length.
  {
    const std::string text = Edited("eps: [8, 8, 8]", "eps: [8, 8]");
    ExpectError(
        text, "controller.gains.eps", LineOf(text, "eps: [8, 8]"), {"expected 3 numbers, got 2"});
  }
  // DOB-DSC gains under rb_smc.
  {
    const std::string text = Edited("    l1: [3, 3, 3]", "    K1: [3, 3, 3]");
    ExpectError(text, "controller.gains.K1", LineOf(text, "K1:"), {"unknown key"});
  }
  // An unknown type lists both controllers.
  {
    const std::string text = Edited("type: rb_smc ", "type: rbsmc ");
    ExpectError(text,
                "controller.type",
                LineOf(text, "type: rbsmc"),
                {"unknown controller 'rbsmc'", "dob_dsc, rb_smc"});
  }
  // `options` belongs to rb_smc only.
  {
    std::string text = ReadText(PaperFile());
    const std::size_t at = text.find("simulation:\n");
    ASSERT_NE(at, std::string::npos);
    text.insert(at, "  options: {switching: tanh}\n");
    ExpectError(text, "controller.options", LineOf(text, "  options: {switching"), {"unknown key"});
  }
}

}  // namespace
}  // namespace quadtune::problem

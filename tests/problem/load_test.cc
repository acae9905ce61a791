// The problem-file loader and writer on good input: problems/ha_park_2022.yaml is exactly the
// paper's problem (compared with the independent builders of tests/test_utils/paper_problem.h),
// and SaveProblemString/SaveGainsString round-trip through the loader for every file in
// problems/ and for problems and gains built at random.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "common/errors.h"
#include "control/dob_dsc_controller.h"
#include "integration/quadtune_process.h"
#include "problem/problem.h"
#include "problem/yaml_reader.h"
#include "test_utils/paper_problem.h"

namespace quadtune::problem {
namespace {

/// The InputError message of loading `text` as `file`, or "(loaded)".
std::string LoadMessage(const std::string& text, const std::string& file) {
  try {
    (void)LoadProblemString(text, file);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(loaded)";
}

namespace fs = std::filesystem;
using quadtune::testing::ReadText;
using quadtune::testing::SourceDir;

constexpr double kPi = std::numbers::pi;

fs::path PaperFile() { return SourceDir() / "problems" / "ha_park_2022.yaml"; }

Problem LoadPaper() { return LoadProblemFile(PaperFile().string()); }

/// |a - b| <= 1e-15 relative to the larger of |a|, |b| and `scale` (the size of the quantity,
/// so that a value that crosses zero is compared with the size of the signal, not with 0).
::testing::AssertionResult Near15(const char* a_expr, const char* b_expr, const char* /*s*/,
                                  double a, double b, double scale) {
  const double tol = 1e-15 * std::max({std::abs(a), std::abs(b), std::abs(scale)});
  if (std::abs(a - b) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << a_expr << " = " << a << " and " << b_expr << " = " << b << " differ by "
         << std::abs(a - b) << " > " << tol;
}
#define EXPECT_NEAR15(a, b, scale) EXPECT_PRED_FORMAT3(Near15, a, b, scale)

void ExpectSignalsNear(const scenario::SinusoidSignal& got, const scenario::SinusoidSignal& want,
                       const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_NEAR15(got.offset, want.offset, 1.0);
  ASSERT_EQ(got.terms.size(), want.terms.size());
  for (std::size_t k = 0; k < got.terms.size(); ++k) {
    EXPECT_NEAR15(got.terms[k].amplitude, want.terms[k].amplitude, 0.0);
    EXPECT_NEAR15(got.terms[k].omega, want.terms[k].omega, 0.0);
    EXPECT_NEAR15(got.terms[k].phase, want.terms[k].phase, 1.0);
  }
}

const std::vector<double>& SampleTimes() {
  static const std::vector<double> t = {0.0, 1e-3, 0.37, 1.0, 2.5, 7.25, 10.0, 19.999,
                                        20.0,  33.3, 45.0, 59.95, 60.0};
  return t;
}

void ExpectScenarioIsPapers(const scenario::Scenario& s, const scenario::Scenario& paper) {
  EXPECT_EQ(s.initial, paper.initial);
  EXPECT_EQ(s.initial.p, Eigen::Vector3d(0.0, -3.0, 1.0));
  EXPECT_EQ(s.mass_scale, 1.0);

  // Reference: the signal parameters, then p_r and psi_r with three derivatives at several t.
  for (int i = 0; i < 3; ++i) {
    ExpectSignalsNear(s.reference.position()[i], paper.reference.position()[i],
                      "reference axis " + std::to_string(i));
  }
  ExpectSignalsNear(s.reference.yaw(), paper.reference.yaw(), "reference yaw");
  const scenario::ReferenceBounds bounds = paper.reference.Bounds();
  for (double t : SampleTimes()) {
    SCOPED_TRACE("reference at t = " + std::to_string(t));
    const scenario::ReferenceSample a = s.reference.Sample(t), b = paper.reference.Sample(t);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR15(a.p[i], b.p[i], bounds.p[0]);
      EXPECT_NEAR15(a.v[i], b.v[i], bounds.p[1]);
      EXPECT_NEAR15(a.a[i], b.a[i], bounds.p[2]);
      EXPECT_NEAR15(a.j[i], b.j[i], bounds.p[3]);
    }
    EXPECT_NEAR15(a.psi, b.psi, bounds.psi[0]);
    EXPECT_EQ(a.psi_dot, 0.0);
    EXPECT_EQ(a.psi_ddot, 0.0);
    EXPECT_EQ(a.psi_dddot, 0.0);
  }
  // The paper's trajectory in closed form, at a few times.
  for (double t : {0.0, 3.0, 17.5, 60.0}) {
    const scenario::ReferenceSample a = s.reference.Sample(t);
    EXPECT_NEAR15(a.p[0], 5.0 * std::cos(kPi * t / 10.0), 5.0);
    EXPECT_NEAR15(a.p[1], 4.0 * std::sin(kPi * t / 10.0), 4.0);
    EXPECT_NEAR15(a.p[2], 5.0 * std::sin(kPi * t / 60.0), 5.0);
    EXPECT_NEAR15(a.psi, kPi / 4.0, 1.0);
  }

  // Disturbances: d constant [2.5, 1.25, 2]; tau_d = [sin 8 pi t / Jxx, sin pi t / Jyy,
  // cos 4 pi t / Jzz] / sqrt(3).
  for (int i = 0; i < 3; ++i) {
    ExpectSignalsNear(s.d.axes[i], paper.d.axes[i], "d axis " + std::to_string(i));
    ExpectSignalsNear(s.tau_d.axes[i], paper.tau_d.axes[i], "tau_d axis " + std::to_string(i));
  }
  EXPECT_TRUE(s.d.steps.empty());
  EXPECT_TRUE(s.tau_d.steps.empty());
  const Eigen::Vector3d J(0.082, 0.0845, 0.1377);
  const double k = 1.0 / std::sqrt(3.0);
  for (double t : SampleTimes()) {
    SCOPED_TRACE("disturbances at t = " + std::to_string(t));
    const Eigen::Vector3d d = s.d.Value(t), dp = paper.d.Value(t);
    const Eigen::Vector3d tau = s.tau_d.Value(t), taup = paper.tau_d.Value(t);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR15(d[i], dp[i], 1.0);
      EXPECT_NEAR15(tau[i], taup[i], k / J[i]);
    }
    EXPECT_NEAR15(d[0], 2.5, 1.0);
    EXPECT_NEAR15(d[1], 1.25, 1.0);
    EXPECT_NEAR15(d[2], 2.0, 1.0);
    // Closed form: the argument 8 pi t is large at t = 60, so compare at 1e-13 here.
    EXPECT_NEAR(tau[0], k / J[0] * std::sin(8.0 * kPi * t), 1e-13 * k / J[0]);
    EXPECT_NEAR(tau[1], k / J[1] * std::sin(kPi * t), 1e-13 * k / J[1]);
    EXPECT_NEAR(tau[2], k / J[2] * std::cos(4.0 * kPi * t), 1e-13 * k / J[2]);
  }
  EXPECT_NEAR15(s.d.DerivativeBound(), paper.d.DerivativeBound(), 1.0);
  EXPECT_NEAR15(s.tau_d.DerivativeBound(), paper.tau_d.DerivativeBound(), 1.0);
}

TEST(ProblemPaperFile, AirframeIsSection4) {
  const Problem p = LoadPaper();
  const model::Airframe want = quadtune::testing::PaperAirframe();
  EXPECT_EQ(p.airframe.m, 4.34);
  EXPECT_EQ(p.airframe.J, Eigen::Vector3d(0.082, 0.0845, 0.1377));
  EXPECT_EQ(p.airframe.g, 9.8);
  EXPECT_EQ(p.airframe, want);
}

TEST(ProblemPaperFile, GainsAreSection4) {
  const Problem p = LoadPaper();
  EXPECT_EQ(p.controller.type, "dob_dsc");
  EXPECT_EQ(p.controller.dob_dsc, control::DobDscGains::HaPark2022());
  const control::DobDscGains& g = p.controller.dob_dsc;
  EXPECT_EQ(g.K1, Eigen::Vector3d::Constant(3.0));
  EXPECT_EQ(g.K2, Eigen::Vector3d::Constant(5.0));
  EXPECT_EQ(g.K3, Eigen::Vector3d::Constant(5.0));
  EXPECT_EQ(g.L1, Eigen::Vector3d::Constant(10.0));
  EXPECT_EQ(g.L2, Eigen::Vector3d::Constant(10.0));
  EXPECT_EQ(g.Gamma_p, Eigen::Vector3d::Constant(1.0));
  EXPECT_EQ(g.Gamma1, Eigen::Vector2d::Constant(0.01));
  EXPECT_EQ(g.Gamma2, Eigen::Vector3d::Constant(0.01));
  EXPECT_EQ(g.eps2, 0.5);
}

TEST(ProblemPaperFile, RunSettingsAreSection4AndTheStatedChoices) {
  const Problem p = LoadPaper();
  EXPECT_EQ(p.name, "ha_park_2022");
  EXPECT_EQ(p.source_file, PaperFile().string());
  EXPECT_EQ(p.simulation.duration, 60.0);
  EXPECT_EQ(p.simulation.loop, sim::LoopType::kContinuous);
  EXPECT_EQ(p.simulation.integrator, sim::IntegratorType::kRk4);
  EXPECT_EQ(p.simulation.step, 0.001);
  EXPECT_EQ(p.simulation.sample_period, 0.001);
  EXPECT_NEAR15(p.simulation.tilt_limit, 85.0 * kPi / 180.0, 1.0);
  EXPECT_EQ(p.simulation.position_error_limit, 100.0);
  EXPECT_TRUE(p.simulation.Validate().empty());
  EXPECT_EQ(p.metrics.t_ss, 20.0);
  EXPECT_EQ(p.metrics.settling_band, 0.05);
  EXPECT_EQ(p.output.trace_period, 0.05);
  ASSERT_EQ(p.scenarios.size(), 2u);
  EXPECT_EQ(p.scenarios[0].name, "nominal");
  EXPECT_EQ(p.scenarios[1].name, "noise");
}

TEST(ProblemPaperFile, NominalScenarioIsSection4) {
  const Problem p = LoadPaper();
  ASSERT_FALSE(p.scenarios.empty());
  const scenario::Scenario& s = p.scenarios[0];
  const scenario::Scenario paper = quadtune::testing::PaperScenario();
  EXPECT_EQ(s.name, paper.name);
  EXPECT_FALSE(s.noise.enabled());
  EXPECT_EQ(s.noise, paper.noise);
  ExpectScenarioIsPapers(s, paper);
}

TEST(ProblemPaperFile, NoiseScenarioIsNominalPlusFigure6Noise) {
  const Problem p = LoadPaper();
  ASSERT_EQ(p.scenarios.size(), 2u);
  const scenario::Scenario& s = p.scenarios[1];
  EXPECT_EQ(s.noise.q_variance, 0.001);
  EXPECT_EQ(s.noise.q_dot_variance, 0.001);
  EXPECT_EQ(s.noise.seed, 1u);
  ExpectScenarioIsPapers(s, quadtune::testing::PaperScenario());
}

TEST(ProblemPaperFile, UnstatedChoicesAreWrittenOutWithAComment) {
  // Issue 2, item 8: zero initial velocities, angles and rates and psi(0) = 0 are written out.
  const std::string text = ReadText(PaperFile());
  for (const char* line : {"p_dot: [0, 0, 0]", "q: [0, 0, 0]", "q_dot: [0, 0, 0]"}) {
    const std::size_t at = text.find(line);
    ASSERT_NE(at, std::string::npos) << line;
    const std::size_t eol = text.find('\n', at);
    EXPECT_NE(text.substr(at, eol - at).find("UNSTATED"), std::string::npos)
        << "no UNSTATED comment on the line of '" << line << "'";
  }
  EXPECT_NE(text.find("psi(0) = 0"), std::string::npos);
}

// ------------------------------------------------------------------------------------------------
// Round trips.

std::vector<fs::path> ProblemFiles() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(SourceDir() / "problems")) {
    if (e.is_regular_file() && (e.path().extension() == ".yaml" || e.path().extension() == ".yml")) {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The resolved problems committed beside the reports (reports/**/problem.yaml and the
// *_problem.yaml of Section 4) are what a reader re-runs and `quadtune report` re-reads: a key
// renamed in the format must be renamed in them too.
TEST(ProblemLoad, EveryProblemCommittedWithAReportLoads) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(SourceDir() / "reports")) {
    const std::string name = e.path().filename().string();
    const bool problem = name == "problem.yaml" || name == "nominal.yaml" ||
                         (name.size() > 13 && name.substr(name.size() - 13) == "_problem.yaml");
    if (!e.is_regular_file() || !problem) continue;
    ++n;
    try {
      (void)LoadProblemFile(e.path().string());
    } catch (const InputError& err) {
      ADD_FAILURE() << err.what();
    }
  }
  EXPECT_GE(n, 5) << "the committed reports hold resolved problems (Section 4, quadratic)";
}

/// Save, load, compare; and saving again gives the same text (the writer is at a fixed point).
void ExpectRoundTrip(const Problem& p, const std::string& what) {
  SCOPED_TRACE(what);
  const std::string text = SaveProblemString(p);
  Problem q;
  try {
    q = LoadProblemString(text, what + " (resaved)");
  } catch (const InputError& e) {
    FAIL() << "the saved problem does not load:\n" << e.what() << "\n--- saved ---\n" << text;
  }
  EXPECT_TRUE(q == p) << "the saved problem loads to a different Problem\n--- saved ---\n"
                      << text << "--- saved again ---\n"
                      << SaveProblemString(q);
  EXPECT_EQ(SaveProblemString(q), text);
}

TEST(ProblemRoundTrip, EveryFileInProblemsDirectory) {
  const std::vector<fs::path> files = ProblemFiles();
  ASSERT_FALSE(files.empty()) << "no problems/*.yaml";
  for (const fs::path& f : files) {
    Problem p;
    try {
      p = LoadProblemFile(f.string());
    } catch (const InputError& e) {
      ADD_FAILURE() << f << " does not load:\n" << e.what();
      continue;
    }
    ExpectRoundTrip(p, f.filename().string());
  }
  std::printf("round trip: %zu problem file(s) in problems/\n", files.size());
}

/// A valid problem that uses every kind of reference, disturbance term and option.
constexpr const char* kEverything = R"(schema_version: 1
name: "every_kind.of-thing"
description: "every kind: of \"thing\"; line one\nline two # not a comment, back\\slash, unicode: \u00e9\u00e8 \u03c0"
airframe: {mass: 1.5, inertia: [0.01, 0.012, 0.02], gravity: 9.81, arm_length: 0.2,
           lift_coefficient: 1.1e-5, drag_coefficient: 1.7e-7, rotor_speed_max: 1200}
controller:
  type: dob_dsc
  gains: {K1: [1.5, 2, 2.5], K2: [4, 4.5, 5], K3: [6, 7, 8], L1: [9, 10, 11], L2: [12, 13, 14],
          Gamma_p: [0.5, 0.75, 1], Gamma1: [0.02, 0.03], Gamma2: [0.01, 0.02, 0.03], eps2: 0.25}
simulation: {duration: 12, loop: sampled, integrator: dopri5, step: 0.002, rtol: 1e-7,
             atol: 1e-9, max_step: 0.01, control_rate_hz: 250, sample_period: 0.004,
             noise_period: 0.004, tilt_limit_deg: 60, position_error_limit: 25, max_steps: 123456}
metrics: {steady_state_from: 3.5, settling_band: 0.02}
output: {trace_period: 0.02}
scenarios:
  - name: hover
    reference: {type: setpoint, position: [1, -2, 3], yaw: 0.3}
    initial_state: {p: [0.1, 0.2, 0.3], p_dot: [0.01, 0.02, 0.03], q_deg: [5, -10, 15],
                    q_dot: [0.1, -0.2, 0.3]}
    force_disturbance:
      constant: [0.1, -0.2, 0.3]
      steps: [{time: 2, rise_time: 0.5, value: [1, 0, -1]}, {time: 4, value: [0, 0.5, 0]}]
    torque_disturbance:
      sinusoids:
        - {axis: x, amplitude_rad_s2: 2, frequency_hz: 1.5, phase: 0.1}
        - {axis: z, amplitude_Nm: 0.03, omega: 7, phase_deg: -30}
    noise: {q_variance_rad2: 1e-4, q_dot_variance_rad2_s2: 2e-4, seed: 18446744073709551}
    mass_scale: 1.2
  - name: circle
    reference: {type: circle, center: [0, 0, 2], radius: 1.5, omega: 0.7, yaw: -0.5}
    initial_state: {p: [1.5, 0, 2], p_dot: [0, 0, 0], q: [0, 0, 0.1], q_dot: [0, 0, 0]}
    force_disturbance: {}
    torque_disturbance: {constant_rad_s2: [0.01, 0.02, 0.03]}
  - name: eight
    reference: {type: lissajous, center: [0, 0, 1], amplitude: [2, 1, 0], omega: [0.5, 1, 0],
                phase_deg: [0, 90, 0], yaw: 0}
    initial_state: {p: [0, 1, 1], p_dot: [0, 0, 0], q: [0, 0, 0], q_dot: [0, 0, 0]}
    force_disturbance: {sinusoids: [{axis: y, amplitude: 0.3, omega_over_pi: 0.25}]}
    torque_disturbance: {constant_Nm: [0.001, 0, -0.002]}
  - name: paper
    reference: {type: ha_park_2022}
    initial_state: {p: [0, -3, 1], p_dot: [0, 0, 0], q: [0, 0, 0], q_dot: [0, 0, 0]}
    force_disturbance: {}
    torque_disturbance: {}
  - name: sines
    reference:
      type: sinusoids
      x: {offset: 1, terms: [{amplitude: 0.5, omega: 2}, {amplitude: 0.25, omega: 3, phase: 1}]}
      y: {terms: []}
      z: {offset: 2}
      psi: {terms: [{amplitude: 0.1, frequency_hz: 0.2, phase_deg: 45}]}
    initial_state: {p: [1, 0, 2], p_dot: [0, 0, 0], q: [0, 0, 0], q_dot: [0, 0, 0]}
    force_disturbance: {}
    torque_disturbance: {}
)";

TEST(ProblemRoundTrip, EveryKindOfReferenceDisturbanceAndOption) {
  Problem p;
  try {
    p = LoadProblemString(kEverything, "everything.yaml");
  } catch (const InputError& e) {
    FAIL() << e.what();
  }
  // Spot checks that the loader read what the text says (units converted).
  EXPECT_EQ(p.name, "every_kind.of-thing");
  EXPECT_EQ(p.description.rfind("every kind: of \"thing\"; line one\n", 0), 0u) << p.description;
  EXPECT_NE(p.description.find("line one\nline two # not"), std::string::npos);
  EXPECT_EQ(p.simulation.loop, sim::LoopType::kSampled);
  EXPECT_EQ(p.simulation.integrator, sim::IntegratorType::kDopri5);
  EXPECT_NEAR15(p.simulation.control_period, 1.0 / 250.0, 1.0);
  EXPECT_EQ(p.simulation.max_steps, 123456);
  ASSERT_EQ(p.scenarios.size(), 5u);
  EXPECT_NEAR15(p.scenarios[0].initial.q[1], -10.0 * kPi / 180.0, 1.0);
  EXPECT_NEAR15(p.scenarios[0].tau_d.axes[2].terms.at(0).amplitude, 0.03 / 0.02, 1.0);
  EXPECT_EQ(p.scenarios[0].tau_d.axes[0].terms.at(0).amplitude, 2.0);
  EXPECT_EQ(p.scenarios[1].tau_d.axes[2].offset, 0.03);
  EXPECT_EQ(p.scenarios[2].tau_d.axes[0].offset, 0.001 / 0.01);
  EXPECT_EQ(p.scenarios[2].tau_d.axes[2].offset, -0.002 / 0.02);
  EXPECT_NEAR15(p.scenarios[0].tau_d.axes[0].terms.at(0).omega, 2.0 * kPi * 1.5, 1.0);
  EXPECT_EQ(p.scenarios[0].noise.seed, 18446744073709551u);
  EXPECT_EQ(p.scenarios[0].d.steps.size(), 2u);
  EXPECT_EQ(p.scenarios[0].mass_scale, 1.2);
  EXPECT_EQ(p.scenarios[3].reference, scenario::Reference::HaPark2022());
  ExpectRoundTrip(p, "everything.yaml");
}

TEST(ProblemRoundTrip, StringsWithControlCharacters) {
  Problem p = LoadPaper();
  // Names are restricted (ProblemLoad.NamesAreRestrictedToASafeSet); free text is the
  // description's.
  p.name = "dots.dashes-and_underscores.9";
  p.description = "tab\there, quote \" and backslash \\ and a ' single; "
                  "  leading blanks, # hash, : colon, - dash, [brackets] {braces}, &anchor *alias";
  p.scenarios[0].name = "name.with-dots_9";
  ExpectRoundTrip(p, "strings");
}

TEST(ProblemRoundTrip, CarriageReturnInDescription) {
  // A raw line break inside a double-quoted YAML scalar is folded into a space when read, so
  // Quote() in src/problem/save.cc must escape '\r' as it does '\n'.
  Problem p = LoadPaper();
  p.description = "windows\r\nline";
  const Problem q = LoadProblemString(SaveProblemString(p), "cr.yaml");
  EXPECT_EQ(q.description, p.description);
  EXPECT_TRUE(q == p);
  ExpectRoundTrip(p, "cr");
}

TEST(ProblemRoundTrip, EveryControlCharacterInStrings) {
  Problem p = LoadPaper();
  std::string all;
  for (int c = 1; c < 0x20; ++c) all += static_cast<char>(c);
  all += '\x7F';
  p.description = "controls: " + all + " end; bell\a and escape\x1B";
  ExpectRoundTrip(p, "control characters");
}

// Names become file names and labels: anything outside letters, digits, '_', '-', '.' (or a
// leading '.' / '-', or more than 100) is refused at load with the key; non-UTF-8 text in any
// string is refused with its byte.
TEST(ProblemLoad, NamesAreRestrictedToASafeSetAndTextIsUtf8) {
  const std::string text = SaveProblemString(LoadPaper());
  auto message = [](const std::string& t) { return LoadMessage(t, "names.yaml"); };
  auto with_scenario_name = [&](const std::string& name) {
    std::string t = text;
    const std::string key = "  - name: ";
    const std::size_t at = t.find(key);
    EXPECT_NE(at, std::string::npos);
    const std::size_t end = t.find('\n', at);
    t.replace(at, end - at, key + name);
    return t;
  };
  for (const std::string& bad : std::vector<std::string>{"\"../evil\"", "\"a/b\"", "\".hidden\"", "\"-rf\"", "\"two words\"",
                                "\"\"", std::string("\"") + std::string(101, 'x') + "\""}) {
    const std::string m = message(with_scenario_name(bad));
    EXPECT_NE(m.find("scenarios[0].name"), std::string::npos) << bad << ": " << m;
    EXPECT_NE(m.find("names become file names"), std::string::npos) << m;
  }
  EXPECT_EQ(message(with_scenario_name("ok.name-1_b")), "(loaded)");
  std::string t = text;
  const std::size_t at = t.find("name: ");
  t.insert(at + 6, "bad/");
  EXPECT_NE(message(t).find("names.yaml:"), std::string::npos) << message(t);
  std::string latin1 = text;
  const std::size_t d = latin1.find("description: ");
  ASSERT_NE(d, std::string::npos);
  latin1.insert(d + 13, "\"caf\xE9\" #");
  const std::string m = message(latin1);
  EXPECT_NE(m.find("UTF-8"), std::string::npos) << m;
  EXPECT_NE(m.find("0xE9"), std::string::npos) << m;
  EXPECT_NE(m.find("description"), std::string::npos) << m;
}

TEST(ProblemRoundTrip, TiltLimitGivenInDecimalDegrees) {
  // tilt_limit is stored in radians (deg * pi / 180) and written back as degrees
  // (rad * 180 / pi): for some decimal degrees, e.g. 34.5, the second conversion does not give
  // back the same double, so the resolved problem is 1 ulp off.
  std::string text = ReadText(PaperFile());
  const std::string from = "tilt_limit_deg: 85", to = "tilt_limit_deg: 34.5";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), to);
  const Problem p = LoadProblemString(text, "tilt.yaml");
  const Problem q = LoadProblemString(SaveProblemString(p), "tilt (resaved)");
  EXPECT_EQ(q.simulation.tilt_limit, p.simulation.tilt_limit);
  EXPECT_TRUE(q == p);
  // And the value is written as the user would: the shortest decimal that loads back exactly.
  EXPECT_NE(SaveProblemString(p).find("tilt_limit_deg: 34.5\n"), std::string::npos);
}

TEST(ProblemRoundTrip, EveryTenthOfADegreeOfTiltAndEveryWholeHertzOfControlRate) {
  // The saver writes tilt_limit (radians) as degrees and control_period (seconds) as a rate in
  // Hz: both are conversions that the loader undoes with its own rounding, so each decimal input
  // must come back as exactly the same double (not 1 ulp off).
  const Problem p = LoadPaper();
  for (int tenths = 1; tenths < 900; ++tenths) {
    std::string text = SaveProblemString(p);
    const std::string tilt = "tilt_limit_deg: " + std::to_string(tenths / 10) + "." +
                             std::to_string(tenths % 10);
    const std::size_t at = text.find("tilt_limit_deg: ");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, text.find('\n', at) - at, tilt);
    const Problem loaded = LoadProblemString(text, "tilt.yaml");
    const Problem back = LoadProblemString(SaveProblemString(loaded), "tilt (resaved)");
    ASSERT_EQ(back.simulation.tilt_limit, loaded.simulation.tilt_limit) << tilt;
  }
  // From 40 Hz, the least rate the loader allows against the paper's 4 Hz torque disturbance.
  for (int hz = 40; hz <= 5000; hz += 7) {
    Problem q = p;
    q.simulation.loop = sim::LoopType::kSampled;
    q.simulation.duration = 1.0;  // a whole number of control periods for every rate below
    q.simulation.sample_period = 1.0;
    q.metrics.t_ss = 0.5;
    q.output.trace_period = 1.0;
    q.simulation.control_period = 1.0 / hz;
    const Problem back = LoadProblemString(SaveProblemString(q), "rate.yaml");
    ASSERT_EQ(back.simulation.control_period, q.simulation.control_period) << hz << " Hz";
  }
}

TEST(ProblemRoundTrip, NoiseSeedAbove2To63) {
  // MeasurementNoise::seed is a std::uint64_t and SaveProblemString writes it in full, but the
  // loader reads it with strtoll, so a seed >= 2^63 is written and then refused.
  Problem p = LoadPaper();
  p.scenarios[1].noise.seed = 18446744073709551557u;  // the largest prime below 2^64
  const std::string text = SaveProblemString(p);
  ASSERT_NE(text.find("seed: 18446744073709551557"), std::string::npos);
  try {
    EXPECT_TRUE(LoadProblemString(text, "seed.yaml") == p);
  } catch (const InputError& e) {
    FAIL() << "a std::uint64_t seed >= 2^63 that SaveProblemString wrote does not load back:\n"
           << e.what();
  }
  // The certify and tuning seeds are std::uint64_t too.
  p = LoadProblemFile((SourceDir() / "problems" / "ha_park_2022_tune.yaml").string());
  ASSERT_TRUE(p.tuning.present);
  p.tuning.tuner.seed = 18446744073709551615u;  // 2^64 - 1
  p.certify.seed = 9223372036854775808u;        // 2^63
  ExpectRoundTrip(p, "seeds");
}

/// Draws every number of a problem at random (valid ranges), keeping the paper's structure.
class ProblemRoundTripRandom : public ::testing::Test {
 protected:
  std::mt19937_64 rng{20240611};
  double U(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  Eigen::Vector3d U3(double lo, double hi) { return {U(lo, hi), U(lo, hi), U(lo, hi)}; }
  control::DobDscGains RandomGains() {
    control::DobDscGains g;
    g.K1 = U3(0.1, 20);
    g.K2 = U3(0.1, 20);
    g.K3 = U3(0.1, 20);
    g.L1 = U3(0.1, 50);
    g.L2 = U3(0.1, 50);
    g.Gamma_p = U3(0.01, 5);
    g.Gamma1 = {U(1e-4, 0.1), U(1e-4, 0.1)};
    g.Gamma2 = U3(1e-4, 0.1);
    g.eps2 = U(1e-3, 5);
    return g;
  }
  scenario::SinusoidSignal RandomSignal(int terms) {
    scenario::SinusoidSignal s;
    s.offset = U(-3, 3);
    for (int k = 0; k < terms; ++k) s.terms.push_back({U(-2, 2), U(0, 30), U(-kPi, kPi)});
    return s;
  }
};

TEST_F(ProblemRoundTripRandom, SaveLoadIsTheIdentity) {
  const Problem paper = LoadPaper();
  for (int trial = 0; trial < 100; ++trial) {
    Problem p = paper;
    p.name = "random_" + std::to_string(trial);
    p.airframe.m = U(0.2, 10);
    p.airframe.J = U3(1e-3, 1);
    p.airframe.g = U(9, 10);
    p.airframe.l = U(0.05, 1);
    p.airframe.b = U(1e-6, 1e-4);
    p.airframe.c = U(1e-9, 1e-6);
    p.airframe.w_max = 10.0 * std::sqrt(p.airframe.m * p.airframe.g / (4.0 * p.airframe.b));
    p.controller.dob_dsc = RandomGains();
    p.simulation.rtol = U(1e-10, 1e-3);
    p.simulation.atol = U(1e-12, 1e-6);
    p.simulation.max_step = U(1e-3, 0.1);
    p.simulation.control_period = 1.0 / U(50, 2000);
    p.simulation.position_error_limit = U(1, 1000);
    p.simulation.max_steps = static_cast<std::int64_t>(U(1, 1e9));
    p.metrics.t_ss = U(0, 59);
    p.metrics.settling_band = U(1e-3, 1);
    for (scenario::Scenario& s : p.scenarios) {
      s.initial.p = U3(-10, 10);
      s.initial.p_dot = U3(-1, 1);
      s.initial.q = U3(-1.5, 1.5);
      s.initial.q_dot = U3(-1, 1);
      s.reference = scenario::Reference({RandomSignal(1), RandomSignal(2), RandomSignal(0)},
                                        RandomSignal(1), "sinusoids");
      for (int i = 0; i < 3; ++i) {
        s.d.axes[i] = RandomSignal(trial % 3);
        s.tau_d.axes[i] = RandomSignal(1);
      }
      s.d.steps = {{U(0, 60), U(0, 2), U3(-1, 1)}};
      s.noise = {U(0, 1e-2), U(0, 1e-2), rng()};  // the whole std::uint64_t range
      s.mass_scale = U(0.5, 2);
    }
    ASSERT_TRUE(p.airframe.Validate().empty());
    ASSERT_TRUE(p.controller.dob_dsc.Validate().empty());
    ExpectRoundTrip(p, "random problem " + std::to_string(trial));
    if (HasFailure()) break;
  }
}

TEST(ProblemGainsFile, PaperGainsRoundTrip) {
  ControllerSpec c;
  c.dob_dsc = control::DobDscGains::HaPark2022();
  const ControllerSpec back = LoadGainsString(SaveGainsString(c), "gains.yaml");
  EXPECT_EQ(back, c);
  EXPECT_EQ(back.type, "dob_dsc");
}

TEST_F(ProblemRoundTripRandom, RandomGainsRoundTrip) {
  for (int trial = 0; trial < 200; ++trial) {
    ControllerSpec c;
    c.dob_dsc = RandomGains();
    const std::string text = SaveGainsString(c);
    ControllerSpec back;
    try {
      back = LoadGainsString(text, "gains.yaml");
    } catch (const InputError& e) {
      FAIL() << e.what() << "\n" << text;
    }
    ASSERT_EQ(back, c) << text;
    ASSERT_EQ(SaveGainsString(back), text);
  }
}

TEST(ProblemGainsFile, GainsSectionOfAProblemFileIsAGainsFile) {
  // A gains file has the problem file's controller section; the paper's file, reduced to it,
  // gives the paper's gains.
  const std::string text = "controller:\n  type: dob_dsc\n  gains:\n"
                           "    K1: [3, 3, 3]\n    K2: [5, 5, 5]\n    K3: [5, 5, 5]\n"
                           "    L1: [10, 10, 10]\n    L2: [10, 10, 10]\n    Gamma_p: [1, 1, 1]\n"
                           "    Gamma1: [0.01, 0.01]\n    Gamma2: [0.01, 0.01, 0.01]\n"
                           "    eps2: 0.5\nsource: written by hand\n";
  EXPECT_EQ(LoadGainsString(text).dob_dsc, LoadPaper().controller.dob_dsc);
}

// ------------------------------------------------------------------------------------------------
// Good input in other shapes.

TEST(ProblemLoad, WindowsLineEndingsGiveTheSameProblem) {
  const std::string text = ReadText(PaperFile());
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  EXPECT_TRUE(LoadProblemString(crlf, "crlf.yaml") == LoadPaper());
}

TEST(ProblemLoad, ByteOrderMarkIsAccepted) {
  const std::string text = "\xEF\xBB\xBF" + ReadText(PaperFile());
  EXPECT_TRUE(LoadProblemString(text, "bom.yaml") == LoadPaper());
}

TEST(ProblemLoad, QuotedStringsUnderCrlfAndByteOrderMarkAreClosed) {
  // The loader checks that every quoted scalar has its closing quote (yaml-cpp 0.7 lets one run
  // to the end of the file); escaped quotes, backslashes, a byte-order mark and CRLF line ends
  // must not make a closed one look open.
  const Problem plain = LoadProblemString(kEverything, "everything.yaml");
  std::string crlf;
  for (const char* c = kEverything; *c != '\0'; ++c) {
    if (*c == '\n') crlf += '\r';
    crlf += *c;
  }
  EXPECT_TRUE(LoadProblemString(crlf, "crlf.yaml") == plain);
  EXPECT_TRUE(LoadProblemString("\xEF\xBB\xBF" + crlf, "bom.yaml") == plain);
  std::string single = kEverything;
  const std::size_t from = single.find("description: "), to = single.find('\n', from);
  single.replace(from, to - from, "description: 'it''s \"hover\"'");
  EXPECT_EQ(LoadProblemString(single, "single.yaml").description, "it's \"hover\"");
}

TEST(ProblemLoad, DocumentStartAndEndMarkersOfTheOneDocumentAreAccepted) {
  const std::string text = ReadText(PaperFile());
  EXPECT_TRUE(LoadProblemString("---\n" + text, "start.yaml") == LoadPaper());
  EXPECT_TRUE(LoadProblemString(text + "...\n", "end.yaml") == LoadPaper());
  EXPECT_TRUE(LoadProblemString("# comment\n---\n" + text + "...\n", "both.yaml") == LoadPaper());
}

TEST(ProblemLoad, SampledLoopAt1kHzLoads) {
  // 1 kHz (the paper file's 1 ms sample period) is 250 times the paper's fastest signal (the
  // 4 Hz roll torque disturbance): above the 10 times the loader requires of a sampled loop.
  std::string text = ReadText(PaperFile());
  const std::string from = "loop: continuous", to = "loop: sampled\n  control_rate_hz: 1000";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), to);
  const Problem p = LoadProblemString(text, "sampled.yaml");
  EXPECT_EQ(p.simulation.loop, sim::LoopType::kSampled);
  EXPECT_EQ(p.simulation.control_period, 1.0 / 1000.0);
}

TEST(ProblemLoad, FileAndStringGiveTheSameProblemAndTheFileNameIsUsedInMessages) {
  EXPECT_TRUE(LoadProblemString(ReadText(PaperFile())) == LoadPaper());
  try {
    (void)LoadProblemString("schema_version: 1\n", "in-memory.yaml");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("in-memory.yaml:1:"), std::string::npos) << e.what();
    ASSERT_FALSE(e.errors().empty());
    for (const ValidationError& v : e.errors()) {
      EXPECT_EQ(v.file, "in-memory.yaml");
      EXPECT_GT(v.line, 0) << v.ToString();
      EXPECT_FALSE(v.key_path.empty()) << v.ToString();
      EXPECT_EQ(v.message, "missing required key") << v.ToString();
    }
  }
}

TEST(ProblemLoad, MissingFileIsAnInputErrorNamingIt) {
  const std::string path = (SourceDir() / "problems" / "no_such_problem.yaml").string();
  try {
    (void)LoadProblemFile(path);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
}

TEST(ProblemLoad, EveryErrorOfAFileIsReportedInOneInputError) {
  // Six independent defects in six sections.
  std::string text = ReadText(PaperFile());
  const std::vector<std::pair<std::string, std::string>> edits = {
      {"  mass: 4.34", "  mass: -1"},
      {"    eps2: 0.5", "    eps2: 0"},
      {"  integrator: rk4", "  integrator: euler"},
      {"  settling_band: 0.05", "  settling_band: -1"},
      {"  trace_period: 0.05", "  trace_period: 0.0505"},
      {"      p: [0, -3, 1]", "      p: [0, -3]"}};
  for (const auto& [from, to] : edits) {
    ASSERT_NE(text.find(from), std::string::npos) << from;
    text.replace(text.find(from), from.size(), to);
  }
  try {
    (void)LoadProblemString(text, "six.yaml");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    std::vector<std::string> paths;
    for (const ValidationError& v : e.errors()) paths.push_back(v.key_path);
    for (const char* want : {"airframe.mass", "controller.gains.eps2", "simulation.integrator",
                             "metrics.settling_band", "output.trace_period",
                             "scenarios[0].initial_state.p"}) {
      EXPECT_NE(std::find(paths.begin(), paths.end(), want), paths.end())
          << want << " not among the errors:\n" << e.what();
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos);
    }
    EXPECT_EQ(e.errors().size(), 6u) << e.what();
  }
}

}  // namespace
}  // namespace quadtune::problem

namespace quadtune::problem {
namespace {

// Found by the loader fuzzer (tests/fuzz): yaml-cpp 0.7's LoadAll never returns on a ','
// outside any flow collection -- it reports an empty document without consuming the token,
// forever, until memory runs out. The loader must answer with a syntax error at once.
TEST(ProblemFuzzRegression, CommaOutsideAFlowCollectionIsASyntaxErrorNotAHang) {
  for (const char* text : {",", "name: x\n,\n", "a: 1\n, b: 2\n"}) {
    try {
      (void)LoadProblemString(text, "comma.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("comma.yaml:"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace quadtune::problem

namespace quadtune::problem {
namespace {

/// problems/smoke.yaml with its stages list replaced by `replacement`.
std::string SmokeWithout(const std::string& replacement) {
  std::ifstream f(std::string(QUADTUNE_TEST_SOURCE_DIR) + "/problems/smoke.yaml");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const std::size_t a = text.find("  stages:\n");
  const std::size_t b = text.find("\nscenarios:\n");
  EXPECT_NE(a, std::string::npos);
  return text.substr(0, a) + replacement + text.substr(b + 1);
}

// Without stages the tuning section runs the default search: tune::DefaultStages of
// `evaluations` (500 when absent) and the number of tuned parameters (8 in smoke.yaml); the
// resolved problem writes the stages out and loads back to the same options.
TEST(ProblemTuning, NoStagesMeansTheDefaultSearch) {
  const Problem a = LoadProblemString(SmokeWithout(""), "smoke_default.yaml");
  EXPECT_EQ(a.tuning.tuner.stages, tune::DefaultStages(tune::kDefaultEvaluations, 8));
  const Problem b = LoadProblemString(SmokeWithout("  evaluations: 120\n"), "smoke_120.yaml");
  EXPECT_EQ(b.tuning.tuner.stages, tune::DefaultStages(120, 8));
  const Problem c = LoadProblemString(SaveProblemString(b), "resaved.yaml");
  EXPECT_EQ(c.tuning.tuner, b.tuning.tuner);
}

// tuning.certificate: quadratic with its search budget loads, saves and loads back equal; the
// budget is range-checked at full width and needs the quadratic goal; an unknown certificate
// names the three it accepts.
TEST(ProblemTuning, QuadraticCertificateGoalAndItsSearchBudget) {
  const Problem a = LoadProblemString(SmokeWithout("  certificate: quadratic\n  certificate_search: 120\n"),
                                      "smoke_quadratic.yaml");
  ASSERT_TRUE(a.tuning.certificate.has_value());
  EXPECT_EQ(a.tuning.certificate->theorem, certify::Theorem::kQuadratic);
  EXPECT_EQ(a.tuning.certificate->search, 120);
  const Problem b = LoadProblemString(SaveProblemString(a), "resaved.yaml");
  EXPECT_EQ(b.tuning, a.tuning);
  const Problem c = LoadProblemString(SmokeWithout("  certificate: paper\n"), "smoke_paper.yaml");
  ASSERT_TRUE(c.tuning.certificate.has_value());
  EXPECT_EQ(c.tuning.certificate->theorem, certify::Theorem::kTheorem1);
  EXPECT_EQ(c.tuning.certificate->mode, certify::Mode::kPaper);
  EXPECT_EQ(LoadProblemString(SaveProblemString(c), "resaved.yaml").tuning, c.tuning);
  auto message = [](const std::string& text) { return LoadMessage(text, "bad.yaml"); };
  const std::string wide = message(SmokeWithout("  certificate: quadratic\n  certificate_search: 4294967297\n"));
  EXPECT_NE(wide.find("tuning.certificate_search"), std::string::npos) << wide;
  EXPECT_NE(wide.find("4294967297"), std::string::npos) << wide;
  const std::string orphan = message(SmokeWithout("  certificate: strict\n  certificate_search: 50\n"));
  EXPECT_NE(orphan.find("no such goal"), std::string::npos) << orphan;
  const std::string unknown = message(SmokeWithout("  certificate: lmi\n"));
  EXPECT_NE(unknown.find("'quadratic'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("bad.yaml:"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace quadtune::problem

namespace quadtune::problem {
namespace {

TEST(ProblemRotors, EveryActuationKeyRoundTrips) {
  // An octa with an idle speed and a lag, flown through the rotor chain with a delay in the
  // sampled loop: every new key saved and loaded back to an equal Problem.
  Problem p = LoadProblemFile((SourceDir() / "tests/data/golden/ideal/smoke_sampled_rk4.yaml").string());
  p.airframe.layout = model::RotorLayout::kOctaX;
  p.airframe.w_min = 50.0;
  p.airframe.motor_time_constant = 0.03;
  p.airframe.actuation.model = model::ActuationModel::kRotors;
  p.airframe.actuation.delay = 0.0051;
  ExpectRoundTrip(p, "octa_x with idle, lag and delay");
  // And a custom list with per-rotor values (the preset scalars are unused there, and a file
  // cannot hold them: they stay at their defaults).
  const model::Airframe defaults;
  p.airframe.l = defaults.l;
  p.airframe.b = defaults.b;
  p.airframe.c = defaults.c;
  p.airframe.w_max = defaults.w_max;
  p.airframe.w_min = defaults.w_min;
  p.airframe.motor_time_constant = defaults.motor_time_constant;
  p.airframe.layout = model::RotorLayout::kCustom;
  model::Rotor each;
  each.b = 5e-5;
  each.c = 4e-8;
  each.w_max = 900.0;
  each.w_min = 10.0;
  each.time_constant = 0.02;
  p.airframe.custom_rotors = model::PresetRotors(model::RotorLayout::kHexaX, 0.3, each);
  p.airframe.custom_rotors[1].w_max = 950.0;
  ExpectRoundTrip(p, "custom hexa");
}

TEST(ProblemRotors, IdealProblemsSaveWithoutTheNewKeys) {
  // The paper's plant saves to the bytes it saved before the rotor chain existed.
  const Problem p = LoadProblemFile((SourceDir() / "problems/ha_park_2022.yaml").string());
  const std::string text = SaveProblemString(p);
  for (const char* key : {"layout:", "rotor_speed_min:", "motor_time_constant:", "actuation:"}) {
    EXPECT_EQ(text.find(key), std::string::npos) << key;
  }
}

}  // namespace
}  // namespace quadtune::problem

namespace quadtune::problem {
namespace {

TEST(ProblemSave, NumbersAreWrittenInTheirShortestFormThatReadsBackExactly) {
  // What a user wrote comes back as written (issue: check printed 4.3399999999999999).
  EXPECT_EQ(internal::ShortestRoundTrip(4.34), "4.34");
  EXPECT_EQ(internal::ShortestRoundTrip(0.1), "0.1");
  EXPECT_EQ(internal::ShortestRoundTrip(900), "900");  // not 9e+02
  EXPECT_EQ(internal::ShortestRoundTrip(20000000), "20000000");
  EXPECT_EQ(internal::ShortestRoundTrip(1e-5), "1e-05");
  EXPECT_EQ(internal::ShortestRoundTrip(0.0), "0");
  EXPECT_EQ(internal::ShortestRoundTrip(-2.5), "-2.5");
  // A number that needs all 17 digits keeps them, and every double reads back bit for bit.
  EXPECT_EQ(std::strtod(internal::ShortestRoundTrip(0.1 + 0.2).c_str(), nullptr), 0.1 + 0.2);
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  for (int i = 0; i < 20000; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    double v;
    std::memcpy(&v, &x, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string s = internal::ShortestRoundTrip(v);
    ASSERT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
    ASSERT_LE(s.size(), 24u) << s;
  }
  // The resolved problem loads back equal, and is shorter than at 17 digits throughout.
  const Problem p = LoadProblemFile("problems/smoke.yaml");
  const std::string saved = SaveProblemString(p);
  EXPECT_EQ(LoadProblemString(saved, "saved.yaml"), p);
  EXPECT_NE(saved.find("mass: 4.34\n"), std::string::npos) << saved;
}


TEST(ProblemSave, ABoxBelowTheStructuralConditionsIsRefusedAtLoadOnceWithItsLine) {
  // check accepted it and tune refused it, once per entry, without a line (issue).
  std::string text = ReadText("problems/smoke.yaml");
  const std::string from = "K1: {min: 0.6, max: 20, scale: log, tie: all}";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "K1: {min: 0.3, max: 20, scale: log, tie: all}");
  try {
    (void)LoadProblemString(text, "box.yaml");
    FAIL() << "loaded";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("box.yaml:"), std::string::npos) << m;
    EXPECT_NE(m.find("tuning.gains.K1.min: Theorem 1 needs K1 > 1/2"), std::string::npos) << m;
    EXPECT_NE(m.find("admits 0.3 for entries 0, 1, 2"), std::string::npos) << m;
    EXPECT_EQ(m.find("entry 1"), std::string::npos) << m;  // one error, not one per entry
  }
}


TEST(ProblemSave, NoiseIsAStandardDeviationInDegreesOrAVarianceWithItsUnitAndOldKeysAreRefused) {
  const std::string base = ReadText("problems/quad_450.yaml");
  const std::string from = "noise: {q_variance_rad2: 1.2e-5, q_dot_variance_rad2_s2: 7.6e-5, seed: 7}";
  ASSERT_NE(base.find(from), std::string::npos);
  auto with = [&](const std::string& noise) {
    std::string t = base;
    t.replace(t.find(from), from.size(), noise);
    return t;
  };
  const Problem p = LoadProblemString(with("noise: {q_std_deg: 0.2, q_dot_std_deg_s: 0.5, seed: 7}"), "n.yaml");
  const double k = std::numbers::pi / 180.0;
  EXPECT_DOUBLE_EQ(p.scenarios[1].noise.q_variance, (0.2 * k) * (0.2 * k));
  EXPECT_DOUBLE_EQ(p.scenarios[1].noise.q_dot_variance, (0.5 * k) * (0.5 * k));
  // Saved in degrees (a short decimal that loads back exactly), and loads back equal.
  const std::string saved = SaveProblemString(p);
  EXPECT_NE(saved.find("q_std_deg: 0.2, q_dot_std_deg_s: 0.5"), std::string::npos) << saved;
  EXPECT_EQ(LoadProblemString(saved, "saved.yaml"), p);
  // The old spelling: refused, with the new one and this value converted (sqrt(1.2e-5) rad).
  std::string m = LoadMessage(with("noise: {q_variance: 1.2e-5, q_dot_variance_rad2_s2: 7.6e-5, seed: 7}"), "old.yaml");
  EXPECT_NE(m.find("noise.q_variance: renamed"), std::string::npos) << m;
  EXPECT_NE(m.find("q_std_deg: 0.19847"), std::string::npos) << m;
  EXPECT_NE(m.find("old.yaml:"), std::string::npos) << m;
  m = LoadMessage(with("noise: {q_std_deg: 0.2, q_variance_rad2: 1e-5, q_dot_std_deg_s: 0.5, seed: 7}"), "both.yaml");
  EXPECT_NE(m.find("not both"), std::string::npos) << m;
  m = LoadMessage(with("noise: {q_dot_std_deg_s: 0.5, seed: 7}"), "none.yaml");
  EXPECT_NE(m.find("expected q_std_deg (the standard deviation in deg) or q_variance_rad2"), std::string::npos) << m;
  m = LoadMessage(with("noise: {q_std_deg: -0.2, q_dot_std_deg_s: 0.5, seed: 7}"), "neg.yaml");
  EXPECT_NE(m.find("expected a standard deviation >= 0"), std::string::npos) << m;
}

// --- torque_disturbance: the unit in the key --------------------------------------------------

/// tests/data/bad_inputs/valid/base.yaml (J = [0.082, 0.0845, 0.1377]) with its
/// torque_disturbance block, the file's last lines, replaced by `block` (and, when given, its
/// force_disturbance block by `force`).
std::string BaseWithTorque(const std::string& block, const std::string& force = "") {
  std::string t = ReadText(SourceDir() / "tests/data/bad_inputs/valid/base.yaml");
  const std::size_t at = t.find("    torque_disturbance:\n");
  EXPECT_NE(at, std::string::npos);
  t = t.substr(0, at) + block;
  if (!force.empty()) {
    const std::string from = "    force_disturbance:\n      constant: [2.5, 1.25, 2]\n";
    EXPECT_NE(t.find(from), std::string::npos);
    t.replace(t.find(from), from.size(), force);
  }
  return t;
}

/// The line (1-based) where `key` first appears in the torque_disturbance block of `text` (or
/// after it), for "file:LINE:" checks.
int LineOf(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key, text.find("    torque_disturbance:"));
  EXPECT_NE(at, std::string::npos) << key;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

TEST(ProblemTorqueDisturbance, EachKeyLoadsInItsUnitAndNewtonMetresAreDividedByTheAxisInertia) {
  const Eigen::Vector3d J(0.082, 0.0845, 0.1377);
  // Angular accelerations are taken as written.
  Problem p = LoadProblemString(BaseWithTorque("    torque_disturbance:\n"
                                               "      constant_rad_s2: [0.1, -0.2, 0.3]\n"
                                               "      sinusoids:\n"
                                               "        - {axis: y, amplitude_rad_s2: 2.5, frequency_hz: 1}\n"),
                                "rad.yaml");
  ASSERT_EQ(p.airframe.J, J);
  const scenario::Disturbance& a = p.scenarios[0].tau_d;
  EXPECT_EQ(a.axes[0].offset, 0.1);
  EXPECT_EQ(a.axes[1].offset, -0.2);
  EXPECT_EQ(a.axes[2].offset, 0.3);
  ASSERT_EQ(a.axes[1].terms.size(), 1u);
  EXPECT_EQ(a.axes[1].terms[0].amplitude, 2.5);
  EXPECT_EQ(a.axes[1].terms[0].omega, 2.0 * kPi);
  EXPECT_TRUE(a.axes[0].terms.empty() && a.axes[2].terms.empty());
  // Torques are divided by J of their axis, exactly as the loader always divided torque_amplitude.
  p = LoadProblemString(BaseWithTorque("    torque_disturbance:\n"
                                       "      constant_Nm: [0.05, -0.05, 0.01]\n"
                                       "      sinusoids:\n"
                                       "        - {axis: x, amplitude_Nm: 0.03, frequency_hz: 3}\n"
                                       "        - {axis: z, amplitude_Nm: 1.5e-4, frequency_hz: 2, phase_deg: 30}\n"),
                        "nm.yaml");
  const scenario::Disturbance& b = p.scenarios[0].tau_d;
  EXPECT_EQ(b.axes[0].offset, 0.05 / J[0]);
  EXPECT_EQ(b.axes[1].offset, -0.05 / J[1]);
  EXPECT_EQ(b.axes[2].offset, 0.01 / J[2]);
  ASSERT_EQ(b.axes[0].terms.size(), 1u);
  ASSERT_EQ(b.axes[2].terms.size(), 1u);
  EXPECT_EQ(b.axes[0].terms[0].amplitude, 0.03 / J[0]);
  EXPECT_EQ(b.axes[2].terms[0].amplitude, 1.5e-4 / J[2]);
  EXPECT_EQ(b.axes[2].terms[0].phase, 30.0 * kPi / 180.0);
  // Both load back from the resolved problem bit for bit (it writes rad/s^2).
  ExpectRoundTrip(p, "nm.yaml");
  const std::string saved = SaveProblemString(p);
  const std::string torque = saved.substr(saved.find("    torque_disturbance:\n"));
  EXPECT_EQ(torque.rfind("    torque_disturbance:\n      constant_rad_s2: [", 0), 0u) << torque;
  EXPECT_NE(torque.find("{axis: x, amplitude_rad_s2: "), std::string::npos) << torque;
  EXPECT_EQ(torque.find("_Nm"), std::string::npos) << torque;
  EXPECT_EQ(saved.find("torque_amplitude"), std::string::npos) << saved;
  // force_disturbance keeps its one unit and its keys.
  EXPECT_NE(saved.find("    force_disturbance:\n      constant: [2.5, 1.25, 2]\n"), std::string::npos) << saved;
}

TEST(ProblemTorqueDisturbance, OldSpellingsAreRefusedWithTheNewSpellingAndTheValueRewritten) {
  struct Case {
    std::string block, key_path, has;
  };
  for (const Case& c : {
           Case{"    torque_disturbance:\n      constant: [0.1, 0, 0]\n",
                "scenarios[0].torque_disturbance.constant: ",
                "torque_disturbance.constant is now constant_rad_s2 (rad/s^2) or constant_Nm (N m, divided by the "
                "axis inertia): write constant_rad_s2: [0.1, 0, 0]"},
           Case{"    torque_disturbance:\n      constant: [1.717, -1.717, 0]\n      sinusoids:\n"
                "        - {axis: x, amplitude_Nm: 0.03, frequency_hz: 3}\n",
                "scenarios[0].torque_disturbance.constant: ", "write constant_rad_s2: [1.717, -1.717, 0]"},
           Case{"    torque_disturbance:\n      sinusoids:\n        - {axis: x, amplitude: 0.01, omega: 0.2}\n",
                "scenarios[0].torque_disturbance.sinusoids[0].amplitude: ",
                "torque_disturbance.sinusoids[0].amplitude is now amplitude_rad_s2 (rad/s^2) or amplitude_Nm (N m, "
                "divided by the axis inertia): write amplitude_rad_s2: 0.01"},
           Case{"    torque_disturbance:\n      sinusoids:\n        - {axis: y, amplitude_rad_s2: 1, omega: 1}\n"
                "        - {axis: z, torque_amplitude: 1.5e-4, frequency_hz: 2}\n",
                "scenarios[0].torque_disturbance.sinusoids[1].torque_amplitude: ",
                "torque_disturbance.sinusoids[1].torque_amplitude is now amplitude_Nm (N m, divided by the axis "
                "inertia): write amplitude_Nm: 1.5e-4"},
           Case{"    torque_disturbance: {constant: [0.01, 0.02, 0.03]}\n",
                "scenarios[0].torque_disturbance.constant: ", "write constant_rad_s2: [0.01, 0.02, 0.03]"},
           // A value that is not a number: still the new spelling, without a value to copy.
           Case{"    torque_disturbance:\n      sinusoids:\n        - {axis: x, amplitude: big, omega: 1}\n",
                "scenarios[0].torque_disturbance.sinusoids[0].amplitude: ",
                "amplitude is now amplitude_rad_s2 (rad/s^2) or amplitude_Nm"}}) {
    SCOPED_TRACE(c.block);
    const std::string text = BaseWithTorque(c.block);
    const std::string m = LoadMessage(text, "old.yaml");
    const std::string old_key = c.key_path.substr(c.key_path.rfind('.') + 1, c.key_path.size() - c.key_path.rfind('.') - 3);
    const int line = LineOf(text, old_key + ":");
    EXPECT_NE(m.find("old.yaml:" + std::to_string(line) + ":"), std::string::npos) << m;
    EXPECT_NE(m.find(c.key_path), std::string::npos) << m;
    EXPECT_NE(m.find(c.has), std::string::npos) << m;
  }
  // The rewritten spelling loads, to what the old one meant.
  const Problem p = LoadProblemString(
      BaseWithTorque("    torque_disturbance:\n      constant_rad_s2: [0.1, 0, 0]\n      sinusoids:\n"
                     "        - {axis: z, amplitude_Nm: 1.5e-4, frequency_hz: 2}\n"),
      "new.yaml");
  EXPECT_EQ(p.scenarios[0].tau_d.axes[0].offset, 0.1);
  EXPECT_EQ(p.scenarios[0].tau_d.axes[2].terms.at(0).amplitude, 1.5e-4 / 0.1377);
  // An old key is neither suggested nor listed for a misspelt key.
  const std::string m = LoadMessage(BaseWithTorque("    torque_disturbance:\n      constant_rad_s: [0.1, 0, 0]\n"),
                                    "typo.yaml");
  EXPECT_NE(m.find("did you mean 'constant_rad_s2'?"), std::string::npos) << m;
  EXPECT_NE(m.find("(valid keys: constant_rad_s2, constant_Nm, sinusoids, steps)"), std::string::npos) << m;
}

TEST(ProblemTorqueDisturbance, BothSpellingsOfOneQuantityOrNeitherAmplitudeAreRefused) {
  std::string text = BaseWithTorque("    torque_disturbance:\n      constant_rad_s2: [0.1, 0, 0]\n"
                                    "      constant_Nm: [0.01, 0, 0]\n");
  std::string m = LoadMessage(text, "both.yaml");
  EXPECT_NE(m.find("both.yaml:" + std::to_string(LineOf(text, "constant_Nm:")) + ":"), std::string::npos) << m;
  EXPECT_NE(m.find("scenarios[0].torque_disturbance.constant_Nm: give constant_rad_s2 (rad/s^2) or constant_Nm "
                   "(N m), not both"),
            std::string::npos)
      << m;
  text = BaseWithTorque("    torque_disturbance:\n      sinusoids:\n"
                        "        - {axis: x, amplitude_rad_s2: 1, amplitude_Nm: 0.1, omega: 1}\n");
  m = LoadMessage(text, "both.yaml");
  EXPECT_NE(m.find("scenarios[0].torque_disturbance.sinusoids[0].amplitude_Nm: give amplitude_rad_s2 (rad/s^2) or "
                   "amplitude_Nm (N m), not both"),
            std::string::npos)
      << m;
  m = LoadMessage(BaseWithTorque("    torque_disturbance:\n      sinusoids:\n        - {axis: x, omega: 1}\n"),
                  "none.yaml");
  EXPECT_NE(m.find("scenarios[0].torque_disturbance.sinusoids[0]: expected exactly one of amplitude_rad_s2 "
                   "[rad/s^2], amplitude_Nm [N m]"),
            std::string::npos)
      << m;
}

TEST(ProblemTorqueDisturbance, TorqueKeysInForceDisturbanceAreRefused) {
  // force_disturbance has one unit (m/s^2) and keeps its keys.
  for (const auto& [force, key] :
       {std::pair{std::string("    force_disturbance:\n      constant_Nm: [1, 0, 0]\n"), std::string("constant_Nm")},
        std::pair{std::string("    force_disturbance:\n      constant_rad_s2: [1, 0, 0]\n"),
                  std::string("constant_rad_s2")},
        std::pair{std::string("    force_disturbance: {sinusoids: [{axis: x, amplitude_Nm: 1, omega: 1}]}\n"),
                  std::string("sinusoids[0].amplitude_Nm")},
        std::pair{std::string("    force_disturbance: {sinusoids: [{axis: x, torque_amplitude: 1, omega: 1}]}\n"),
                  std::string("sinusoids[0].torque_amplitude")}}) {
    const std::string m = LoadMessage(
        BaseWithTorque("    torque_disturbance: {}\n", force), "force.yaml");
    EXPECT_NE(m.find("scenarios[0].force_disturbance." + key + ": "), std::string::npos) << m;
    EXPECT_NE(m.find("is only valid in torque_disturbance"), std::string::npos) << m;
    EXPECT_NE(m.find("m/s^2"), std::string::npos) << m;
  }
}

TEST(ProblemTorqueDisturbance, PaperProblemsLoadToTheNumbersOfTheOldSpelling) {
  // Section 4's tau_d: a torque of 1/sqrt(3) N m per axis divided by that axis' inertia, as the
  // old torque_amplitude gave it (the same division, so the same doubles: the golden traces of
  // these files did not change).
  const double tau = 0.5773502691896258;
  const Eigen::Vector3d J(0.082, 0.0845, 0.1377);
  const double omega[3] = {8.0 * kPi, 1.0 * kPi, 4.0 * kPi};
  const double phase[3] = {0.0, 0.0, 90.0 * kPi / 180.0};
  for (const char* file : {"ha_park_2022.yaml", "ha_park_2022_rbsmc.yaml", "ha_park_2022_tune.yaml"}) {
    SCOPED_TRACE(file);
    const Problem p = LoadProblemFile((SourceDir() / "problems" / file).string());
    ASSERT_EQ(p.airframe.J, J);
    ASSERT_FALSE(p.scenarios.empty());
    for (const scenario::Scenario& s : p.scenarios) {
      SCOPED_TRACE(s.name);
      EXPECT_TRUE(s.tau_d.steps.empty());
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(s.tau_d.axes[i].offset, 0.0);
        ASSERT_EQ(s.tau_d.axes[i].terms.size(), 1u);
        EXPECT_EQ(s.tau_d.axes[i].terms[0].amplitude, tau / J[i]);
        EXPECT_EQ(s.tau_d.axes[i].terms[0].omega, omega[i]);
        EXPECT_EQ(s.tau_d.axes[i].terms[0].phase, phase[i]);
      }
      // And the independent builder of the paper's scenario agrees (to rounding).
      for (int i = 0; i < 3; ++i) {
        ExpectSignalsNear(s.tau_d.axes[i], quadtune::testing::PaperScenario().tau_d.axes[i], "tau_d");
      }
    }
  }
  // The other problems with constants in rad/s^2: the numbers written, unchanged.
  const Problem q = LoadProblemFile((SourceDir() / "problems/quad_450.yaml").string());
  EXPECT_EQ(q.scenarios[0].tau_d.axes[0].offset, 1.717);
  EXPECT_EQ(q.scenarios[0].tau_d.axes[1].offset, -1.717);
  EXPECT_EQ(q.scenarios[0].tau_d.axes[0].terms.at(0).amplitude, 0.03 / q.airframe.J[0]);
  EXPECT_EQ(q.scenarios[0].tau_d.axes[2].terms.at(0).amplitude, 0.01 / q.airframe.J[2]);
  const Problem h = LoadProblemFile((SourceDir() / "problems/hover_450_certified.yaml").string());
  EXPECT_EQ(h.scenarios[0].tau_d.axes[0].terms.at(0).amplitude, 0.01);
}

}  // namespace
}  // namespace quadtune::problem

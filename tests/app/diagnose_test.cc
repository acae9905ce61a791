// `quadtune check`'s derived quantities and warnings (app/diagnose.h): closed forms of a "+"
// quad's hover margin and torque authority, of a circle's thrust and tilt, planted pitfalls
// that must warn (and their absence that must not), the output that still loads, and the
// explanation of an infeasible tune.
#include "app/diagnose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "problem/problem.h"
#include "scenario/reference.h"

namespace quadtune::app {
namespace {

// The quantities are algebra on doubles (a minimum-norm allocation through a 4x4 solve, a
// sampled reference): 1e-9 relative is far above their rounding and far below any meaning.
constexpr double kRel = 1e-9;

double Value(const std::vector<Quantity>& qs, const std::string& name) {
  for (const Quantity& q : qs) {
    if (q.name == name) return q.value;
  }
  ADD_FAILURE() << "no quantity " << name;
  return std::nan("");
}

bool HasWarning(const Diagnosis& d, const std::string& key, const std::string& words) {
  for (const Warning& w : d.warnings) {
    if (w.key_path == key && w.message.find(words) != std::string::npos) return true;
  }
  return false;
}

/// quad_450 (a "+" quad in the ideal plant) flying a level circle without disturbances, joined
/// on the path at its velocity.
problem::Problem CircleProblem(double radius, double omega) {
  problem::Problem p = problem::LoadProblemFile("problems/quad_450.yaml");
  p.scenarios.resize(1);
  scenario::Scenario& s = p.scenarios[0];
  s.reference = scenario::Reference::Circle(Eigen::Vector3d(0, 0, 3), radius, omega, 0.0);
  s.d = {};
  s.tau_d = {};
  s.noise = {};
  const scenario::ReferenceSample r0 = s.reference.Sample(0.0);
  s.initial.p = r0.p;
  s.initial.p_dot = r0.v;
  return p;
}

TEST(Diagnose, APlusQuadsHoverMarginAndTorqueAuthorityHaveTheirClosedForms) {
  const problem::Problem p = CircleProblem(2.0, 1.0);
  const model::Airframe& a = p.airframe;
  ASSERT_EQ(a.layout, model::RotorLayout::kQuadPlus);
  const Diagnosis d = Diagnose(p);
  const double w2h = a.m * a.g / (4 * a.b), w2max = a.w_max * a.w_max;
  EXPECT_NEAR(Value(d.airframe, "thrust_to_weight"), 4 * a.b * w2max / (a.m * a.g), kRel);
  EXPECT_NEAR(Value(d.airframe, "hover_speed_share"), std::sqrt(w2h) / a.w_max, kRel);
  // Roll and pitch: the two rotors on the other axis, +-tau / (2 l b) each; yaw: all four,
  // +-tau / (4 c). The limit is the nearer of w_max^2 and 0 from hover.
  const double room = std::min(w2max - w2h, w2h);
  EXPECT_NEAR(Value(d.airframe, "roll_torque_authority"), 2 * a.l * a.b * room, kRel * 2 * a.l * a.b * room);
  EXPECT_NEAR(Value(d.airframe, "pitch_torque_authority"), 2 * a.l * a.b * room, kRel * 2 * a.l * a.b * room);
  EXPECT_NEAR(Value(d.airframe, "yaw_torque_authority"), 4 * a.c * room, kRel * 4 * a.c * room);
  // The number quad_450.yaml's comments quote: 1.73 N m of roll torque about hover.
  EXPECT_NEAR(Value(d.airframe, "roll_torque_authority"), 1.73, 0.005);
}

TEST(Diagnose, ACirclesPeakThrustAndTiltAreItsCentripetalAcceleration) {
  const double R = 2.0, w = 1.5;
  const problem::Problem p = CircleProblem(R, w);
  const Diagnosis d = Diagnose(p);
  ASSERT_EQ(d.scenarios.size(), 1u);
  const double ac = R * w * w, g = p.airframe.g;
  EXPECT_NEAR(Value(d.scenarios[0].quantities, "peak_specific_thrust"), std::hypot(ac, g), kRel * g);
  EXPECT_NEAR(Value(d.scenarios[0].quantities, "peak_tilt_needed"), std::atan2(ac, g) * 180 / M_PI, 1e-7);
  EXPECT_NEAR(Value(d.scenarios[0].quantities, "reference_start_tilt"), std::atan2(ac, g) * 180 / M_PI, 1e-7);
  EXPECT_TRUE(d.warnings.empty()) << d.warnings[0].message;
}

TEST(Diagnose, EachPlantedPitfallWarnsAtItsKeyAndSaysWhatToChange) {
  // The figure-eight pitfall: the reference at speed, the vehicle at rest.
  problem::Problem rest = CircleProblem(2.0, 1.5);
  rest.scenarios[0].initial.p_dot.setZero();
  Diagnosis d = Diagnose(rest);
  EXPECT_TRUE(HasWarning(d, "scenarios[0].initial_state.p_dot", "p_dot: [0, 3, 0]")) << FormatDiagnosis(d);
  // A path faster than the rotors: Rw^2 = 2 * 2.5^2 = 12.5 m/s^2, |f| = 15.9 of 18.9 m/s^2.
  d = Diagnose(CircleProblem(2.0, 2.5));
  EXPECT_TRUE(HasWarning(d, "scenarios[0].reference", "expect saturation")) << FormatDiagnosis(d);
  // Far from the start.
  problem::Problem far = CircleProblem(2.0, 1.0);
  far.scenarios[0].initial.p += Eigen::Vector3d(0, 0, -2);
  EXPECT_TRUE(HasWarning(Diagnose(far), "scenarios[0].initial_state.p", "2 m from"));
  // Weak rotors: thrust-to-weight 1.2, hovering at 91% of w_max.
  problem::Problem weak = CircleProblem(2.0, 0.5);
  weak.airframe.b = 1.2 * weak.airframe.m * weak.airframe.g / (4 * weak.airframe.w_max * weak.airframe.w_max);
  d = Diagnose(weak);
  EXPECT_TRUE(HasWarning(d, "airframe", "thrust-to-weight 1.2 is below"));
  EXPECT_TRUE(HasWarning(d, "airframe", "hover at 91.29%"));
  // A disturbance torque of 80% of the roll authority (in rad/s^2, torque / J).
  problem::Problem torque = CircleProblem(2.0, 0.5);
  const double authority = Value(Diagnose(torque).airframe, "roll_torque_authority") / torque.airframe.J[0];
  torque.scenarios[0].tau_d.axes[0].offset = 0.8 * authority;
  EXPECT_TRUE(HasWarning(Diagnose(torque), "scenarios[0].torque_disturbance", "axis x reaches"));
}

TEST(Diagnose, GainsOutsideTheirTuningBoxWarnBecauseTuneRefusesThem) {
  problem::Problem p = CircleProblem(2.0, 1.0);
  p.controller.dob_dsc.K1 = Eigen::Vector3d::Constant(30.0);  // the box is [0.6, 20]
  EXPECT_TRUE(HasWarning(Diagnose(p), "tuning.gains.K1", "lies outside the box [0.6, 20]")) << FormatDiagnosis(Diagnose(p));
}

TEST(Diagnose, ThePrintedDiagnosisIsCommentsSoChecksOutputStillLoads) {
  problem::Problem p = CircleProblem(2.0, 1.5);
  p.scenarios[0].initial.p_dot.setZero();  // a warning in the text too
  const std::string text = problem::SaveProblemString(p) + FormatDiagnosis(Diagnose(p));
  const std::string diag = FormatDiagnosis(Diagnose(p));
  std::istringstream lines(diag);
  for (std::string line; std::getline(lines, line);) EXPECT_EQ(line.rfind('#', 0), 0u) << line;
  EXPECT_NE(diag.find("warning: scenarios[0].initial_state.p_dot"), std::string::npos);
  EXPECT_EQ(problem::LoadProblemString(text, "check-output.yaml"), p);
}

TEST(Diagnose, AnInfeasibleTuneIsExplainedByGoalScenarioAndTime) {
  const problem::Problem p = CircleProblem(2.0, 1.5);
  cost::ObjectiveResult r;
  r.feasible = false;
  r.goals.push_back({.metric = "saturation_fraction", .value = 0.01, .target = 1e-6, .normalized = 1e4,
                     .hard = true, .met = false});
  r.goals.push_back({.metric = "rmse_steady", .value = 0.5, .target = 0.01, .normalized = 50, .hard = false,
                     .met = false});
  cost::ScenarioOutcome bad, good, stopped;
  bad.scenario = "gusty";
  bad.metrics.status = "ok";
  bad.metrics.sim_seconds = p.simulation.duration;
  bad.metrics.samples = 4001;
  bad.metrics.saturation_fraction = 40.0 / 4001;
  bad.metrics.saturation_first_time = 0.0;
  bad.metrics.saturation_last_time = 0.195;
  good = bad;
  good.scenario = "calm";
  good.metrics.saturation_fraction = 0.0;
  good.metrics.saturation_first_time = good.metrics.saturation_last_time = std::nan("");
  stopped = good;
  stopped.scenario = "wild";
  stopped.metrics.sim_seconds = 3.5;
  stopped.metrics.status = "tilt_limit";
  r.scenarios = {bad, good, stopped};
  const std::vector<std::string> lines = ExplainInfeasible(p, r);
  std::string all;
  for (const std::string& l : lines) all += l + "\n";
  EXPECT_NE(all.find("hard goal saturation_fraction fails in scenario 'gusty'"), std::string::npos) << all;
  EXPECT_NE(all.find("from t = 0 s to t = 0.195 s (40 samples), all in the first tenth"), std::string::npos) << all;
  EXPECT_EQ(all.find("scenario 'calm'"), std::string::npos) << all;  // it meets the goal
  EXPECT_NE(all.find("'wild': the run stopped at t = 3.5 s of 20 (tilt_limit)"), std::string::npos) << all;
  EXPECT_EQ(all.find("rmse_steady"), std::string::npos) << all;  // soft goals do not make it infeasible
  r.feasible = true;
  EXPECT_TRUE(ExplainInfeasible(p, r).empty());
  // A certificate goal that fails while every goal holds: said, never an empty explanation.
  r.scenarios = {good};
  const std::vector<std::string> cert = ExplainInfeasible(p, r, "Theorem 1 (strict) does not certify the tuned gains");
  ASSERT_FALSE(cert.empty());
  EXPECT_EQ(cert[0], "hard goal certificate: Theorem 1 (strict) does not certify the tuned gains");
}

}  // namespace
}  // namespace quadtune::app

// The report's parts in process: number formatting (never NaN), decimation, the gnuplot
// script (lines told apart without colour, units on the axes), the renderers' escaping, and
// the report of hand-made run directories: a certificate with declared bounds, trajectory
// evidence and unbounded suprema; one for other gains; a run with only a certificate; and
// directories shaped like `quadtune reproduce`'s (the claims, both controllers per scenario,
// missing files).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "report/report_runs.h"
#include "problem/problem.h"
#include "report/document.h"
#include "report/format.h"
#include "report/plots.h"
#include "report/report_internal.h"
#include "report/run_data.h"
#include "sim/trace.h"

namespace quadtune::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using ::quadtune::testing::ReadText;
using ::quadtune::testing::SourceDir;
using ::quadtune::testing::TempDir;
using ::quadtune::testing::WriteText;

std::size_t Count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

TEST(ReportFormatTest, NeverPrintsNanOrInf) {
  EXPECT_EQ(Fmt(std::nan("")), "n/a");
  EXPECT_EQ(Fmt(INFINITY), "n/a");
  EXPECT_EQ(Fmt(-INFINITY), "n/a");
  EXPECT_EQ(Percent(std::nan("")), "n/a");
  EXPECT_EQ(Fmt(0.0), "0");
  EXPECT_EQ(Fmt(0.00889833), "0.008898");
  EXPECT_EQ(Fmt(1.5e-05), "1.5e-5");
  EXPECT_EQ(Fmt(123456.0), "1.235e5");
  EXPECT_EQ(Fmt(53.97), "53.97");
  EXPECT_EQ(Percent(0.974), "97.4%");
  EXPECT_EQ(Percent(0.0), "0%");
  EXPECT_EQ(Percent(0.00042), "0.042%");
}

TEST(ReportPlotsTest, DecimationKeepsTheEnvelopeAndDropsNonFinitePoints) {
  std::vector<double> x, y;
  for (int i = 0; i < 100000; ++i) {
    x.push_back(i * 1e-3);
    y.push_back(std::sin(i * 0.05) + (i == 54321 ? 10.0 : 0.0));
  }
  x.push_back(100.0);
  y.push_back(std::nan(""));
  Decimate(&x, &y, 1500);
  EXPECT_LE(x.size(), 1502u);
  EXPECT_EQ(*std::max_element(y.begin(), y.end()), y[std::distance(
                                                       y.begin(), std::max_element(y.begin(), y.end()))]);
  EXPECT_NEAR(*std::max_element(y.begin(), y.end()), 10.0 + std::sin(54321 * 0.05), 1e-12);
  EXPECT_NEAR(*std::min_element(y.begin(), y.end()), -1.0, 1e-3);
  for (double v : y) EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(std::is_sorted(x.begin(), x.end()));
}

TEST(ReportPlotsTest, ScriptTellsLinesApartWithoutColourAndLabelsAxes) {
  FigureSpec f{"demo", "Demo", "", 1, 1, 600, 400, {}};
  Panel p{"title", "t [s]", "e_x [m]", {}, false, false, false, {}, {}};
  for (int k = 0; k < 3; ++k) p.series.push_back({"s" + std::to_string(k), {0, 1, 2}, {1, 2, 3}, SeriesKind::kLine, k});
  p.series.push_back({"ref", {0, 2}, {0, 0}, SeriesKind::kReference, 0});
  f.panels.push_back(p);
  const std::string s = GnuplotScript(f, "/tmp/x.svg");
  EXPECT_NE(s.find("set terminal svg"), std::string::npos);
  EXPECT_NE(s.find("set xlabel \"t [s]\""), std::string::npos);
  EXPECT_NE(s.find("set ylabel \"e_x [m]\""), std::string::npos);
  // Three line styles: three dash types and three marker types.
  EXPECT_NE(s.find("dt 1 pt 7"), std::string::npos);
  EXPECT_NE(s.find("dt 2 pt 5"), std::string::npos);
  EXPECT_NE(s.find("dt 4 pt 9"), std::string::npos);
  EXPECT_NE(s.find("dt (3,3)"), std::string::npos);
  EXPECT_NE(s.find("title \"s0\" noenhanced"), std::string::npos);
}

TEST(ReportPlotsTest, RendersSvgWithPrefixedIds) {
  const std::string gp = FindProgram("gnuplot");
  ASSERT_FALSE(gp.empty()) << "gnuplot is needed (Debian package gnuplot-nox; setup.sh installs it)";
  FigureSpec f{"demo", "Demo", "", 1, 2, 600, 300, {}};
  Panel p{"a", "t [s]", "y [m]", {{"one", {0, 1, 2}, {0, 1, 0}, SeriesKind::kLine, 0}}, false, false, false, {}, {}};
  f.panels = {p, p};
  const std::string svg = RenderFigureSvg(f, gp);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(svg.find("<?xml"), std::string::npos);
  EXPECT_EQ(svg.find("<script"), std::string::npos);
  EXPECT_NE(svg.find("id=\"demo-gnuplot_canvas\""), std::string::npos);
  EXPECT_EQ(svg.find("href='#gpPt"), std::string::npos) << "references must be prefixed too";
}

TEST(ReportPlotsTest, GnuplotFailureIsAnInputErrorWithItsMessage) {
  FigureSpec f{"demo", "Demo", "", 1, 1, 600, 300, {}};
  EXPECT_THROW((void)RenderFigureSvg(f, "/bin/false"), InputError);
}

TEST(ReportRenderTest, EscapesHtmlAndMarkdownTables) {
  Document doc;
  doc.title = "a <b> & c";
  doc.verdict = {Mark::kWarn, "x < y", {{"check", Mark::kBad, "||p|| > 1"}}};
  Section s{"sec", "Section", {}};
  s.AddTable({"t", "cap", {"k", "v"}, {{{"|a|", Mark::kNone}, {"1", Mark::kGood}}}, ""});
  doc.sections.push_back(s);
  const std::string html = RenderHtml(doc);
  EXPECT_NE(html.find("a &lt;b&gt; &amp; c"), std::string::npos);
  EXPECT_NE(html.find("x &lt; y"), std::string::npos);
  EXPECT_EQ(html.find("<b> &"), std::string::npos);
  const std::string md = RenderMarkdown(doc, "figures");
  EXPECT_NE(md.find("| \\|a\\| | \u2713 pass: 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("\\|\\|p\\|\\| > 1"), std::string::npos) << md;
}

/// A certificate.json as `quadtune verify` writes it, with the parts the ledger reads.
ordered_json Certificate(const std::string& verdict) {
  ordered_json c;
  c["verdict"] = verdict;
  c["mode"] = "strict";
  c["evidence"] = "trajectory";
  c["problem"] = "smoke";
  c["version"] = "0.1.0";
  c["explanation"] = "test certificate";
  c["conditions"] = ordered_json::array(
      {{{"name", "K1_star"}, {"lambda_min", 2.5}, {"margin", 2.5}, {"holds", true}},
       {{"name", "Gamma1_star"}, {"lambda_min", nullptr}, {"margin", nullptr}, {"holds", false}}});
  c["constants"] = {
      {"delta_d", {{"value", 1.5}, {"evidence", "declared"}, {"formula_value", 0.0}, {"scenario", "nominal"}}},
      {"delta_tau", {{"value", nullptr}, {"evidence", "formula"}, {"formula_value", nullptr}, {"scenario", "nominal"}}},
      {"mu_1", {{"value", 11.77}, {"evidence", "formula"}, {"formula_value", 11.77}, {"scenario", "nominal"}}},
      {"beta_1", {{"value", 3.0}, {"evidence", "trajectory"}, {"samples", 1201}, {"found_by", "run"}, {"scenario", "nominal"}, {"t", 0.5}}},
      {"beta_2", {{"value", nullptr}, {"evidence", "trajectory"}, {"samples", 0}, {"unbounded", true}, {"note", "zeta reaches 0"}}},
      {"psi_max", {{"value", 40.0}, {"evidence", "trajectory"}, {"samples", 1201}}},
      {"y_max", {{"value", 1.1}, {"evidence", "trajectory"}, {"samples", 1201}}},
      {"eps", {{"value", 0.5}, {"evidence", "optimised"}}},
      {"mu_2", {{"value", 100.0}, {"evidence", "search"}, {"trials", ordered_json::array()}}}};
  c["c0"] = nullptr;
  c["c1"] = 17.0;
  c["mu_0"] = nullptr;
  c["position_bound"] = nullptr;
  c["binding_condition"] = "Gamma1_star";
  c["dominant_c1_term"] = "delta_tau^2/2";
  c["V_T0"] = 2119.3;
  c["V_T0_scenario"] = "nominal";
  c["refutation"] = {{"runs", ordered_json::array({{{"scenario", "nominal"}, {"status", "ok"}, {"noisy", false},
                                                    {"V_T0", 2119.3}, {"max_V_T", 2119.3}, {"V_T_bound", 2119.3},
                                                    {"steady_error_max", 0.43}}})},
                     {"max_V_T", 2119.3}, {"checked", false}, {"violations", ordered_json::array()}};
  c["gains"] = {{"K1", {3, 3, 3}}, {"K2", {5, 5, 5}}, {"K3", {5, 5, 5}}, {"L1", {10, 10, 10}},
                {"L2", {10, 10, 10}}, {"Gamma_p", {1, 1, 1}}, {"Gamma1", {0.01, 0.01}},
                {"Gamma2", {0.01, 0.01, 0.01}}, {"eps2", 0.5}};
  return c;
}

TEST(ReportBuildTest, LedgerSaysCheckedBoundedNumericallyAssumedAndFails) {
  TempDir tmp;
  fs::copy_file(SourceDir() / "problems" / "smoke.yaml", tmp / "problem.yaml");
  WriteText(tmp / "certificate.json", Certificate("not_certified").dump(2));
  ReportContext ctx;
  ctx.simulate_traces = false;
  const BuiltReport r = BuildReport(tmp.path().string(), ctx);
  const std::string& md = r.markdown;
  EXPECT_NE(md.find("Assumption 1: \\|\\|d'\\|\\| <= delta_d | ! caution: assumed | declared 1.5 m/s^3"), std::string::npos) << md;
  EXPECT_NE(md.find("Assumption 1: \\|\\|tau_d'\\|\\| <= delta_tau | \u2717 fail: violated"), std::string::npos) << md;
  EXPECT_NE(md.find("(mu_1) | \u2713 pass: checked"), std::string::npos) << md;
  EXPECT_NE(md.find("beta_1 >= sup \\|\\|alpha_1'\\|\\| | ! caution: bounded numerically | sup along the simulated runs only"), std::string::npos) << md;
  EXPECT_NE(md.find("beta_2 >= sup \\|\\|alpha_2'\\|\\| | \u2717 fail: fails | unbounded"), std::string::npos) << md;
  EXPECT_NE(md.find("V_T(0) <= mu_2 (the run starts inside the invariant set) | \u2717 fail: violated"), std::string::npos) << md;
  EXPECT_NE(md.find("No actuator saturation"), std::string::npos);
  EXPECT_NE(md.find("NOT CERTIFIED"), std::string::npos);
  EXPECT_NE(md.find("n/a (not finite: the suprema are unbounded)"), std::string::npos) << md;
  EXPECT_FALSE(::quadtune::testing::HasNonFiniteWord(md)) << md;
  EXPECT_NE(r.verdict.find("No:"), std::string::npos) << r.verdict;
  EXPECT_TRUE(r.figures.empty()) << "no trace and no re-simulation: no time-response figure";
}

TEST(ReportBuildTest, CertificateForOtherGainsIsFlagged) {
  TempDir tmp;
  fs::copy_file(SourceDir() / "problems" / "smoke.yaml", tmp / "problem.yaml");
  ordered_json c = Certificate("certified");
  c["gains"]["K1"] = {4, 4, 4};
  c["position_bound"] = 0.1;
  WriteText(tmp / "certificate.json", c.dump(2));
  ReportContext ctx;
  ctx.simulate_traces = false;
  const BuiltReport r = BuildReport(tmp.path().string(), ctx);
  EXPECT_NE(r.markdown.find("certificate.json is for other gains"), std::string::npos) << r.markdown;
  EXPECT_EQ(r.verdict.find("Yes"), std::string::npos) << r.verdict;
}

TEST(ReportBuildTest, WithoutCertificateTheFindingSaysHowToCheckTheorem1) {
  // The finding names both commands, with the run's own paths, so it can be pasted as it is.
  TempDir tmp;
  fs::copy_file(SourceDir() / "problems" / "smoke.yaml", tmp / "problem.yaml");
  ReportContext ctx;
  ctx.simulate_traces = false;
  const BuiltReport r = BuildReport(tmp.path().string(), ctx);
  const std::string dir = tmp.path().string();
  const std::string expected = "not checked: run quadtune verify " +
                               (tmp.path() / "problem.yaml").string() + " --out " + dir +
                               ", then quadtune report " + dir;
  EXPECT_NE(r.markdown.find(expected), std::string::npos) << r.markdown;
}

TEST(ReportBuildTest, CertificateAloneMakesAReport) {
  TempDir tmp;
  WriteText(tmp / "certificate.json", Certificate("not_certified").dump(2));
  const BuiltReport r = BuildReport(tmp.path().string(), ReportContext{});
  EXPECT_NE(r.markdown.find("quadtune report: smoke"), std::string::npos);
  EXPECT_NE(r.markdown.find("problem.yaml is missing"), std::string::npos);
  EXPECT_NE(r.markdown.find("## Certificate"), std::string::npos);
  const ordered_json j = ordered_json::parse(r.json);
  EXPECT_EQ(j["kind"], "verify");
  EXPECT_EQ(j["verdict"]["mark"], "fail");
}

TEST(ReportBuildTest, QuadraticCertificateRunHasItsSectionAndItsVerdict) {
  // A `verify --theorem quadratic` run directory: problem.yaml and certificate_quadratic.json
  // (the committed certificate of the hover).
  TempDir tmp;
  fs::copy_file(SourceDir() / "problems" / "hover_450_practical.yaml", tmp / "problem.yaml");
  fs::copy_file(SourceDir() / "tests" / "data" / "quadratic" / "hover_450_practical_certificate.json",
                tmp / "certificate_quadratic.json");
  ReportContext ctx;
  ctx.simulate_traces = false;
  const BuiltReport r = BuildReport(tmp.path().string(), ctx);
  EXPECT_NE(r.markdown.find("## Quadratic certificate"), std::string::npos) << r.markdown;
  EXPECT_NE(r.markdown.find("Verdict: PROVED"), std::string::npos);
  EXPECT_NE(r.markdown.find("this run holds the quadratic certificate only"), std::string::npos);
  const ordered_json j = ordered_json::parse(r.json);
  EXPECT_EQ(j["kind"], "verify");
  EXPECT_EQ(j["verdict"]["mark"], "pass") << j["verdict"].dump();
  bool has_runs = false;
  for (const auto& t : j["tables"]) has_runs = has_runs || t["id"] == "quadratic-runs";
  EXPECT_TRUE(has_runs);
  // The same certificate for other gains is flagged and proves nothing for problem.yaml's.
  ordered_json other = ordered_json::parse(ReadText(tmp / "certificate_quadratic.json"));
  other["gains"]["K1"] = {3, 3, 3};
  WriteText(tmp / "certificate_quadratic.json", other.dump());
  const BuiltReport r2 = BuildReport(tmp.path().string(), ctx);
  EXPECT_NE(r2.markdown.find("differ from the gains of problem.yaml"), std::string::npos);
  EXPECT_NE(ordered_json::parse(r2.json)["verdict"]["mark"], "pass");
}

TEST(ReportBuildTest, QuadraticProofMakesTheorem1FailureInformationNotTheHeadline) {
  // A tune run with a quadratic goal writes both certificates: Theorem 1 not certified, the
  // quadratic certificate proved, both for problem.yaml's gains. The answer is the proof; the
  // Theorem 1 item stays, as information.
  TempDir tmp;
  fs::copy_file(SourceDir() / "problems" / "hover_450_practical.yaml", tmp / "problem.yaml");
  fs::copy_file(SourceDir() / "tests" / "data" / "quadratic" / "hover_450_practical_certificate.json",
                tmp / "certificate_quadratic.json");
  ordered_json t1 = Certificate("not_certified");
  t1["gains"] = ordered_json::parse(ReadText(tmp / "certificate_quadratic.json"))["gains"];
  WriteText(tmp / "certificate.json", t1.dump(2));
  ReportContext ctx;
  ctx.simulate_traces = false;
  const ordered_json j = ordered_json::parse(BuildReport(tmp.path().string(), ctx).json);
  EXPECT_EQ(j["verdict"]["mark"], "pass") << j["verdict"].dump();
  bool theorem1_info = false;
  for (const auto& it : j["verdict"]["items"]) {
    if (it["check"] == "Theorem 1") theorem1_info = it["mark"] == "info";
  }
  EXPECT_TRUE(theorem1_info) << j["verdict"].dump();
  // Without the proof the same Theorem 1 failure is the headline again.
  fs::remove(tmp / "certificate_quadratic.json");
  const ordered_json k = ordered_json::parse(BuildReport(tmp.path().string(), ctx).json);
  EXPECT_EQ(k["verdict"]["mark"], "fail") << k["verdict"].dump();
}

TEST(ReportLyapunovTest, ParsesRunsAndRejectsMalformedLines) {
  const std::vector<LyapunovRun> runs = ParseLyapunovCsv(
      "# comment\nscenario,t_s,V_T,e_p_m\nnominal,0,2,0.5\nnominal,0.1,1.5,0.25\nnoise,0,3,1\n",
      "l.csv");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].scenario, "nominal");
  EXPECT_EQ(runs[0].t, (std::vector<double>{0.0, 0.1}));
  EXPECT_EQ(runs[0].V_T, (std::vector<double>{2.0, 1.5}));
  EXPECT_EQ(runs[0].e_p, (std::vector<double>{0.5, 0.25}));
  EXPECT_EQ(runs[1].scenario, "noise");
  // Scenario names may hold commas: the numbers are the last three fields.
  EXPECT_EQ(ParseLyapunovCsv("scenario,t_s,V_T,e_p_m\na,b,0,1,2\n", "l.csv")[0].scenario, "a,b");
  for (const char* bad : {"", "t,V\n", "scenario,t_s,V_T,e_p_m\nx,1,2\n",
                          "scenario,t_s,V_T,e_p_m\nx,1,nan?,2\n", "scenario,t_s,V_T,e_p_m\nx,1,,2\n"}) {
    try {
      (void)ParseLyapunovCsv(bad, "l.csv");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("l.csv"), std::string::npos) << e.what();
    }
  }
}

TEST(ReportLyapunovTest, FigureOnlyWhenTheFileMatchesTheCertificate) {
  TempDir tmp;
  WriteText(tmp / "certificate.json", Certificate("not_certified").dump(2));
  // max V_T of the rows = the certificate's max_V_T (2119.3): the figure is drawn.
  WriteText(tmp / "lyapunov.csv", "scenario,t_s,V_T,e_p_m\nnominal,0,2119.3,0.5\nnominal,1,100,0.4\n");
  BuiltReport r = BuildReport(tmp.path().string(), ReportContext{});
  EXPECT_NE(r.markdown.find("figures/lyapunov.svg"), std::string::npos);
  // A file of other gains (its maximum differs): left out, with a note.
  WriteText(tmp / "lyapunov.csv", "scenario,t_s,V_T,e_p_m\nnominal,0,50,0.5\n");
  r = BuildReport(tmp.path().string(), ReportContext{});
  EXPECT_EQ(r.markdown.find("figures/lyapunov.svg"), std::string::npos);
  EXPECT_NE(r.markdown.find("lyapunov.csv does not match certificate.json"), std::string::npos);
}

TEST(ReportBuildTest, WritesAllOrNothing) {
  TempDir tmp;
  fs::copy_file(SourceDir() / "problems" / "smoke.yaml", tmp / "problem.yaml");
  ReportContext bad;
  bad.gnuplot = "/nonexistent/gnuplot";
  EXPECT_THROW((void)WriteRunReport(tmp.path().string(), bad), InputError);
  EXPECT_EQ(tmp.Entries(), std::vector<std::string>{"problem.yaml"});
  ReportContext ctx;
  ctx.command_line = "/some/where/quadtune simulate problems/smoke.yaml --out x";
  const ReportResult r = WriteRunReport(tmp.path().string(), ctx);
  EXPECT_TRUE(fs::exists(tmp / "report.html"));
  EXPECT_TRUE(fs::exists(tmp / "report.md"));
  EXPECT_TRUE(fs::exists(tmp / "figures" / "trajectory.svg")) << "re-simulated from problem.yaml";
  const std::string md = ReadText(tmp / "report.md");
  EXPECT_NE(md.find("quadtune simulate problems/smoke.yaml --out x"), std::string::npos) << md;
  // A later `quadtune report` (no command line) keeps the recorded one.
  (void)WriteRunReport(tmp.path().string(), ReportContext{});
  EXPECT_NE(ReadText(tmp / "report.md").find("quadtune simulate problems/smoke.yaml --out x"),
            std::string::npos);
  for (const auto& e : tmp.Entries()) EXPECT_EQ(e.find(".tmp."), std::string::npos) << e;
}

/// A small directory shaped like `quadtune reproduce --out DIR`'s: reproduce.json with six
/// claims (one of each verdict), both controllers' metrics for nominal and noise, the problems
/// (the repository's problem files), and short synthetic traces of both scenarios.
void MakeReproduceDir(const fs::path& dir) {
  fs::copy_file(SourceDir() / "problems" / "ha_park_2022.yaml", dir / "dob_dsc_problem.yaml");
  fs::copy_file(SourceDir() / "problems" / "ha_park_2022_rbsmc.yaml", dir / "rb_smc_problem.yaml");
  ordered_json j;
  j["paper"] = "Ha & Park, test";
  j["version"] = "0.1.0";
  auto claim = [](const std::string& what, const std::string& verdict) {
    return ordered_json{{"claim", what}, {"paper", "0.003 m"}, {"quadtune", "0.0089 m"}, {"verdict", verdict}, {"cause", "because " + what}};
  };
  j["claims"] = ordered_json::array({claim("steady-state RMSE of ||p - p_r||, DOB-DSC", "differs"),
                                     claim("steady-state RMSE, RB-SMC", "not comparable"),
                                     claim("tau_tilde converges to 0.05", "refuted"),
                                     claim("RB-SMC settles twice as fast", "not reproduced"),
                                     claim("smaller input overshoot", "confirmed"),
                                     claim("a claim that holds", "reproduced")});
  j["comparison_at_equal_tracking"] = ordered_json::array();
  for (const char* c : {"dob_dsc", "rb_smc"}) {
    for (const char* sc : {"nominal", "noise"}) {
      j["comparison_at_equal_tracking"].push_back(
          {{"controller", c}, {"scenario", sc}, {"status", "ok"}, {"rmse_steady", 0.0089}, {"settling_time_attitude", nullptr},
           {"thrust_max", 54.0}, {"thrust_rms", 36.0}, {"torque_abs_max", {22.1, 20.6, 2.8}}, {"torque_rms", {0.6, 0.6, 0.5}},
           {"input_overshoot_thrust", 0.46}, {"saturation_fraction", 0.974}});
    }
  }
  j["observer_frequency_response"] = ordered_json::array();
  for (int a = 0; a < 3; ++a) {
    j["observer_frequency_response"].push_back({{"axis", a}, {"omega", 25.1}, {"amplitude", 7.04}, {"gain", 0.93},
                                               {"predicted_tautilde", 6.55}, {"simulated_tautilde", 6.549}});
  }
  j["sensitivity"] = ordered_json::array(
      {{{"variant", "as the paper"}, {"status", "ok"}, {"rmse_steady", 0.0089}, {"dtilde_max_steady", {0.003, 0.003, 0.0}},
        {"tautilde_max_steady", {6.55, 2.03, 3.29}}},
       {{"variant", "no torque disturbance"}, {"status", "ok"}, {"rmse_steady", 8.8e-5}, {"dtilde_max_steady", {1e-5, 1e-5, 0.0}},
        {"tautilde_max_steady", {2.8e-6, 3.1e-6, 0.0}}}});
  j["rb_smc_tuning"] = {{"evaluations", 21}, {"feasible", true}, {"best_cost", 7.99}, {"seed", 1},
                        {"stages", ordered_json::array({{{"algorithm", "GN_ISRES"}, {"evaluations", 14}, {"termination", "MAXEVAL_REACHED"}, {"best_cost", nullptr}},
                                                        {{"algorithm", "LN_COBYLA"}, {"evaluations", 6}, {"termination", "MAXEVAL_REACHED"}, {"best_cost", 7.99}}})}};
  WriteText(dir / "reproduce.json", j.dump(2));
  for (const char* prefix : {"dob_dsc", "rb_smc"}) {
    ordered_json m;
    m["problem"] = "ha_park_2022";
    m["version"] = "0.1.0";
    m["scenarios"] = ordered_json::array();
    for (const char* sc : {"nominal", "noise"}) {
      m["scenarios"].push_back({{"scenario", sc}, {"status", "ok"}, {"sim_seconds", 60.0}, {"rmse_steady", 0.0089},
                                {"dtilde_max_steady", {0.003, 0.003, 0.0}}, {"saturation_fraction", 0.97}});
    }
    WriteText(dir / (std::string(prefix) + "_metrics.json"), m.dump(2));
    // Short traces: every column of sim::TraceColumns(), 40 rows of smooth made-up signals.
    for (const char* sc : {"nominal", "noise"}) {
      const std::vector<std::string> cols = sim::TraceColumns();
      std::ostringstream csv;
      for (std::size_t c = 0; c < cols.size(); ++c) csv << (c ? "," : "") << cols[c];
      csv << "\n";
      for (int r = 0; r < 40; ++r) {
        for (std::size_t c = 0; c < cols.size(); ++c) {
          const double t = 0.05 * r;
          csv << (c ? "," : "") << (c == 0 ? t : std::sin(t + static_cast<double>(c)) * (prefix[0] == 'd' ? 1.0 : 0.5));
        }
        csv << "\n";
      }
      const std::string name = std::string(prefix) + (std::string(sc) == "nominal" ? "_trace.csv" : "_trace_noise.csv");
      WriteText(dir / name, csv.str());
    }
  }
}

std::size_t CountOf(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

TEST(ReportReproduceTest, ShowsTheClaimsTheTablesAndBothControllersPerScenario) {
  TempDir tmp;
  MakeReproduceDir(tmp.path());
  const BuiltReport r = BuildReport(tmp.path().string(), ReportContext{});
  const std::string& md = r.markdown;
  const ordered_json j = ordered_json::parse(r.json);
  EXPECT_EQ(j["kind"], "reproduce");
  EXPECT_EQ(j["problem"], "ha_park_2022");
  // The verdict box answers the reproduce question, with the counts.
  EXPECT_NE(md.find("## Does quadtune reproduce the paper's Section 4?"), std::string::npos) << md;
  EXPECT_NE(r.html.find("<h2>Does quadtune reproduce the paper's Section 4?</h2>"), std::string::npos);
  EXPECT_EQ(r.verdict.rfind("! Partly: 2 of 6 claims reproduced or confirmed, 2 differ or are refuted, 2 not "
                            "reproduced or not comparable; DOB-DSC's steady RMSE is 0.0089 m against the paper's 0.003 m",
                            0),
            0u)
      << r.verdict;
  EXPECT_EQ(j["verdict"]["question"], "Does quadtune reproduce the paper's Section 4?");
  EXPECT_EQ(j["verdict"]["items"].size(), 7u) << "the runs and one line per claim";
  EXPECT_EQ(j["claims"]["total"], 6);
  EXPECT_EQ(j["claims"]["differs_or_refuted"], 2);
  // The claims table: one row per claim, each verdict with its mark.
  std::map<std::string, std::size_t> rows;
  for (const auto& t : j["tables"]) rows[t["id"].get<std::string>()] = t["rows"].get<std::size_t>();
  EXPECT_EQ(rows["claims-table"], 6u);
  EXPECT_EQ(rows["comparison-table"], 4u);
  EXPECT_EQ(rows["observer-table"], 3u);
  EXPECT_EQ(rows["sensitivity-table"], 2u);
  EXPECT_EQ(rows["rb-smc-stages"], 2u);
  EXPECT_EQ(rows["rb-smc-gains"], 10u) << "every RB-SMC gain block";
  for (const char* cell : {"| \u2717 fail: differs |", "| ! caution: not comparable |", "| \u2717 fail: refuted |",
                           "| ! caution: not reproduced |", "| \u2713 pass: confirmed |", "| \u2713 pass: reproduced |"}) {
    EXPECT_EQ(CountOf(md, cell), 1u) << cell << "\n" << md;
  }
  EXPECT_NE(md.find("| tau_tilde converges to 0.05 | 0.003 m | 0.0089 m | \u2717 fail: refuted | because tau_tilde converges to 0.05 |"),
            std::string::npos);
  std::vector<std::string> sections;
  for (const auto& s : j["sections"]) sections.push_back(s["id"]);
  for (const char* id : {"claims", "comparison", "observer", "sensitivity", "rb_smc", "reproduce", "problem", "results",
                         "gains", "figures"}) {
    EXPECT_NE(std::find(sections.begin(), sections.end(), id), sections.end()) << id;
  }
  EXPECT_EQ(sections.front(), "claims") << "the claims come right after the verdict box";
  // RB-SMC is said to be a reconstruction, with where it is written down.
  EXPECT_NE(md.find("reconstruction of [36]'s structure"), std::string::npos);
  EXPECT_NE(md.find("src/control/rb_smc_controller.h"), std::string::npos);
  EXPECT_NE(md.find("| Metric | DOB-DSC nominal | DOB-DSC noise | RB-SMC nominal | RB-SMC noise |"), std::string::npos) << md;
  EXPECT_NE(md.find("n/a (no disturbance observer)"), std::string::npos);
  EXPECT_NE(md.find("quadtune reproduce --out " + tmp.path().string()), std::string::npos);
  // Figures: one set per scenario, both controllers in each (but RB-SMC, which has no
  // disturbance observer, in the observer-error figures), the noise set with its own ids.
  const std::vector<std::string> base = {"trajectory", "position_error", "attitude", "attitude_error",
                                         "observer_errors", "inputs", "rotor_speeds", "velocities"};
  ASSERT_EQ(r.figures.size(), 2 * base.size());
  for (std::size_t i = 0; i < r.figures.size(); ++i) {
    const std::string id = base[i % base.size()] + (i < base.size() ? "" : "_noise");
    EXPECT_EQ(r.figures[i].first, id + ".svg");
    const std::string& svg = r.figures[i].second;
    EXPECT_NE(svg.find(">DOB-DSC<"), std::string::npos) << id;
    EXPECT_EQ(svg.find(">RB-SMC<") != std::string::npos, base[i % base.size()] != "observer_errors") << id;
    const std::string title = j["figures"][i]["title"];
    EXPECT_NE(title.find(i < base.size() ? "(scenario nominal)" : "(scenario noise)"), std::string::npos) << title;
  }
  EXPECT_NE(md.find("### Scenario noise: DOB-DSC and RB-SMC with measurement noise"), std::string::npos) << md;
  EXPECT_NE(md.find("(paper Figure 6a, DOB-DSC with noise)"), std::string::npos);
  EXPECT_NE(md.find("(paper Figures 2a for DOB-DSC and 3a for RB-SMC)"), std::string::npos);
  EXPECT_EQ(j["traces"].size(), 4u);
  EXPECT_EQ(j["traces"][1]["label"], "RB-SMC");
  EXPECT_EQ(j["traces"][1]["scenario"], "nominal");
  EXPECT_EQ(j["traces"][2]["source"], "dob_dsc_trace_noise.csv");
  EXPECT_FALSE(::quadtune::testing::HasNonFiniteWord(md)) << md;
  EXPECT_EQ(md.find("certificate.json is missing"), std::string::npos) << "not a verify run";
}

TEST(ReportReproduceTest, MissingRbSmcTraceIsANoteNotACrash) {
  TempDir tmp;
  MakeReproduceDir(tmp.path());
  fs::remove(tmp / "rb_smc_trace.csv");
  fs::remove(tmp / "rb_smc_metrics.json");
  const BuiltReport r = BuildReport(tmp.path().string(), ReportContext{});
  const std::string all_notes = [&] {
    std::string s;
    for (const auto& n : r.notes) s += n + "\n";
    return s;
  }();
  EXPECT_NE(all_notes.find("no trace of scenario nominal for RB-SMC (rb_smc_trace.csv is missing): its figures show the "
                           "other controller alone"),
            std::string::npos)
      << all_notes;
  EXPECT_NE(all_notes.find("rb_smc_metrics.json is missing"), std::string::npos) << all_notes;
  // Without RB-SMC's metrics its trace file names still say which scenarios it ran.
  ASSERT_EQ(r.figures.size(), 16u);
  EXPECT_EQ(r.figures[0].second.find(">RB-SMC<"), std::string::npos) << "nominal: DOB-DSC alone";
  EXPECT_NE(r.figures[8].second.find(">RB-SMC<"), std::string::npos) << "noise: both";
  EXPECT_NE(r.markdown.find("## What this report leaves out"), std::string::npos);
  EXPECT_NE(r.markdown.find("| Metric | DOB-DSC nominal | DOB-DSC noise |\n"), std::string::npos) << r.markdown;
}

TEST(ReportReproduceTest, WithoutTracesOrProblemsStillReportsTheClaims) {
  TempDir tmp;
  MakeReproduceDir(tmp.path());
  for (const auto& e : tmp.Entries()) {
    if (e != "reproduce.json") fs::remove(tmp / e);
  }
  const BuiltReport r = BuildReport(tmp.path().string(), ReportContext{});
  EXPECT_TRUE(r.figures.empty());
  EXPECT_NE(r.markdown.find("| \u2713 pass: confirmed |"), std::string::npos);
  EXPECT_NE(r.markdown.find("dob_dsc_problem.yaml is missing"), std::string::npos) << r.markdown;
  EXPECT_NE(r.markdown.find("no trace in the run"), std::string::npos) << r.markdown;
  EXPECT_EQ(ordered_json::parse(r.json)["kind"], "reproduce");
}


/// A tune run's tune.json as the report reads it: two soft goals (one got worse while still
/// meeting its target, one improved), cost down.
ordered_json TuneRun() {
  ordered_json t;
  t["problem"] = "smoke";
  t["controller"] = "dob_dsc";
  t["evaluations"] = 100;
  t["interrupted"] = false;
  t["initial_cost"] = 1.0;
  t["best_cost"] = 0.9;
  t["feasible"] = true;
  t["infeasibility"] = ordered_json::array();
  t["goals"] = ordered_json::array(
      {{{"metric", "rmse_steady"}, {"target", 0.01}, {"hard", false}, {"initial", 0.0019}, {"tuned", 0.0097}, {"met", true}},
       {{"metric", "torque_abs_max"}, {"target", 10.0}, {"hard", false}, {"initial", 10.0}, {"tuned", 9.0}, {"met", true}}});
  return t;
}

BuiltReport TuneReport(const ordered_json& tune) {
  TempDir tmp;
  fs::copy_file(SourceDir() / "problems" / "smoke.yaml", tmp / "problem.yaml");
  WriteText(tmp / "tune.json", tune.dump(2));
  ReportContext ctx;
  ctx.simulate_traces = false;
  return BuildReport(tmp.path().string(), ctx);
}

TEST(ReportBuildTest, AGoalThatGotWorseThanTheInitialGainsIsFlaggedEvenWhenMet) {
  const BuiltReport r = TuneReport(TuneRun());
  EXPECT_NE(r.markdown.find("worse than with the initial gains: rmse_steady"), std::string::npos) << r.markdown;
  EXPECT_NE(r.markdown.find("yes, but worse than initial"), std::string::npos) << r.markdown;
  // The improved goal is not flagged.
  EXPECT_EQ(r.markdown.find("torque_abs_max 10"), std::string::npos) << r.markdown;
  // Within 1% of the initial value is not "worse".
  ordered_json same = TuneRun();
  same["goals"][0]["tuned"] = 0.0019 * 1.005;
  EXPECT_EQ(TuneReport(same).markdown.find("worse than initial"), std::string::npos);
}

TEST(ReportBuildTest, AnInterruptedTuneIsNotCalledUnimprovedAndAnInfeasibleOneSaysWhy) {
  ordered_json t = TuneRun();
  t["interrupted"] = true;
  t["initial_cost"] = 2.906;
  t["best_cost"] = 1.322;
  BuiltReport r = TuneReport(t);
  EXPECT_EQ(r.markdown.find("did not improve"), std::string::npos) << r.markdown;
  EXPECT_NE(r.markdown.find("interrupted before the budget was spent"), std::string::npos) << r.markdown;
  t = TuneRun();
  t["feasible"] = false;
  t["infeasibility"] = {"hard goal saturation_fraction fails in scenario 'nominal': 0.01 against the target 1e-06"};
  r = TuneReport(t);
  EXPECT_NE(r.markdown.find("not feasible: hard goal saturation_fraction fails in scenario 'nominal'"),
            std::string::npos)
      << r.markdown;
}

TEST(ReportTrialsTest, ParsesRecordsAndSkipsHeaderMarkersAndTornLines) {
  const std::string text =
      "{\"fingerprint\":\"ab\",\"format\":2}\n"
      "{\"start\":-1,\"index\":0,\"stage\":-1,\"u\":[0.5,0.5],\"cost\":2.5,\"constraints\":[3.0],\"feasible\":false}\n"
      "{\"start\":0,\"index\":0,\"stage\":0,\"u\":[0.1,0.9],\"cost\":null,\"constraints\":[null],\"feasible\":false}\n"
      "{\"resumed\":2}\n"
      "{\"start\":0,\"index\":1,\"stage\":0,\"u\":[0.2,0.8],\"cost\":1.5,\"constraints\":[-0.5],\"feasible\":true}\n"
      "{\"start\":0,\"index\":2,\"st";  // torn by a kill
  const std::vector<Trial> t = ParseTrials(text);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].start, -1);
  EXPECT_DOUBLE_EQ(t[0].violation, 3.0);
  EXPECT_TRUE(std::isnan(t[1].cost)) << "a null cost is a failed run";
  EXPECT_TRUE(std::isinf(t[1].violation)) << "a null constraint is a failed run";
  EXPECT_TRUE(t[2].feasible);
  EXPECT_EQ(t[2].violation, 0.0) << "a met constraint is no violation";
  EXPECT_EQ(t[2].u, (std::vector<double>{0.2, 0.8}));
}

TEST(ReportTrialsTest, TrialsAreInStartAndIndexOrderAndOutOfRangeRecordsAreSkipped) {
  // Parallel starts append in the order they finish; the report must not depend on it.
  const std::string text =
      R"({"start":1,"index":0,"stage":0,"u":[0.1],"cost":1.0,"constraints":[],"feasible":true})" "\n"
      R"({"start":0,"index":1,"stage":0,"u":[0.2],"cost":1.0,"constraints":[],"feasible":true})" "\n"
      R"({"start":1e30,"index":0,"stage":0,"u":[0.3],"cost":1.0,"constraints":[],"feasible":true})" "\n"
      R"({"start":0,"index":0,"stage":0,"u":[0.4],"cost":1.0,"constraints":[],"feasible":true})" "\n"
      R"({"start":-1,"index":0,"stage":-1,"u":[0.5],"cost":1.0,"constraints":[],"feasible":true})" "\n";
  const std::vector<Trial> t = ParseTrials(text);
  ASSERT_EQ(t.size(), 4u) << "start 1e30 is not a record of this format";
  const std::vector<std::pair<int, int>> order = {{t[0].start, t[0].index}, {t[1].start, t[1].index},
                                                  {t[2].start, t[2].index}, {t[3].start, t[3].index}};
  EXPECT_EQ(order, (std::vector<std::pair<int, int>>{{-1, 0}, {0, 0}, {0, 1}, {1, 0}}));
}

TEST(ReportPlotsTest, PanelsWithoutDrawablePointsSayNoDataEvenOnLogAxes) {
  // A log panel whose series are all empty, and a panel whose only points are beyond what
  // gnuplot reads (|v| > 9e307), render as "no data" instead of failing; a series with some
  // drawable points keeps them.
  FigureSpec f{"robust", "Robust", "", 1, 3, 1200, 400, {}};
  Panel empty{"empty", "x", "y", {{"none", {}, {}, SeriesKind::kLine, 0, {}}}, false, true, true, {}, {}};
  Panel huge{"huge", "x", "y", {{"big", {0, 1}, {1e308, -1e308}, SeriesKind::kPoints, 0, {}}}, false, false, false, {}, {}};
  Panel mixed{"mixed", "x", "y", {{"some", {0, 1, 2}, {1, 1e308, 2}, SeriesKind::kLine, 0, {}}}, false, true, false, {}, {}};
  f.panels = {empty, huge, mixed};
  const std::string gnuplot = FindProgram("gnuplot");
  if (gnuplot.empty()) GTEST_SKIP() << "gnuplot is not installed";
  std::string svg;
  ASSERT_NO_THROW(svg = RenderFigureSvg(f, gnuplot));
  EXPECT_EQ(Count(svg, "no data"), 2u) << svg.substr(0, 2000);
  const std::string script = GnuplotScript(f, "out.svg");
  EXPECT_EQ(script.find("1e+308"), std::string::npos) << "an undrawable value reached gnuplot";
}

TEST(ReportTrialsTest, EveryEvaluationAndTheParallelCoordinatesComeFromTheJournal) {
  TempDir tmp;
  fs::copy_file(SourceDir() / "problems" / "smoke.yaml", tmp / "problem.yaml");
  ordered_json tune = TuneRun();
  tune["starts"] = ordered_json::array({{{"evaluations", 3}}});
  tune["parameters"] = ordered_json::array({{{"name", "K1"}, {"min", 1.0}, {"max", 100.0}, {"scale", "log"}, {"initial", 10.0}, {"tuned", 1.0}},
                                            {{"name", "L1"}, {"min", 0.0}, {"max", 4.0}, {"scale", "linear"}, {"initial", 1.0}, {"tuned", 3.0}}});
  WriteText(tmp / "tune.json", tune.dump(2));
  std::string journal = "{\"fingerprint\":\"ab\",\"format\":2}\n";
  const char* records[] = {
      R"({"start":-1,"index":0,"stage":-1,"u":[0.5,0.25],"cost":4.0,"constraints":[2.0],"feasible":false})",
      R"({"start":0,"index":0,"stage":0,"u":[0.9,0.1],"cost":3.0,"constraints":[0.5],"feasible":false})",
      R"({"start":0,"index":1,"stage":0,"u":[0.1,0.7],"cost":2.0,"constraints":[-1.0],"feasible":true})",
      R"({"start":0,"index":2,"stage":0,"u":[0.0,0.75],"cost":1.0,"constraints":[-1.0],"feasible":true})"};
  for (const char* r : records) journal += std::string(r) + "\n";
  WriteText(tmp / "journal.jsonl", journal);
  ReportContext ctx;
  ctx.simulate_traces = false;
  const BuiltReport r = BuildReport(tmp.path().string(), ctx);
  const auto figure = [&r](const std::string& id) -> std::string {
    for (const auto& [name, svg] : r.figures) {
      if (name == id + ".svg") return svg;
    }
    return "";
  };
  EXPECT_NE(r.markdown.find("All 4 evaluations of journal.jsonl (2 infeasible)"), std::string::npos) << r.markdown;
  EXPECT_NE(r.markdown.find("smallest violation so far"), std::string::npos) << r.markdown;
  const std::string trials = figure("trials");
  ASSERT_FALSE(trials.empty());
  EXPECT_NE(trials.find("best feasible so far"), std::string::npos);
  EXPECT_NE(trials.find("smallest violation so far"), std::string::npos);
  const std::string parallel = figure("parallel_gains");
  ASSERT_FALSE(parallel.empty());
  for (const char* label : {"K1", "L1", "tuned gains", "initial gains", "best 1 feasible", "infeasible"}) {
    EXPECT_NE(parallel.find(label), std::string::npos) << label;
  }
  // Without a journal neither figure is drawn (and nothing else breaks).
  fs::remove(tmp / "journal.jsonl");
  const BuiltReport none = BuildReport(tmp.path().string(), ctx);
  EXPECT_EQ(none.markdown.find("Every evaluation"), std::string::npos);
  EXPECT_EQ(none.markdown.find("parallel coordinates"), std::string::npos);
}

TEST(ReportBuildTest, ATuneReportShowsEveryScenarioAndItsTunedTraceFiles) {
  TempDir tmp;
  // Two scenarios, each with its trace file as tune writes them.
  const problem::Problem p = problem::LoadProblemFile((SourceDir() / "problems" / "quad_450.yaml").string());
  ASSERT_GE(p.scenarios.size(), 2u);
  fs::copy_file(SourceDir() / "problems" / "quad_450.yaml", tmp / "problem.yaml");
  WriteText(tmp / "tune.json", TuneRun().dump(2));
  const std::string header = "t_s,x_m,y_m,z_m,ex_m,ey_m,ez_m\n0,0,0,0,0.1,0,0\n1,0,0,0,0.05,0,0\n2,0,0,0,0.01,0,0\n";
  WriteText(tmp / "trace.csv", header);
  WriteText(tmp / ("trace_" + p.scenarios[1].name + ".csv"), header);
  ReportContext ctx;
  ctx.simulate_traces = false;
  const BuiltReport r = BuildReport(tmp.path().string(), ctx);
  EXPECT_NE(r.markdown.find("Scenario " + p.scenarios[1].name), std::string::npos) << r.markdown;
  EXPECT_NE(r.markdown.find("\"tuned\" trace_" + p.scenarios[1].name + ".csv"), std::string::npos) << r.markdown;
  EXPECT_EQ(r.markdown.find("the figures show the first scenario"), std::string::npos) << r.markdown;
}

}  // namespace
}  // namespace quadtune::report

// The report's parts in process: number formatting (never NaN), decimation, the gnuplot
// script (lines told apart without colour, units on the axes), the renderers' escaping, and
// the report of hand-made run directories: a certificate with declared bounds, trajectory
// evidence and unbounded suprema; one for other gains; a run with only a certificate.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "report/report_runs.h"
#include "report/document.h"
#include "report/format.h"
#include "report/plots.h"
#include "report/report_internal.h"

namespace quadtune::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using ::quadtune::testing::ReadText;
using ::quadtune::testing::SourceDir;
using ::quadtune::testing::TempDir;
using ::quadtune::testing::WriteText;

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

}  // namespace
}  // namespace quadtune::report

// report.html in a real browser: headless Chromium opens it from disk with the network off,
// dumps the DOM and takes a screenshot. The page must load (no console error, no failed
// resource), hold the verdict box, every figure report.json lists (one inline <svg> each) and
// every table with rows, and no "NaN"; the screenshot must be a real PNG. The run has
// everything a report can show: tune (small budget) + verify of the tuned gains.
//
// Skipped (GTEST_SKIP) only when /usr/bin/chromium is absent; setup.sh installs it, so CI runs
// it. QUADTUNE_REPORT_SCREENSHOT=path keeps a copy of the screenshot.
#include <nlohmann/json.hpp>

#include "report/report_runs.h"

namespace quadtune::testing {
namespace {

using nlohmann::ordered_json;

constexpr const char* kChromium = "/usr/bin/chromium";

std::size_t Count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

TEST(ReportBrowserTest, OpensOfflineWithEveryFigureAndTable) {
  QUADTUNE_REQUIRE_BINARY();
  if (!fs::exists(kChromium)) {
    GTEST_SKIP() << kChromium << " is not installed (Debian package chromium; bash setup.sh "
                 "installs it): the browser check of report.html did not run";
  }
  TempDir tmp;
  const fs::path run = tmp / "run";
  ASSERT_TRUE(MakeTuneRun(run, tmp.path()));
  ASSERT_TRUE(Quadtune({"report", run.string()}, tmp.path()));
  const std::string html = ReadText(run / "report.html");
  const ordered_json meta = ordered_json::parse(ReadText(run / "report.json"));

  // Self-contained: no script, no stylesheet or image or font from elsewhere. The only URLs
  // are the SVG namespace names (attributes, never fetched).
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(html.find("url(http"), std::string::npos);
  std::string stripped = html;
  ReplaceAll(&stripped, "xmlns=\"http://www.w3.org/2000/svg\"", "");
  ReplaceAll(&stripped, "xmlns:xlink=\"http://www.w3.org/1999/xlink\"", "");
  EXPECT_EQ(stripped.find("http://"), std::string::npos);
  EXPECT_EQ(stripped.find("https://"), std::string::npos);
  EXPECT_NE(html.find("@media print"), std::string::npos);
  EXPECT_NE(html.find("@page"), std::string::npos);

  const fs::path profile = tmp / "chromium-profile";
  const fs::path png = tmp / "screenshot.png";
  const fs::path dom = tmp / "dom.html";
  const fs::path log = tmp / "chromium.log";
  fs::create_directories(profile);
  // Network off: no background, component, sync or first-run traffic, a fresh profile, and
  // a proxy that points nowhere so that any request the page made would fail (and be logged).
  const std::string cmd =
      std::string("DBUS_SESSION_BUS_ADDRESS=/dev/null timeout 60 ") + kChromium +
      " --headless --no-sandbox --disable-gpu --disable-background-networking"
      " --disable-component-update --disable-sync --no-first-run"
      " --proxy-server=127.0.0.1:9 --enable-logging=stderr --v=0"
      " --user-data-dir=" + ShellQuote(profile.string()) +
      " --window-size=1280,2000 --screenshot=" + ShellQuote(png.string()) +
      " --dump-dom " + ShellQuote("file://" + (run / "report.html").string()) + " >" +
      ShellQuote(dom.string()) + " 2>" + ShellQuote(log.string()) + " </dev/null";
  const int status = std::system(cmd.c_str());
  const std::string console = ReadText(log);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "chromium failed (status " << status << "):\n" << console.substr(0, 4000);

  // The page loaded: a DOM with the verdict box, every figure and every table.
  const std::string d = ReadText(dom);
  ASSERT_GT(d.size(), 10000u) << "empty DOM";
  EXPECT_NE(d.find("id=\"verdict\""), std::string::npos);
  EXPECT_NE(d.find("Are these gains good and safe?"), std::string::npos);
  EXPECT_NE(d.find("id=\"verdict-table\""), std::string::npos);
  ASSERT_TRUE(meta.contains("figures"));
  const std::size_t figures = meta["figures"].size();
  EXPECT_GE(figures, 10u) << "8 time-response figures + convergence + Pareto";
  EXPECT_EQ(Count(d, "<svg"), figures);
  EXPECT_EQ(Count(d, "</svg>"), figures);
  for (const auto& f : meta["figures"]) {
    const std::string id = f["id"].get<std::string>();
    const std::size_t at = d.find("id=\"fig-" + id + "\"");
    ASSERT_NE(at, std::string::npos) << "figure " << id;
    // Every figure draws data: gnuplot writes one <path> per series and more for axes.
    const std::size_t end = d.find("</figure>", at);
    EXPECT_GT(Count(d.substr(at, end - at), "<path"), 10u) << "figure " << id << " looks empty";
  }
  for (const char* section : {"reproduce", "problem", "results", "gains", "goals", "tuning",
                              "certificate", "figures"}) {
    EXPECT_NE(d.find("<section id=\"" + std::string(section) + "\""), std::string::npos) << section;
  }
  ASSERT_TRUE(meta.contains("tables"));
  for (const auto& t : meta["tables"]) {
    const std::string id = t["id"].get<std::string>();
    const std::size_t at = d.find("<table id=\"" + id + "\"");
    ASSERT_NE(at, std::string::npos) << "table " << id;
    const std::size_t end = d.find("</table>", at);
    EXPECT_GE(Count(d.substr(at, end - at), "<tr>"), 2u) << "table " << id << " has no rows";
  }
  EXPECT_NE(d.find("id=\"assumption-ledger\""), std::string::npos);
  EXPECT_EQ(d.find("NaN"), std::string::npos);
  EXPECT_EQ(d.find(">nan<"), std::string::npos);
  // No console error of the page, no resource that failed to load.
  EXPECT_EQ(console.find("Uncaught"), std::string::npos) << console.substr(0, 4000);
  EXPECT_EQ(console.find("Failed to load resource"), std::string::npos) << console.substr(0, 4000);
  EXPECT_EQ(console.find("net::ERR_"), std::string::npos) << console.substr(0, 4000);

  // The screenshot: a PNG of the window, with something drawn (a blank 1280x2000 PNG
  // compresses to a few kB).
  ASSERT_TRUE(fs::exists(png));
  const std::string bytes = ReadText(png);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_GT(bytes.size(), 50000u) << "the screenshot looks blank";
  if (const char* keep = std::getenv("QUADTUNE_REPORT_SCREENSHOT"); keep && *keep) {
    fs::copy_file(png, keep, fs::copy_options::overwrite_existing);
  }
}

}  // namespace
}  // namespace quadtune::testing

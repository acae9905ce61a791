// report.html in a real browser: headless Chromium opens it from disk with the network off,
// dumps the DOM and takes a screenshot. The page must load (no console error, no failed
// resource), hold the verdict box, every figure report.json lists (one inline <svg> each) and
// every table with rows, and no "NaN"; the screenshot must be a real PNG. The run has
// everything a report can show: tune (small budget) + verify of the tuned gains.
//
// Skipped (GTEST_SKIP) only when /usr/bin/chromium is absent; setup.sh installs it, so CI runs
// it. QUADTUNE_REPORT_SCREENSHOT=path keeps a copy of the screenshot.
#include <fstream>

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

// Layout in a real browser at two widths. A desktop window of 1280 x 1000 px: the first screen
// holds the verdict and, below it, the whole before/after time response. At the desktop width and
// at the printable width of A4 (210 mm less the report's 2 x 12 mm @page margins, 186 mm = 703 px
// at 96 px/in), in screen media: no table, figure or code block runs past the page. The narrow
// width applies the report's max-width rule for small windows, whose wrapping the print rule
// repeats (with smaller type); print media itself is exercised only by printing to PDF below,
// which must give a PDF. The report has no script,
// so a measuring page of the test's own opens it twice in iframes (file access between local
// files allowed) and writes what it measured into its DOM, which --dump-dom returns. Printing
// to PDF must give a PDF.
TEST(ReportBrowserTest, FirstScreenIsVerdictAndResponseAndNothingRunsPastThePage) {
  QUADTUNE_REQUIRE_BINARY();
  if (!fs::exists(kChromium)) {
    GTEST_SKIP() << kChromium << " is not installed (Debian package chromium; bash setup.sh "
                 "installs it): the browser layout check of report.html did not run";
  }
  TempDir tmp;
  const fs::path run = tmp / "run";
  ASSERT_TRUE(MakeTuneRun(run, tmp.path(), /*verify=*/false));
  ASSERT_TRUE(Quadtune({"report", run.string()}, tmp.path()));
  constexpr int kDesktopWidth = 1280, kDesktopHeight = 1000, kPrintWidth = 703;
  const std::string url = "file://" + (run / "report.html").string();
  const fs::path page = tmp / "measure.html";
  {
    std::ofstream out(page);
    out << "<!DOCTYPE html><html><body>\n"
        << "<iframe id=\"desktop\" src=\"" << url << "\" style=\"width:" << kDesktopWidth << "px;height:"
        << kDesktopHeight << "px;border:0\"></iframe>\n"
        << "<iframe id=\"print\" src=\"" << url << "\" style=\"width:" << kPrintWidth
        << "px;height:1000px;border:0\"></iframe>\n<pre id=\"out\">pending</pre>\n"
        << R"JS(<script>
window.onload = function() {
  var out = {};
  ['desktop', 'print'].forEach(function(k) {
    try {
      var doc = document.getElementById(k).contentDocument;
      var box = function(sel) {
        var e = doc.querySelector(sel);
        if (!e) return null;
        var b = e.getBoundingClientRect();
        return {top: b.top, bottom: b.bottom};
      };
      var width = doc.documentElement.clientWidth, over = [];
      // A box past the page, or text past its box (a long path in a paragraph).
      doc.querySelectorAll('body *').forEach(function(e) {
        if (e.parentElement && e.parentElement.closest('svg')) return;  // the svg box is checked
        var text_over = e.clientWidth > 0 && e.scrollWidth > e.clientWidth + 1 && e.tagName != 'PRE';
        if (e.getBoundingClientRect().right > width + 1 || text_over) {
          over.push(e.tagName + '#' + (e.id || '') + ' ' + (e.textContent || '').slice(0, 50));
        }
      });
      out[k] = {verdict: box('#verdict'), response: box('#fig-response svg'), over: over,
                scroll: doc.documentElement.scrollWidth, client: width};
    } catch (err) { out[k] = {error: String(err)}; }
  });
  document.getElementById('out').textContent = 'MEASURED' + JSON.stringify(out) + 'END';
};
</script></body></html>
)JS";
  }
  const fs::path profile = tmp / "chromium-profile";
  fs::create_directories(profile);
  const std::string flags =
      std::string("DBUS_SESSION_BUS_ADDRESS=/dev/null timeout 90 ") + kChromium +
      " --headless --no-sandbox --disable-gpu --disable-background-networking"
      " --disable-component-update --disable-sync --no-first-run --proxy-server=127.0.0.1:9"
      " --user-data-dir=" + ShellQuote(profile.string());
  const fs::path dom = tmp / "measure_dom.html";
  const std::string measure = flags + " --allow-file-access-from-files --window-size=2200,1200 --dump-dom " +
                              ShellQuote("file://" + page.string()) + " >" + ShellQuote(dom.string()) +
                              " 2>/dev/null </dev/null";
  int status = std::system(measure.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "chromium failed (status " << status << ")";
  const std::string d = ReadText(dom);
  const std::size_t a = d.find("MEASURED"), b = d.find("END", a);
  ASSERT_TRUE(a != std::string::npos && b != std::string::npos) << d.substr(0, 2000);
  const ordered_json m = ordered_json::parse(d.substr(a + 8, b - a - 8));
  for (const char* k : {"desktop", "print"}) {
    ASSERT_TRUE(m.contains(k) && !m[k].contains("error")) << m.dump();
    EXPECT_TRUE(m[k]["over"].empty()) << k << ": runs past the page: " << m[k]["over"].dump();
    EXPECT_LE(m[k]["scroll"].get<double>(), m[k]["client"].get<double>()) << k << ": the page scrolls sideways";
    ASSERT_TRUE(m[k]["response"].is_object()) << k << ": no before/after response figure";
    EXPECT_LT(m[k]["verdict"]["bottom"].get<double>(), m[k]["response"]["top"].get<double>()) << k;
  }
  EXPECT_LE(m["desktop"]["response"]["bottom"].get<double>(), kDesktopHeight)
      << "the before/after response does not fit on the first screen: " << m["desktop"].dump();

  const fs::path pdf = tmp / "report.pdf";
  const std::string print = flags + " --no-pdf-header-footer --print-to-pdf=" + ShellQuote(pdf.string()) + " " +
                            ShellQuote(url) + " >/dev/null 2>&1 </dev/null";
  status = std::system(print.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "chromium --print-to-pdf failed (status " << status << ")";
  const std::string bytes = ReadText(pdf);
  EXPECT_EQ(bytes.substr(0, 5), "%PDF-");
  // Twenty-odd vector figures: far above the few kB of an empty PDF.
  EXPECT_GT(bytes.size(), 200000u) << "the printed report looks empty";
}

}  // namespace
}  // namespace quadtune::testing

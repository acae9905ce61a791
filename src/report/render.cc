// HTML and Markdown renderers of the report document.
#include <cctype>
#include <cstdlib>
#include <sstream>

#include "report/document.h"

namespace quadtune::report {

namespace {

std::string Escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

const char* MarkClass(Mark m) {
  switch (m) {
    case Mark::kGood: return "good";
    case Mark::kWarn: return "warn";
    case Mark::kBad: return "bad";
    case Mark::kInfo: return "info";
    case Mark::kNone: return "";
  }
  return "";
}

/// Markdown table cell: no newlines, pipes escaped.
std::string MdCell(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|') {
      o += "\\|";
    } else if (c == '\n') {
      o += ' ';
    } else {
      o += c;
    }
  }
  return o;
}

std::string CellText(const Cell& c) {
  if (c.mark == Mark::kNone) return c.text;
  if (c.text.empty()) return MarkLabel(c.mark);
  return MarkLabel(c.mark) + ": " + c.text;
}

constexpr const char* kCss = R"CSS(
:root { --good:#1a7f37; --warn:#9a6700; --bad:#cf222e; --info:#57606a; --line:#d0d7de; }
* { box-sizing: border-box; }
body { font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; color:#1f2328;
       margin: 0 auto; max-width: 1180px; padding: 18px 24px 40px; font-size: 15px;
       line-height: 1.45; background:#fff; overflow-wrap: break-word; }
header h1 { font-size: 1.55em; margin: 0 0 2px; }
header p.sub { margin: 0 0 12px; color: var(--info); }
h2 { font-size: 1.25em; border-bottom: 1px solid var(--line); padding-bottom: 3px;
     margin: 28px 0 10px; }
h3 { font-size: 1.05em; margin: 18px 0 6px; }
table { border-collapse: collapse; margin: 6px 0 4px; font-size: 0.92em; }
th, td { border: 1px solid var(--line); padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f6f8fa; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
caption { caption-side: top; text-align: left; font-weight: bold; padding: 4px 0; }
p.note { color: var(--info); font-size: 0.88em; margin: 2px 0 10px; }
pre { background: #f6f8fa; border: 1px solid var(--line); padding: 8px 10px; overflow-x: auto;
      white-space: pre-wrap; word-break: break-all; font-size: 0.88em; }
.mark { font-weight: bold; white-space: nowrap; }
.good { color: var(--good); } .warn { color: var(--warn); } .bad { color: var(--bad); }
.info { color: var(--info); }
#verdict { border: 3px solid var(--info); border-radius: 6px; padding: 10px 16px 12px;
           margin: 6px 0 18px; }
#verdict.v-good { border-color: var(--good); background: #f3fbf5; }
#verdict.v-warn { border-color: var(--warn); background: #fffaf0; }
#verdict.v-bad { border-color: var(--bad); background: #fff6f6; }
#verdict td { background: #fff; }
#verdict h2 { border: none; margin: 0 0 4px; padding: 0; font-size: 1.15em; color: #1f2328; }
#verdict p.answer { font-size: 1.12em; font-weight: bold; margin: 0 0 8px; }
#verdict table { width: 100%; font-size: 0.95em; }
#verdict td:first-child { width: 8.5em; }
#verdict td:nth-child(2) { width: 13em; font-weight: bold; }
figure { margin: 10px 0 18px; break-inside: avoid; page-break-inside: avoid; }
figure svg { width: 100%; height: auto; display: block; border: 1px solid var(--line); }
figcaption { font-size: 0.9em; color: #3b434b; margin-top: 4px; }
figcaption b { color: #1f2328; }
nav ol { columns: 2; margin: 4px 0 0; padding-left: 1.4em; font-size: 0.92em; }
/* Narrow windows and paper: wide tables (goals per scenario, sensitivities) wrap inside their
   cells instead of running past the page; overflow-wrap: anywhere lets a cell shrink below its
   longest word. */
@media (max-width: 900px) {
  body { padding: 10px 8px 30px; font-size: 13px; }
  table { font-size: 0.85em; }
  th, td { padding: 2px 4px; overflow-wrap: anywhere; }
}
@page { size: auto; margin: 14mm 12mm 14mm 12mm; }
@media print {
  body { max-width: none; padding: 0; font-size: 10pt; }
  * { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
  h2 { break-after: avoid; page-break-after: avoid; }
  h3 { break-after: avoid; page-break-after: avoid; }
  table { break-inside: auto; font-size: 8pt; } tr { break-inside: avoid; page-break-inside: avoid; }
  th, td { padding: 1px 3px; overflow-wrap: anywhere; }
  thead { display: table-header-group; }
  #verdict { break-inside: avoid; page-break-inside: avoid; }
  figure svg { max-height: 235mm; width: auto; max-width: 100%; margin: 0 auto; border: none; }
  nav { display: none; }
  pre { white-space: pre-wrap; }
}
)CSS";

/// A number, optionally signed, with at most a short unit after it ("4.34 kg", "-19%").
bool IsNumber(const std::string& s) {
  if (s.empty()) return false;
  const char* b = s.c_str();
  char* e = nullptr;
  (void)std::strtod(b, &e);
  if (e == b) return false;
  const std::string rest = s.substr(static_cast<std::size_t>(e - b));
  return rest.size() <= 8 && rest.find_first_of(",(") == std::string::npos;
}

void HtmlTable(std::ostringstream& o, const Table& t) {
  o << "<table id=\"" << Escape(t.id) << "\" class=\"data\">\n";
  if (!t.caption.empty()) o << "<caption>" << Escape(t.caption) << "</caption>\n";
  o << "<thead><tr>";
  for (const auto& h : t.header) o << "<th>" << Escape(h) << "</th>";
  o << "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    o << "<tr>";
    for (std::size_t i = 0; i < row.size(); ++i) {
      const Cell& c = row[i];
      const bool numeric = i > 0 && c.mark == Mark::kNone && IsNumber(c.text);
      o << "<td" << (numeric ? " class=\"num\"" : "") << ">";
      if (c.mark != Mark::kNone) {
        o << "<span class=\"mark " << MarkClass(c.mark) << "\">" << Escape(MarkLabel(c.mark))
          << "</span>";
        if (!c.text.empty()) o << " " << Escape(c.text);
      } else {
        o << Escape(c.text);
      }
      o << "</td>";
    }
    o << "</tr>\n";
  }
  o << "</tbody></table>\n";
  if (!t.note.empty()) o << "<p class=\"note\">" << Escape(t.note) << "</p>\n";
}

}  // namespace

std::string MarkSymbol(Mark m) {
  switch (m) {
    case Mark::kGood: return "\u2713";
    case Mark::kWarn: return "!";
    case Mark::kBad: return "\u2717";
    case Mark::kInfo: return "\u2013";
    case Mark::kNone: return "";
  }
  return "";
}

std::string MarkLabel(Mark m) {
  switch (m) {
    case Mark::kGood: return "\u2713 pass";
    case Mark::kWarn: return "! caution";
    case Mark::kBad: return "\u2717 fail";
    case Mark::kInfo: return "\u2013 info";
    case Mark::kNone: return "";
  }
  return "";
}

std::string RenderHtml(const Document& doc) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<meta name=\"generator\" content=\"quadtune\">\n"
    << "<title>" << Escape(doc.title) << "</title>\n<style>" << kCss << "</style>\n</head>\n"
    << "<body>\n<header>\n<h1>" << Escape(doc.title) << "</h1>\n<p class=\"sub\">"
    << Escape(doc.subtitle) << "</p>\n</header>\n";
  const Verdict& v = doc.verdict;
  o << "<section id=\"verdict\" class=\"v-" << MarkClass(v.mark) << "\">\n"
    << "<h2>" << Escape(v.question) << "</h2>\n<p class=\"answer\"><span class=\"mark "
    << MarkClass(v.mark) << "\">" << Escape(MarkSymbol(v.mark)) << "</span> " << Escape(v.answer)
    << "</p>\n<table id=\"verdict-table\">\n<tbody>\n";
  for (const auto& it : v.items) {
    o << "<tr><td><span class=\"mark " << MarkClass(it.mark) << "\">" << Escape(MarkLabel(it.mark))
      << "</span></td><td>" << Escape(it.check) << "</td><td>" << Escape(it.finding)
      << "</td></tr>\n";
  }
  o << "</tbody></table>\n</section>\n";
  // The first screen is the verdict and the time response (a "response" section leading the
  // document); the contents follow them.
  const auto contents = [&o, &doc]() {
    o << "<nav><b>Contents</b><ol>\n";
    for (const auto& s : doc.sections) {
      o << "<li><a href=\"#" << Escape(s.id) << "\">" << Escape(s.title) << "</a></li>\n";
    }
    o << "</ol></nav>\n";
  };
  const bool response_first = !doc.sections.empty() && doc.sections.front().id == "response";
  if (!response_first) contents();
  bool first_section = true;
  for (const auto& s : doc.sections) {
    o << "<section id=\"" << Escape(s.id) << "\">\n<h2>" << Escape(s.title) << "</h2>\n";
    for (const auto& b : s.blocks) {
      switch (b.kind) {
        case Block::Kind::kParagraph: o << "<p>" << Escape(b.text) << "</p>\n"; break;
        case Block::Kind::kSubheading: o << "<h3>" << Escape(b.text) << "</h3>\n"; break;
        case Block::Kind::kCode: o << "<pre>" << Escape(b.text) << "</pre>\n"; break;
        case Block::Kind::kList:
          o << "<ul>\n";
          for (const auto& i : b.items) o << "<li>" << Escape(i) << "</li>\n";
          o << "</ul>\n";
          break;
        case Block::Kind::kTable: HtmlTable(o, b.table); break;
        case Block::Kind::kFigure:
          o << "<figure id=\"fig-" << Escape(b.figure.id) << "\">\n" << b.figure.svg
            << "\n<figcaption><b>" << Escape(b.figure.title) << ".</b> "
            << Escape(b.figure.caption) << "</figcaption>\n</figure>\n";
          break;
      }
    }
    o << "</section>\n";
    if (first_section && response_first) contents();
    first_section = false;
  }
  o << "</body>\n</html>\n";
  return o.str();
}

std::string RenderMarkdown(const Document& doc, const std::string& figure_dir) {
  std::ostringstream o;
  o << "# " << doc.title << "\n\n" << doc.subtitle << "\n\n";
  const Verdict& v = doc.verdict;
  o << "## " << v.question << "\n\n**" << MarkSymbol(v.mark) << " " << v.answer
    << "**\n\n| | Check | Finding |\n|---|---|---|\n";
  for (const auto& it : v.items) {
    o << "| " << MarkLabel(it.mark) << " | " << MdCell(it.check) << " | " << MdCell(it.finding)
      << " |\n";
  }
  o << "\n";
  for (const auto& s : doc.sections) {
    o << "## " << s.title << "\n\n";
    for (const auto& b : s.blocks) {
      switch (b.kind) {
        case Block::Kind::kParagraph: o << b.text << "\n\n"; break;
        case Block::Kind::kSubheading: o << "### " << b.text << "\n\n"; break;
        case Block::Kind::kCode: o << "```\n" << b.text << "\n```\n\n"; break;
        case Block::Kind::kList:
          for (const auto& i : b.items) o << "- " << i << "\n";
          o << "\n";
          break;
        case Block::Kind::kTable: {
          const Table& t = b.table;
          if (!t.caption.empty()) o << "**" << t.caption << "**\n\n";
          o << "|";
          for (const auto& h : t.header) o << " " << MdCell(h) << " |";
          o << "\n|";
          for (std::size_t i = 0; i < t.header.size(); ++i) o << "---|";
          o << "\n";
          for (const auto& row : t.rows) {
            o << "|";
            for (const auto& c : row) o << " " << MdCell(CellText(c)) << " |";
            o << "\n";
          }
          o << "\n";
          if (!t.note.empty()) o << t.note << "\n\n";
          break;
        }
        case Block::Kind::kFigure:
          o << "![" << b.figure.title << "](" << figure_dir << "/" << b.figure.id << ".svg)\n\n"
            << "*" << b.figure.title << ".* " << b.figure.caption << "\n\n";
          break;
      }
    }
  }
  return o.str();
}

}  // namespace quadtune::report

// Shared by the report tests: run directories of problems/smoke.yaml made with the quadtune
// binary, the golden-file comparison (numbers within a relative tolerance, the rest exact) and
// the normalisation that takes out what differs between machines (temporary paths, version).
#pragma once

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "integration/quadtune_process.h"

namespace quadtune::testing {

/// Runs quadtune; fails the test (returns false) on a crash or an unexpected exit code.
inline bool Quadtune(const std::vector<std::string>& args, const fs::path& capture, int expect = 0) {
  const ProcessResult r = RunQuadtune(args, capture);
  EXPECT_TRUE(r.exited && r.exit_code == expect) << r.Describe();
  return r.exited && r.exit_code == expect;
}

inline std::string Smoke() { return (SourceDir() / "problems" / "smoke.yaml").string(); }

/// simulate + verify of problems/smoke.yaml in `dir` (verify says not certified: exit 1). The
/// commands' own reports are off (--no-report): these tests are about `quadtune report DIR`.
inline bool MakeSimulateRun(const fs::path& dir, const fs::path& capture) {
  return Quadtune({"simulate", Smoke(), "--no-report", "--out", dir.string()}, capture) &&
         Quadtune({"verify", Smoke(), "--no-report", "--out", dir.string()}, capture, 1);
}

/// tune with a small budget, then verify of the tuned gains, in `dir` (--force: it replaces
/// the certificate tune wrote there).
inline bool MakeTuneRun(const fs::path& dir, const fs::path& capture, bool verify = true) {
  if (!Quadtune({"tune", Smoke(), "--budget", "60", "--quiet", "--no-report", "--out", dir.string()}, capture)) {
    return false;
  }
  if (!verify) return true;
  const ProcessResult r = RunQuadtune(
      {"verify", Smoke(), "--no-report", "--force", "--gains", (dir / "gains.yaml").string(), "--out",
       dir.string()},
      capture);
  EXPECT_TRUE(r.exited && (r.exit_code == 0 || r.exit_code == 1)) << r.Describe();
  return r.exited && (r.exit_code == 0 || r.exit_code == 1);
}

inline void ReplaceAll(std::string* s, const std::string& from, const std::string& to) {
  if (from.empty()) return;
  for (std::size_t p = s->find(from); p != std::string::npos; p = s->find(from, p + to.size())) {
    s->replace(p, from.size(), to);
  }
}

/// The machine-dependent parts out: the run directory's path and the version. The
/// certificate's prose explanation (verify's wording, not the report's) is cut after the
/// verdict, so that rewording it does not break these golden files.
inline std::string Normalise(std::string text, const fs::path& run_dir) {
  for (std::size_t p = text.find("\nVerdict: "); p != std::string::npos;
       p = text.find("\nVerdict: ", p + 1)) {
    const std::size_t cut = text.find("). ", p);
    const std::size_t eol = text.find('\n', p + 1);
    if (cut != std::string::npos && eol != std::string::npos && cut < eol) {
      text.replace(cut + 2, eol - cut - 2, " [explanation]");
    }
  }
  ReplaceAll(&text, run_dir.string(), "RUN_DIR");
  ReplaceAll(&text, SourceDir().string() + "/", "");
#ifdef QUADTUNE_EXPECTED_VERSION
  ReplaceAll(&text, "quadtune " QUADTUNE_EXPECTED_VERSION, "quadtune VERSION");
  ReplaceAll(&text, "\"" QUADTUNE_EXPECTED_VERSION "\"", "\"VERSION\"");
  ReplaceAll(&text, ": " QUADTUNE_EXPECTED_VERSION, ": VERSION");
#endif
  return text;
}

/// Whether `text` has "nan", "NaN", "inf" or "infinity" as a word (a printed non-finite number).
inline bool HasNonFiniteWord(const std::string& text) {
  std::string word;
  auto bad = [](std::string w) {
    for (char& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return w == "nan" || w == "inf" || w == "infinity" || w == "-nan";
  };
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      word += c;
    } else {
      if (bad(word)) return true;
      word.clear();
    }
  }
  return bad(word);
}

/// Splits text into tokens: numbers (as written) and runs of everything else.
struct Token {
  bool number = false;
  std::string text;
  double value = 0.0;
};

inline std::vector<Token> Tokenise(const std::string& s) {
  std::vector<Token> out;
  std::size_t i = 0;
  auto starts_number = [&](std::size_t k) {
    if (k >= s.size()) return false;
    if (std::isdigit(static_cast<unsigned char>(s[k]))) {
      // Not a digit glued to a word (K1, w_max^2, tau_d1 are text).
      return k == 0 || !(std::isalpha(static_cast<unsigned char>(s[k - 1])) || s[k - 1] == '_' ||
                         s[k - 1] == '^');
    }
    return false;
  };
  while (i < s.size()) {
    std::size_t j = i;
    if (starts_number(i)) {
      const char* b = s.c_str() + i;
      char* e = nullptr;
      const double v = std::strtod(b, &e);
      j = i + static_cast<std::size_t>(e - b);
      out.push_back({true, s.substr(i, j - i), v});
    } else {
      while (j < s.size() && !starts_number(j)) ++j;
      out.push_back({false, s.substr(i, j - i), 0.0});
    }
    i = j;
  }
  return out;
}

/// Line-by-line comparison; numbers agree within `rel` (relative) or 1e-9 (absolute), the
/// rest exactly. Returns the first difference, or "" when they agree.
inline std::string CompareText(const std::string& golden, const std::string& actual, double rel = 2e-3) {
  auto lines = [](const std::string& s) {
    std::vector<std::string> v;
    std::size_t a = 0;
    while (a <= s.size()) {
      const std::size_t b = s.find('\n', a);
      v.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    return v;
  };
  const auto g = lines(golden), a = lines(actual);
  for (std::size_t k = 0; k < std::max(g.size(), a.size()); ++k) {
    const std::string gl = k < g.size() ? g[k] : "<end of file>";
    const std::string al = k < a.size() ? a[k] : "<end of file>";
    if (gl == al) continue;
    const auto gt = Tokenise(gl), at = Tokenise(al);
    bool same = gt.size() == at.size();
    for (std::size_t t = 0; same && t < gt.size(); ++t) {
      if (gt[t].number != at[t].number) {
        same = false;
      } else if (gt[t].number) {
        const double x = gt[t].value, y = at[t].value;
        same = std::fabs(x - y) <= 1e-9 || std::fabs(x - y) <= rel * std::max(std::fabs(x), std::fabs(y));
      } else {
        same = gt[t].text == at[t].text;
      }
    }
    if (!same) {
      return "line " + std::to_string(k + 1) + ":\n  golden: " + gl + "\n  actual: " + al;
    }
  }
  return "";
}

/// Compares `actual` with the golden file, or rewrites it under QUADTUNE_UPDATE_GOLDEN=1.
inline void ExpectGolden(const std::string& name, const std::string& actual) {
  const fs::path path = SourceDir() / "tests" / "data" / "golden" / "report" / name;
  const char* update = std::getenv("QUADTUNE_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    fs::create_directories(path.parent_path());
    WriteText(path, actual);
    std::cout << "rewrote " << path << "\n";
    return;
  }
  ASSERT_TRUE(fs::exists(path)) << path << " is missing; make it with QUADTUNE_UPDATE_GOLDEN=1";
  const std::string diff = CompareText(ReadText(path), actual);
  EXPECT_EQ(diff, "") << name << " differs from " << path
                      << " (if the change is intended, rerun with QUADTUNE_UPDATE_GOLDEN=1 and "
                         "review the diff)";
}

}  // namespace quadtune::testing

#include "problem/yaml_reader.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

namespace quadtune::problem::internal {

int EditDistance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

void YamlReader::Remember(const std::string& path, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line >= 0) marks_[path] = {m.line + 1, m.column + 1};
}

void YamlReader::LocatePath(const std::string& path, ValidationError* e) const {
  // Longest remembered prefix of the path ("a.b[2]" -> "a.b[2]", "a.b", "a").
  std::string p = path;
  while (!p.empty()) {
    if (auto it = marks_.find(p); it != marks_.end()) {
      e->line = it->second.first;
      e->column = it->second.second;
      return;
    }
    const std::size_t cut = p.find_last_of(".[");
    if (cut == std::string::npos) return;
    p.resize(cut);
  }
}

void YamlReader::Locate(const YAML::Node& node, const std::string& path,
                        ValidationError* e) const {
  // An absent node has no mark (and asking a zombie node for one throws): use the path's.
  // An empty value's mark is the next token, possibly lines below: use its key's position.
  if (!node.IsDefined() || (node.IsNull() && marks_.count(path))) {
    LocatePath(path, e);
    return;
  }
  const YAML::Mark m = node.Mark();
  if (m.line >= 0) {
    e->line = m.line + 1;
    e->column = m.column + 1;
  }
}

void YamlReader::Error(const YAML::Node& node, const std::string& path,
                       const std::string& message) {
  ValidationError e{.file = file_, .key_path = path, .message = message};
  Locate(node, path, &e);
  errors_.push_back(std::move(e));
}

void YamlReader::ErrorAt(const std::string& path, const std::string& message) {
  ErrorAtPositionOf(path, path, message);
}

void YamlReader::ErrorAtPositionOf(const std::string& position_of, const std::string& path,
                                   const std::string& message) {
  ValidationError e{.file = file_, .key_path = path, .message = message};
  LocatePath(position_of, &e);
  errors_.push_back(std::move(e));
}

void YamlReader::AddLocated(const std::vector<ValidationError>& errors) {
  for (const auto& e : errors) ErrorAt(e.key_path, e.message);
}

bool YamlReader::ExpectMap(const YAML::Node& node, const std::string& path,
                           std::initializer_list<const char*> allowed,
                           std::initializer_list<const char*> required,
                           std::initializer_list<const char*> retired) {
  if (!node.IsMap()) {
    Error(node, path.empty() ? "(top level)" : path,
          node.IsNull() ? "expected a mapping of keys, got nothing"
                        : "expected a mapping of keys");
    return false;
  }
  Remember(path, node);
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = it->first.Scalar();
    const std::string key_path = Join(path, key);
    if (!seen.insert(key).second) {
      Error(it->first, key_path, "duplicate key");
      continue;
    }
    Remember(key_path, it->second.IsNull() ? it->first : it->second);
    const auto is_key = [&](const char* a) { return key == a; };
    const bool known = std::any_of(allowed.begin(), allowed.end(), is_key) ||
                       std::any_of(retired.begin(), retired.end(), is_key);
    if (!known) {
      std::string best;
      int best_d = 3;
      for (const char* a : allowed) {
        const int d = EditDistance(key, a);
        if (d < best_d) {
          best_d = d;
          best = a;
        }
      }
      std::string msg = "unknown key";
      if (!best.empty()) msg += "; did you mean '" + best + "'?";
      std::string valid;
      for (const char* a : allowed) valid += std::string(valid.empty() ? "" : ", ") + a;
      msg += " (valid keys: " + valid + ")";
      Error(it->first, key_path, msg);
    }
  }
  for (const char* r : required) {
    if (!seen.count(r)) Error(node, Join(path, r), "missing required key");
  }
  return true;
}

bool YamlReader::Has(const YAML::Node& map, const char* key) const {
  return map.IsMap() && map[key].IsDefined();
}

namespace {

/// YAML 1.2 core-schema spellings of NaN and infinity (.nan, .NaN, .NAN, [+-].inf, ...).
bool IsYamlNanOrInf(const std::string& s) {
  std::string t = s;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.erase(0, 1);
  return t == ".inf" || t == ".Inf" || t == ".INF" ||
         ((s == t) && (t == ".nan" || t == ".NaN" || t == ".NAN"));
}

}  // namespace

bool YamlReader::AsDouble(const YAML::Node& node, const std::string& path, double* out) {
  if (node.IsNull()) {
    Error(node, path, "expected a number, got no value");
    return false;
  }
  if (!node.IsScalar()) {
    Error(node, path, "expected a number");
    return false;
  }
  const std::string& s = node.Scalar();
  // yaml-cpp accepts .nan/.inf; strtod accepts "nan", "inf" and overflows to inf: all rejected.
  if (IsYamlNanOrInf(s)) {
    Error(node, path, "expected a finite number, got '" + s + "'");
    return false;
  }
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0') {
    Error(node, path, "expected a number, got '" + s + "'");
    return false;
  }
  if (!std::isfinite(v) || errno == ERANGE) {
    Error(node, path, "expected a finite number, got '" + s + "'");
    return false;
  }
  *out = v;
  return true;
}

bool YamlReader::ReadDouble(const YAML::Node& map, const std::string& path, const char* key,
                            double* out) {
  if (!Has(map, key)) return false;
  return AsDouble(map[key], Join(path, key), out);
}

bool YamlReader::ReadInt(const YAML::Node& map, const std::string& path, const char* key,
                         long long* out) {
  if (!Has(map, key)) return false;
  const YAML::Node n = map[key];
  const std::string p = Join(path, key);
  if (!n.IsScalar()) {
    Error(n, p, n.IsNull() ? "expected an integer, got no value" : "expected an integer");
    return false;
  }
  const std::string& s = n.Scalar();
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end == s.c_str() || *end != '\0' || errno == ERANGE) {
    Error(n, p, "expected an integer, got '" + s + "'");
    return false;
  }
  *out = v;
  return true;
}

bool YamlReader::ReadUint64(const YAML::Node& map, const std::string& path, const char* key,
                            std::uint64_t* out) {
  if (!Has(map, key)) return false;
  const YAML::Node n = map[key];
  const std::string p = Join(path, key);
  if (!n.IsScalar()) {
    Error(n, p,
          n.IsNull() ? "expected an integer >= 0, got no value" : "expected an integer >= 0");
    return false;
  }
  const std::string& s = n.Scalar();
  // strtoull would accept leading blanks, a sign and wrap "-1" round to 2^64 - 1: digits only.
  const bool digits = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return c >= '0' && c <= '9';
  });
  if (!digits) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    const bool negative_number = !s.empty() && end != s.c_str() && *end == '\0' && v < 0.0;
    Error(n, p, negative_number ? "expected an integer >= 0, got '" + s + "'"
                                : "expected an integer, got '" + s + "'");
    return false;
  }
  errno = 0;
  const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
  if (errno == ERANGE) {
    Error(n, p, "expected an integer, got '" + s + "' (the largest is 2^64 - 1)");
    return false;
  }
  *out = static_cast<std::uint64_t>(v);
  return true;
}

bool YamlReader::ReadString(const YAML::Node& map, const std::string& path, const char* key,
                            std::string* out) {
  if (!Has(map, key)) return false;
  const YAML::Node n = map[key];
  if (!n.IsScalar()) {
    Error(n, Join(path, key), n.IsNull() ? "expected a string, got no value" : "expected a string");
    return false;
  }
  // Text is UTF-8: a file in another encoding is refused here, with the line, rather than
  // loaded and failing later (the JSON writers need UTF-8).
  const std::string& s = n.Scalar();
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    const int len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && i + static_cast<std::size_t>(len) <= s.size();
    for (int k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 0x2;
    if (ok && len > 1) {  // no overlong forms, no surrogates, nothing above U+10FFFF
      std::uint32_t cp = c & (0x7F >> len);
      for (int k = 1; k < len; ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
      ok = cp >= (len == 2 ? 0x80u : len == 3 ? 0x800u : 0x10000u) && cp <= 0x10FFFF &&
           !(cp >= 0xD800 && cp <= 0xDFFF);
    }
    if (!ok) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "expected UTF-8 text; byte 0x%02X at offset %zu is not", c, i);
      Error(n, Join(path, key), buf);
      return false;
    }
    i += static_cast<std::size_t>(len);
  }
  *out = s;
  return true;
}

bool YamlReader::ReadBool(const YAML::Node& map, const std::string& path, const char* key,
                          bool* out) {
  if (!Has(map, key)) return false;
  const YAML::Node n = map[key];
  const std::string& s = n.IsScalar() ? n.Scalar() : std::string();
  if (s == "true") {
    *out = true;
  } else if (s == "false") {
    *out = false;
  } else {
    Error(n, Join(path, key), "expected true or false");
    return false;
  }
  return true;
}

bool YamlReader::ReadNumbers(const YAML::Node& map, const std::string& path, const char* key,
                             int n, double* out) {
  if (!Has(map, key)) return false;
  const YAML::Node node = map[key];
  const std::string p = Join(path, key);
  if (!node.IsSequence()) {
    Error(node, p,
          "expected a list of " + std::to_string(n) + " numbers" +
              (node.IsNull() ? ", got no value" : ""));
    return false;
  }
  if (static_cast<int>(node.size()) != n) {
    Error(node, p,
          "expected " + std::to_string(n) + " numbers, got " + std::to_string(node.size()));
    return false;
  }
  bool ok = true;
  for (int i = 0; i < n; ++i) {
    ok = AsDouble(node[i], p + "[" + std::to_string(i) + "]", &out[i]) && ok;
  }
  return ok;
}

namespace {

/// 1-based numbers of the lines that are YAML document markers ('---' at column 0, alone or
/// followed by a blank).
std::vector<int> DocumentStartLines(const std::string& text) {
  std::vector<int> out;
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (line.rfind("---", 0) == 0 &&
        (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r')) {
      out.push_back(number);
    }
  }
  return out;
}

/// True when the quoted scalar whose opening quote is text[pos] has its closing quote.
bool QuoteIsClosed(const std::string& text, std::size_t pos) {
  const char quote = text[pos];
  for (std::size_t i = pos + 1; i < text.size(); ++i) {
    if (quote == '"' && text[i] == '\\') {
      ++i;  // an escape: skip the escaped character
    } else if (text[i] == quote) {
      if (quote == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
        ++i;  // '' is a single quote inside a single-quoted scalar
      } else {
        return true;
      }
    }
  }
  return false;
}

/// yaml-cpp 0.7 accepts a quoted scalar that runs to the end of the input without its closing
/// quote (it swallows the rest of the file). Every quoted scalar of the tree is checked from
/// its opening quote, which the parser's mark points at; the first one left open is returned.
bool FindUnclosedQuote(const YAML::Node& node, const std::string& text, std::size_t offset,
                       YAML::Mark* mark) {
  if (node.IsScalar()) {
    if (node.Tag() != "!") return false;  // a plain scalar: no quotes
    const YAML::Mark m = node.Mark();
    if (m.pos < 0) return false;
    const std::size_t pos = static_cast<std::size_t>(m.pos) + offset;
    if (pos >= text.size() || (text[pos] != '"' && text[pos] != '\'')) return false;
    if (QuoteIsClosed(text, pos)) return false;
    *mark = m;
    return true;
  }
  if (node.IsSequence()) {
    for (const auto& child : node) {
      if (FindUnclosedQuote(child, text, offset, mark)) return true;
    }
  } else if (node.IsMap()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (FindUnclosedQuote(it->first, text, offset, mark) ||
          FindUnclosedQuote(it->second, text, offset, mark)) {
        return true;
      }
    }
  }
  return false;
}

/// Document starts only: the walk of StuckAt.
class DocumentStarts : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    if (aliases++ == 0) first_alias = mark;
  }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  YAML::Mark start = YAML::Mark::null_mark();
  int aliases = 0;
  YAML::Mark first_alias = YAML::Mark::null_mark();
};

/// yaml-cpp 0.7 (Debian 12) never returns from YAML::LoadAll on some inputs -- a ',' outside
/// any flow collection, e.g. a file that is just ",": Parser::HandleNextDocument reports an
/// empty document without consuming the token, again and again, and LoadAll collects them
/// until memory runs out (found by tests/fuzz). Walks the documents first and returns true,
/// with the position, when a document starts where the previous one started (a real next
/// document starts after the previous one's '---' at least). Throws what the parser throws.
///
/// Also reports the first alias (`*name`) in `alias` (line < 0 when there is none): quadtune's
/// files never need one, and a few nested aliases of aliases expand into an exponentially large
/// document (a 2 KB "billion laughs" file kept the loader busy for minutes), so they are
/// refused before any node is built.
bool StuckAt(const std::string& text, YAML::Mark* mark, YAML::Mark* alias) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts h;
  int previous = -1;
  while (parser.HandleNextDocument(h)) {
    if (h.start.pos == previous) {
      *mark = h.start;
      return true;
    }
    previous = h.start.pos;
  }
  *alias = h.first_alias;
  if (h.aliases == 0) alias->line = -1;
  return false;
}

}  // namespace

bool ParseYaml(const std::string& text, const std::string& expected, YamlReader* reader,
               YAML::Node* root) {
  // YAML forbids tabs in indentation; say so plainly rather than with a parser message.
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  bool ok = true;
  while (std::getline(lines, line)) {
    ++number;
    const std::size_t first = line.find_first_not_of(' ');
    if (first != std::string::npos && line[first] == '\t') {
      reader->ErrorLine(number, static_cast<int>(first) + 1, "(indentation)",
                        "tab character in indentation; YAML allows spaces only");
      ok = false;
    }
  }
  if (!ok) return false;
  std::vector<YAML::Node> documents;
  try {
    YAML::Mark alias;
    if (YAML::Mark stuck; StuckAt(text, &stuck, &alias)) {
      reader->ErrorLine(stuck.line + 1, stuck.column + 1, "(syntax)",
                        "invalid YAML: the parser cannot go on from here (a ',' outside [...] "
                        "or {...}?)");
      return false;
    }
    if (alias.line >= 0) {
      reader->ErrorLine(alias.line + 1, alias.column + 1, "(syntax)",
                        "YAML aliases (*name) are not accepted: write the value out (an alias "
                        "of aliases can expand a small file exponentially)");
      return false;
    }
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception& ex) {
    reader->ErrorLine(ex.mark.line >= 0 ? ex.mark.line + 1 : 0,
                      ex.mark.column >= 0 ? ex.mark.column + 1 : 0, "(syntax)",
                      "invalid YAML: " + ex.msg);
    return false;
  }
  if (documents.size() > 1) {
    // The line of the '---' that starts the second document: the first marker after the
    // first document's first line (a marker before it opens the first document).
    const YAML::Mark first_mark = documents[0].Mark();
    const YAML::Mark second_mark = documents[1].Mark();
    int at = second_mark.line >= 0 ? second_mark.line + 1 : 0;
    const std::vector<int> markers = DocumentStartLines(text);
    const bool first_empty = documents[0].IsNull() || first_mark.line < 0;
    int skip = first_empty ? 1 : 0;  // an empty first document opened with its own '---'
    for (int m : markers) {
      if (!first_empty && m <= first_mark.line + 1) continue;
      if (skip-- > 0) continue;
      at = m;
      break;
    }
    reader->ErrorLine(at, 1, "(top level)",
                      "a second YAML document starts here ('---'); expected a file of one "
                      "document: remove this line and everything after it");
    return false;
  }
  if (!documents.empty()) *root = documents[0];
  if (documents.empty() || !root->IsDefined() || root->IsNull()) {
    reader->ErrorAt("(top level)", "the file is empty; expected " + expected);
    return false;
  }
  // yaml-cpp's marks do not count a byte-order mark.
  const std::size_t offset = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  if (YAML::Mark m; FindUnclosedQuote(*root, text, offset, &m)) {
    reader->ErrorLine(m.line + 1, m.column + 1, "(syntax)",
                      "invalid YAML: the quoted string that starts here has no closing quote "
                      "(it runs to the end of the file)");
    return false;
  }
  return true;
}

std::string ShortestRoundTrip(double v) {
  char buf[40];
  if (std::isfinite(v)) {
    // %g writes an exponent once the decimal exponent reaches the precision (900 at 1 digit is
    // 9e+02): at least enough digits for the integer part, up to 1e16.
    const int e10 = v == 0.0 ? 0 : static_cast<int>(std::floor(std::log10(std::fabs(v))));
    const int least = e10 >= 0 && e10 < 16 ? e10 + 1 : 1;
    for (int digits = least; digits < 17; ++digits) {
      std::snprintf(buf, sizeof buf, "%.*g", digits, v);
      if (std::strtod(buf, nullptr) == v) return buf;
    }
  }
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace quadtune::problem::internal

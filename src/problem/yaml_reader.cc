#include "problem/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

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

void YamlReader::Error(const YAML::Node& node, const std::string& path,
                       const std::string& message) {
  ValidationError e{.file = file_, .key_path = path, .message = message};
  const YAML::Mark m = node.Mark();
  if (m.line >= 0) {
    e.line = m.line + 1;
    e.column = m.column + 1;
  }
  errors_.push_back(std::move(e));
}

void YamlReader::ErrorAt(const std::string& path, const std::string& message) {
  ValidationError e{.file = file_, .key_path = path, .message = message};
  // Longest remembered prefix of the path ("a.b[2]" -> "a.b[2]", "a.b", "a").
  std::string p = path;
  while (!p.empty()) {
    if (auto it = marks_.find(p); it != marks_.end()) {
      e.line = it->second.first;
      e.column = it->second.second;
      break;
    }
    const std::size_t cut = p.find_last_of(".[");
    if (cut == std::string::npos) break;
    p.resize(cut);
  }
  errors_.push_back(std::move(e));
}

void YamlReader::AddLocated(const std::vector<ValidationError>& errors) {
  for (const auto& e : errors) ErrorAt(e.key_path, e.message);
}

bool YamlReader::ExpectMap(const YAML::Node& node, const std::string& path,
                           std::initializer_list<const char*> allowed,
                           std::initializer_list<const char*> required) {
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
    const bool known = std::any_of(allowed.begin(), allowed.end(),
                                   [&](const char* a) { return key == a; });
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

bool YamlReader::AsDouble(const YAML::Node& node, const std::string& path, double* out) {
  if (!node.IsScalar()) {
    Error(node, path, "expected a number");
    return false;
  }
  const std::string& s = node.Scalar();
  // yaml-cpp accepts .nan/.inf; strtod accepts "nan", "inf" and overflows to inf: all rejected.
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
    Error(n, p, "expected an integer");
    return false;
  }
  const std::string& s = n.Scalar();
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || errno == ERANGE) {
    Error(n, p, "expected an integer, got '" + s + "'");
    return false;
  }
  *out = v;
  return true;
}

bool YamlReader::ReadString(const YAML::Node& map, const std::string& path, const char* key,
                            std::string* out) {
  if (!Has(map, key)) return false;
  const YAML::Node n = map[key];
  if (!n.IsScalar()) {
    Error(n, Join(path, key), "expected a string");
    return false;
  }
  *out = n.Scalar();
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
    Error(node, p, "expected a list of " + std::to_string(n) + " numbers");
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

bool ParseYaml(const std::string& text, YamlReader* reader, YAML::Node* root) {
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
  try {
    *root = YAML::Load(text);
  } catch (const YAML::Exception& ex) {
    reader->ErrorLine(ex.mark.line >= 0 ? ex.mark.line + 1 : 0,
                      ex.mark.column >= 0 ? ex.mark.column + 1 : 0, "(syntax)",
                      "invalid YAML: " + ex.msg);
    return false;
  }
  if (!root->IsDefined() || root->IsNull()) {
    reader->ErrorAt("(top level)", "the file is empty; expected a problem (see problems/)");
    return false;
  }
  return true;
}

}  // namespace quadtune::problem::internal

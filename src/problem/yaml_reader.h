// Internal to problem/: a strict reader over yaml-cpp nodes that records every error with
// file, line, column and key path, and remembers where each key was so that semantic errors
// found later (Validate()) can point at a line too.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "common/errors.h"

namespace quadtune::problem::internal {

/// The shortest decimal text (%.Ng, N = 1..17) that reads back as exactly `v`: a saved problem
/// says 4.34, not 4.3399999999999999, and still loads back bit for bit.
[[nodiscard]] std::string ShortestRoundTrip(double v);

/// The noise keys: a standard deviation in degrees (or degrees per second) read as the variance
/// in rad^2 (rad^2/s^2) the simulator uses. One function for the loader and the saver, so that
/// the saver can tell whether a decimal in degrees loads back to exactly the stored variance.
[[nodiscard]] inline double VarianceFromStdDeg(double std_deg) {
  const double r = std_deg * (3.141592653589793 / 180.0);
  return r * r;
}

class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  /// Records an error at `node`'s position.
  void Error(const YAML::Node& node, const std::string& path, const std::string& message);
  /// Records an error with the position remembered for `path` (or its longest known prefix).
  void ErrorAt(const std::string& path, const std::string& message);
  /// Records an error about `path` at the position remembered for `position_of` (e.g. an error
  /// about a default value, shown at the user's value that conflicts with it).
  void ErrorAtPositionOf(const std::string& position_of, const std::string& path,
                         const std::string& message);
  /// True when a position is remembered for exactly `path` (the key is in the file).
  [[nodiscard]] bool Located(const std::string& path) const { return marks_.count(path) > 0; }
  /// Records an error at an explicit 1-based line and column.
  void ErrorLine(int line, int column, const std::string& path, const std::string& message) {
    errors_.push_back({.file = file_, .line = line, .column = column, .key_path = path,
                       .message = message});
  }
  /// Adds semantic errors (key paths without positions), looking their positions up.
  void AddLocated(const std::vector<ValidationError>& errors);

  /// `node` must be a map whose keys are all in `allowed` (no duplicates) and that has every
  /// key of `required`. Returns false when it is not a map. A key of `retired` (an old spelling
  /// that the caller refuses with its own message, naming the new one) is not reported here as
  /// unknown, and is neither suggested nor listed among the valid keys.
  bool ExpectMap(const YAML::Node& node, const std::string& path,
                 std::initializer_list<const char*> allowed,
                 std::initializer_list<const char*> required,
                 std::initializer_list<const char*> retired = {});

  bool Has(const YAML::Node& map, const char* key) const;
  bool ReadDouble(const YAML::Node& map, const std::string& path, const char* key, double* out);
  bool ReadInt(const YAML::Node& map, const std::string& path, const char* key, long long* out);
  /// An integer in [0, 2^64) (seeds): a negative one is "expected an integer >= 0".
  bool ReadUint64(const YAML::Node& map, const std::string& path, const char* key,
                  std::uint64_t* out);
  bool ReadString(const YAML::Node& map, const std::string& path, const char* key,
                  std::string* out);
  bool ReadBool(const YAML::Node& map, const std::string& path, const char* key, bool* out);
  /// A list of exactly N finite numbers.
  template <int N>
  bool ReadVector(const YAML::Node& map, const std::string& path, const char* key,
                  Eigen::Matrix<double, N, 1>* out) {
    double buf[N];
    if (!ReadNumbers(map, path, key, N, buf)) return false;
    for (int i = 0; i < N; ++i) (*out)[i] = buf[i];
    return true;
  }
  /// A scalar node as a finite double.
  bool AsDouble(const YAML::Node& node, const std::string& path, double* out);

  [[nodiscard]] static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  [[nodiscard]] const std::vector<ValidationError>& errors() const { return errors_; }
  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  bool ReadNumbers(const YAML::Node& map, const std::string& path, const char* key, int n,
                   double* out);
  void Remember(const std::string& path, const YAML::Node& node);
  /// The position of an error about `node` at `path`: the node's mark, except for an empty
  /// value ('key:' with nothing after it), whose mark yaml-cpp puts at the next token (often
  /// the next line): then the remembered position of the key itself.
  void Locate(const YAML::Node& node, const std::string& path, ValidationError* e) const;
  /// The remembered position of `path` or of its longest remembered prefix.
  void LocatePath(const std::string& path, ValidationError* e) const;

  std::string file_;
  std::vector<ValidationError> errors_;
  std::map<std::string, std::pair<int, int>> marks_;  // key path -> (line, column), 1-based
};

/// Levenshtein distance, for "did you mean" suggestions.
int EditDistance(const std::string& a, const std::string& b);

/// Parses text into a node; syntax errors become one ValidationError with line and column.
/// The text must hold exactly one YAML document; `expected` says what it should be (for the
/// message about an empty file, e.g. "a problem (see problems/)").
bool ParseYaml(const std::string& text, const std::string& expected, YamlReader* reader,
               YAML::Node* root);

}  // namespace quadtune::problem::internal

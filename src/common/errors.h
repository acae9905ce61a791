// Errors: invalid user input is collected as ValidationError values and thrown once, at the
// boundary, as an InputError; broken internal invariants abort through QUADTUNE_DEMAND.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace quadtune {

/// One problem with user input: where it is (file, line, column, key path) and what was expected.
struct ValidationError {
  std::string file;      ///< Source file, empty for in-memory input.
  int line = 0;          ///< 1-based line, 0 when unknown.
  int column = 0;        ///< 1-based column, 0 when unknown.
  std::string key_path;  ///< e.g. "airframe.mass" or "scenarios[0].noise.seed".
  std::string message;   ///< What was expected and what was found.

  /// "file:line:column: key.path: message" (parts that are unknown are left out).
  [[nodiscard]] std::string ToString() const;
};

/// Thrown at an input boundary with every error found, never from numerical code.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<ValidationError> errors);
  explicit InputError(const std::string& message);
  [[nodiscard]] const std::vector<ValidationError>& errors() const { return errors_; }

 private:
  std::vector<ValidationError> errors_;
};

/// Bad input whose message another rank of an MPI job prints (rank 0 for an error every rank
/// meets, or the rank that failed alone): this rank ends with exit 2 and says nothing.
class ReportedByAnotherRank : public InputError {
 public:
  using InputError::InputError;
};

/// Throws InputError if `errors` is not empty.
void ThrowIfAny(const std::vector<ValidationError>& errors);

/// A number for a message: up to 9 significant digits, exponent when needed ("1e-07", "4.34"),
/// never std::to_string's fixed 6 decimals (which prints -1e-7 as "-0.000000").
[[nodiscard]] std::string FormatNumber(double v);

}  // namespace quadtune

/// Always-on invariant check for our own bugs (never for user input): prints and aborts.
#define QUADTUNE_DEMAND(cond)                                                              \
  do {                                                                                     \
    if (!(cond)) {                                                                         \
      std::fprintf(stderr, "%s:%d: internal error: QUADTUNE_DEMAND(%s) failed\n", __FILE__, \
                   __LINE__, #cond);                                                       \
      std::abort();                                                                        \
    }                                                                                      \
  } while (false)

#include "common/errors.h"

#include <cstdio>

namespace quadtune {

std::string ValidationError::ToString() const {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) {
      out += ":" + std::to_string(line);
      if (column > 0) out += ":" + std::to_string(column);
    }
    out += ": ";
  }
  if (!key_path.empty()) out += key_path + ": ";
  out += message;
  return out;
}

namespace {
std::string Join(const std::vector<ValidationError>& errors) {
  std::string out;
  for (const auto& e : errors) {
    if (!out.empty()) out += "\n";
    out += e.ToString();
  }
  return out;
}
}  // namespace

InputError::InputError(std::vector<ValidationError> errors)
    : std::runtime_error(Join(errors)), errors_(std::move(errors)) {}

InputError::InputError(const std::string& message)
    : std::runtime_error(message), errors_{ValidationError{.message = message}} {}

void ThrowIfAny(const std::vector<ValidationError>& errors) {
  if (!errors.empty()) throw InputError(errors);
}

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace quadtune

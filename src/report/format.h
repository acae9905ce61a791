// Number formatting for the report: sensible precision, never "nan" or "inf" -- a value that
// is missing says so. Internal to report/.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace quadtune::report {

/// `sig` significant digits, %g style with a compact exponent (1.5e-05 -> 1.5e-5); "n/a" when
/// not finite.
inline std::string Fmt(double v, int sig = 4) {
  if (!std::isfinite(v)) return "n/a";
  if (v == 0.0) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", sig, v);
  std::string s = buf;
  const std::size_t e = s.find('e');
  if (e != std::string::npos) {
    std::string mant = s.substr(0, e), ex = s.substr(e + 1);
    const bool neg = !ex.empty() && ex[0] == '-';
    if (!ex.empty() && (ex[0] == '+' || ex[0] == '-')) ex = ex.substr(1);
    while (ex.size() > 1 && ex[0] == '0') ex = ex.substr(1);
    s = mant + "e" + (neg ? "-" : "") + ex;
  }
  return s;
}

/// A share as a percentage: "0%", "0.042%", "97.4%".
inline std::string Percent(double fraction) {
  if (!std::isfinite(fraction)) return "n/a";
  if (fraction == 0.0) return "0%";
  char buf[32];
  const double p = 100.0 * fraction;
  if (p < 0.1) {
    std::snprintf(buf, sizeof buf, "%.2g%%", p);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f%%", p);
  }
  return buf;
}

}  // namespace quadtune::report

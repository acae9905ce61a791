// JSON helpers shared by the certificate writers and checkers of certify/ (certificate.cc,
// quadratic_certificate.cc). Internal to the module: nlohmann stays out of the public headers.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "certify/certificate.h"
#include "common/errors.h"
#include "control/dob_dsc_controller.h"

namespace quadtune::certify::json_support {

using nlohmann::json;
using nlohmann::ordered_json;

inline ordered_json Num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

template <typename V>
inline ordered_json Vec(const V& v) {
  ordered_json a = ordered_json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(Num(v[i]));
  return a;
}

inline ordered_json GainsJson(const control::DobDscGains& g) {
  ordered_json j;
  j["K1"] = Vec(g.K1);
  j["K2"] = Vec(g.K2);
  j["K3"] = Vec(g.K3);
  j["L1"] = Vec(g.L1);
  j["L2"] = Vec(g.L2);
  j["Gamma_p"] = Vec(g.Gamma_p);
  j["Gamma1"] = Vec(g.Gamma1);
  j["Gamma2"] = Vec(g.Gamma2);
  j["eps2"] = Num(g.eps2);
  return j;
}

[[noreturn]] inline void Malformed(const std::string& key, const std::string& what) {
  throw InputError("certificate: " + key + ": " + what);
}

inline const json& Get(const json& j, const std::string& parent, const char* key) {
  if (!j.is_object() || !j.contains(key)) Malformed(parent + key, "missing key");
  return j.at(key);
}

/// A number, or null read as `null_value`.
inline double Number(const json& j, const std::string& key, double null_value) {
  if (j.is_null()) return null_value;
  if (!j.is_number()) Malformed(key, "expected a number or null");
  return j.get<double>();
}

template <int N>
Eigen::Matrix<double, N, 1> Vector(const json& j, const std::string& key) {
  if (!j.is_array() || j.size() != static_cast<std::size_t>(N)) {
    Malformed(key, "expected a list of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = Number(j[static_cast<std::size_t>(i)], key, std::nan(""));
  return v;
}

/// Adds the key paths of `j` under `path` to `out`: "a.b" for a member b of object a, "a[]"
/// for the elements of list a (every element shares one path). The set of paths a writer
/// produces is the schema its checker accepts, so the two cannot drift apart.
inline void KeyPaths(const json& j, const std::string& path, std::set<std::string>* out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string p = path.empty() ? it.key() : path + "." + it.key();
      out->insert(p);
      KeyPaths(it.value(), p, out);
    }
  } else if (j.is_array()) {
    for (const json& e : j) KeyPaths(e, path + "[]", out);
  }
}

/// The keys of `j` whose paths are not in `known`, outermost only (what lies under an unknown
/// key is not listed again), each once, in document order.
inline std::vector<std::string> UnknownKeys(const json& j, const std::set<std::string>& known,
                                            const std::string& path = "") {
  std::vector<std::string> out;
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string p = path.empty() ? it.key() : path + "." + it.key();
      if (known.count(p) == 0) {
        out.push_back(p);
        continue;
      }
      for (std::string& u : UnknownKeys(it.value(), known, p)) out.push_back(std::move(u));
    }
  } else if (j.is_array()) {
    std::set<std::string> seen;
    for (const json& e : j) {
      for (std::string& u : UnknownKeys(e, known, path + "[]")) {
        if (seen.insert(u).second) out.push_back(std::move(u));
      }
    }
  }
  return out;
}

inline bool Same(double recorded, double recomputed) {
  const bool rf = std::isfinite(recorded), cf = std::isfinite(recomputed);
  if (std::isnan(recorded) && !cf) return true;  // null <-> non-finite
  if (rf != cf) return false;
  if (!rf) return true;
  const double scale = std::max({std::abs(recorded), std::abs(recomputed), 1e-300});
  return std::abs(recorded - recomputed) <= kAlgebraRelTol * scale;
}

inline std::string Show(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// The gains of a certificate ("gains" object), validated.
inline control::DobDscGains GainsFrom(const json& g) {
  control::DobDscGains gains;
  gains.K1 = Vector<3>(Get(g, "gains.", "K1"), "gains.K1");
  gains.K2 = Vector<3>(Get(g, "gains.", "K2"), "gains.K2");
  gains.K3 = Vector<3>(Get(g, "gains.", "K3"), "gains.K3");
  gains.L1 = Vector<3>(Get(g, "gains.", "L1"), "gains.L1");
  gains.L2 = Vector<3>(Get(g, "gains.", "L2"), "gains.L2");
  gains.Gamma_p = Vector<3>(Get(g, "gains.", "Gamma_p"), "gains.Gamma_p");
  gains.Gamma1 = Vector<2>(Get(g, "gains.", "Gamma1"), "gains.Gamma1");
  gains.Gamma2 = Vector<3>(Get(g, "gains.", "Gamma2"), "gains.Gamma2");
  gains.eps2 = Number(Get(g, "gains.", "eps2"), "gains.eps2", std::nan(""));
  if (const auto errors = gains.Validate("gains."); !errors.empty()) throw InputError(errors);
  return gains;
}

/// Parses a certificate, refusing duplicate keys (nlohmann keeps the last one silently, so a
/// certificate could show one value to a reader and another to a check) and numbers beyond
/// double. Throws InputError when the text is not JSON.
inline json ParseCertificate(const std::string& text) {
  json j;
  try {
    std::vector<std::set<std::string>> open;
    std::string duplicate;
    const json::parser_callback_t cb = [&](int /*depth*/, json::parse_event_t event, json& parsed) {
      if (event == json::parse_event_t::object_start) open.emplace_back();
      if (event == json::parse_event_t::object_end && !open.empty()) open.pop_back();
      if (event == json::parse_event_t::key && !open.empty() && parsed.is_string()) {
        if (!open.back().insert(parsed.get<std::string>()).second && duplicate.empty()) {
          duplicate = parsed.get<std::string>();
        }
      }
      return true;
    };
    j = json::parse(text, cb);
    if (!duplicate.empty()) Malformed(duplicate, "duplicate key");
  } catch (const json::exception& e) {
    throw InputError(std::string("certificate: not JSON: ") + e.what());
  }
  if (!j.is_object()) Malformed("(top level)", "expected an object");
  return j;
}

}  // namespace quadtune::certify::json_support

#include "app/certify_map.h"

#include <chrono>
#include <cmath>

#include "app/json_util.h"
#include "certify/verify.h"
#include "common/errors.h"
#include "tune/parallel.h"

namespace quadtune::app {

namespace {

/// The block named `name` of `spec` (InputError if there is none).
control::GainBlock BlockOf(control::ControllerSpec* spec, const std::string& name,
                           const std::string& key) {
  std::vector<std::string> names;
  for (const control::GainBlock& b : control::GainBlocks(spec)) {
    if (b.name == name) return b;
    names.push_back(b.name);
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw InputError(key + ": unknown gain block '" + name + "' (expected one of " + list + ")");
}

std::vector<double> LogGrid(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
  return v;
}

}  // namespace

CertifyMapResult RunCertifyMap(const CertifyMapInput& in) {
  const auto t0 = std::chrono::steady_clock::now();
  if (in.problem.controller.type != "dob_dsc") {
    throw InputError("controller.type: both theorems are about the DOB-DSC law; got '" +
                     in.problem.controller.type + "'");
  }
  if (in.x_gain == in.y_gain) throw InputError("--y: the two axes need two different gain blocks");
  if (in.grid < 2 || in.grid > 12) throw InputError("--grid: expected 2 .. 12 points per axis");
  control::ControllerSpec spec = in.problem.controller;
  const double x0 = BlockOf(&spec, in.x_gain, "--x").data[0];
  const double y0 = BlockOf(&spec, in.y_gain, "--y").data[0];
  auto range = [](double lo, double hi, double v, const char* key) {
    if (lo == 0.0 && hi == 0.0) return std::pair<double, double>(v / 10.0, v * 10.0);
    if (!(lo > 0.0 && hi > lo && std::isfinite(hi))) {
      throw InputError(std::string(key) + ": expected 0 < min < max (log-spaced grid)");
    }
    return std::pair<double, double>(lo, hi);
  };
  const auto [xl, xh] = range(in.x_min, in.x_max, x0, "--x-range");
  const auto [yl, yh] = range(in.y_min, in.y_max, y0, "--y-range");
  ThrowIfAny(in.quadratic.Validate("quadratic."));
  CertifyMapResult r;
  r.problem_name = in.problem.name;
  r.x_gain = in.x_gain;
  r.y_gain = in.y_gain;
  for (double y : LogGrid(yl, yh, in.grid)) {
    for (double x : LogGrid(xl, xh, in.grid)) r.points.push_back({.x = x, .y = y});
  }
  r.points.push_back({.x = x0, .y = y0, .problem_point = true});
  const int n = static_cast<int>(r.points.size());
  tune::ParallelFor(n, in.threads, [&](int i) {
    CertifyMapPoint& pt = r.points[static_cast<std::size_t>(i)];
    problem::Problem p = in.problem;
    control::GainBlock bx = BlockOf(&p.controller, in.x_gain, "--x");
    control::GainBlock by = BlockOf(&p.controller, in.y_gain, "--y");
    for (int k = 0; k < bx.size; ++k) bx.data[k] = pt.x;
    for (int k = 0; k < by.size; ++k) by.data[k] = pt.y;
    if (!control::ValidateGains(p.controller, "controller.gains.").empty()) {
      pt.theorem1 = pt.quadratic = "invalid gains";
      pt.strength1 = "none";
      return;
    }
    const certify::VerifyInput vin = problem::VerifyInputOf(p, 1);
    const certify::Certificate c1 = certify::Verify(vin);
    pt.theorem1 = c1.verdict;
    pt.strength1 = c1.strength;
    const certify::QuadraticCertificate cq = certify::VerifyQuadratic(vin, in.quadratic);
    pt.quadratic = cq.verdict;
    pt.ultimate_e_p = cq.verdict == "certified" ? cq.e_p_ultimate_bound.maxCoeff() : 0.0;
  });
  r.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string CertifyMapJson(const CertifyMapResult& r) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["schema_version"] = 1;
  j["problem"] = r.problem_name;
  j["x_gain"] = r.x_gain;
  j["y_gain"] = r.y_gain;
  ordered_json pts = ordered_json::array();
  for (const CertifyMapPoint& p : r.points) {
    pts.push_back({{"x", internal::Num(p.x)},
                   {"y", internal::Num(p.y)},
                   {"theorem1", p.theorem1},
                   {"theorem1_strength", p.strength1},
                   {"quadratic", p.quadratic},
                   {"quadratic_ultimate_e_p", internal::Num(p.ultimate_e_p)},
                   {"problem_gains", p.problem_point}});
  }
  j["points"] = pts;
  return j.dump(2) + "\n";
}

}  // namespace quadtune::app

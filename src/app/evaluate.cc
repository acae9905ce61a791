#include "app/evaluate.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "app/json_util.h"
#include "common/errors.h"

namespace quadtune::app {

namespace {

std::vector<double> ParsePoint(const std::string& line, int n, const std::string& where) {
  std::string text = line;
  for (char& c : text)
    if (c == ',' || c == '\t') c = ' ';
  std::istringstream is(text);
  std::vector<double> u;
  std::string tok;
  while (is >> tok) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(v)) {
      throw InputError(where + ": expected a number, got '" + tok + "'");
    }
    if (v < 0.0 || v > 1.0) {
      throw InputError(where + ": coordinate " + std::to_string(u.size()) + " is " + FormatNumber(v) +
                       "; expected u in [0, 1] (the unit box of the search space)");
    }
    u.push_back(v);
  }
  if (static_cast<int>(u.size()) != n) {
    throw InputError(where + ": expected " + std::to_string(n) + " numbers (one per tuned parameter), got " +
                     std::to_string(u.size()));
  }
  return u;
}

}  // namespace

int EvaluateStream(const TuningSetup& setup, std::istream& in, std::ostream& out,
                   const std::string& source, bool parallel) {
  using nlohmann::ordered_json;
  using internal::Num;
  const tune::SearchSpace& space = setup.space();
  const int n = space.size();
  ordered_json head;
  head["parameters"] = ordered_json::array();
  for (const auto& q : space.parameters()) {
    head["parameters"].push_back(
        {{"name", q.name}, {"min", q.min}, {"max", q.max}, {"scale", q.log ? "log" : "linear"}});
  }
  const Eigen::VectorXd u0 = space.ToUnit(setup.x0());
  head["u0"] = std::vector<double>(u0.data(), u0.data() + n);
  head["n"] = n;
  out << head.dump() << "\n" << std::flush;
  std::string line;
  int line_no = 0, index = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<double> u = ParsePoint(line, n, source + ":" + std::to_string(line_no));
    const Eigen::VectorXd x = space.ToPhysical(Eigen::Map<const Eigen::VectorXd>(u.data(), n));
    const tune::Evaluation e = setup.fn()(x, parallel);
    ordered_json j;
    j["index"] = index++;
    j["cost"] = Num(e.cost);
    j["feasible"] = e.feasible;
    j["violation"] = Num(TotalViolation(e));
    j["x"] = std::vector<double>(x.data(), x.data() + n);
    out << j.dump() << "\n" << std::flush;
  }
  return index;
}

}  // namespace quadtune::app

#include "tune/journal.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

namespace quadtune::tune {

namespace {
using nlohmann::json;

// Doubles are written with 17 significant digits, which read back to the same bits; that is
// what lets a resumed run replay NLopt's sequence exactly.
json Vec(const std::vector<double>& v) { return json(v); }
json Vec(const Eigen::VectorXd& v) { return json(std::vector<double>(v.data(), v.data() + v.size())); }
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::vector<double> ReadVec(const json& j) {
  std::vector<double> v;
  for (const auto& x : j) v.push_back(x.is_null() ? std::numeric_limits<double>::infinity() : x.get<double>());
  return v;
}
}  // namespace

JsonlJournal::JsonlJournal(std::string path, bool resume, const std::string& fingerprint)
    : path_(std::move(path)) {
  if (resume) {
    std::ifstream in(path_);
    if (!in) throw InputError(path_ + ": --resume needs the journal of the run to resume");
    std::string line;
    int number = 0;
    bool header = false;
    while (std::getline(in, line)) {
      ++number;
      json j;
      try {
        j = json::parse(line);
      } catch (const json::exception&) {
        ++torn_;  // a line cut short by a killed process: its evaluation is simply redone
        continue;
      }
      if (j.contains("fingerprint")) {
        if (j["fingerprint"].get<std::string>() != fingerprint) {
          throw InputError(path_ + ":" + std::to_string(number) +
                           ": this journal belongs to another run (problem, seed or stages "
                           "differ); start afresh without --resume");
        }
        header = true;
        continue;
      }
      EvaluationRecord r;
      r.start = j.at("start").get<int>();
      r.index = j.at("index").get<int>();
      r.stage = j.at("stage").get<int>();
      const std::vector<double> u = ReadVec(j.at("u"));
      r.u = Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<int>(u.size()));
      Evaluation& e = r.evaluation;
      e.cost = j.at("cost").is_null() ? std::numeric_limits<double>::infinity() : j.at("cost").get<double>();
      e.constraints = ReadVec(j.at("constraints"));
      e.feasible = j.at("feasible").get<bool>();
      e.residuals = ReadVec(j.at("residuals"));
      e.pareto = ReadVec(j.at("pareto"));
      if (j.contains("terms")) e.terms = ReadVec(j.at("terms"));
      e.detail = j.at("detail").dump();
      records_[{r.start, r.index}] = std::move(r);
    }
    if (!header) throw InputError(path_ + ": not a quadtune journal (no header line)");
  }
  file_ = std::fopen(path_.c_str(), resume ? "ab" : "wb");
  if (file_ == nullptr) throw InputError(path_ + ": cannot open the journal for writing");
  if (!resume) {
    Write(json{{"fingerprint", fingerprint}}.dump() + "\n");
  } else if (torn_ > 0) {
    Write("\n");  // start on a fresh line after a torn one
  }
}

void JsonlJournal::Write(const std::string& text) {
  // Every write is checked: a full disk stops the run at the first record it loses, with the
  // reason, instead of being noticed at the end (or never).
  errno = 0;
  const bool ok = std::fwrite(text.data(), 1, text.size(), file_) == text.size() &&
                  std::fflush(file_) == 0;
  if (!ok) {
    const int err = errno;
    std::clearerr(file_);
    throw InputError(path_ + ": writing the journal failed" +
                     (err != 0 ? " (" + std::string(std::strerror(err)) + ")" : std::string()) +
                     "; the run stops (what was recorded before is kept: --resume continues it "
                     "once there is room)");
  }
}

JsonlJournal::~JsonlJournal() {
  if (file_ != nullptr) std::fclose(file_);
}

std::optional<Evaluation> JsonlJournal::Replay(int start, int index, const Eigen::VectorXd& u) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = records_.find({start, index});
  if (it == records_.end()) return std::nullopt;
  if (it->second.u.size() != u.size() || it->second.u != u) {
    throw InputError(path_ + ": evaluation " + std::to_string(index) + " of start " +
                     std::to_string(start) +
                     " was made at another point: the journal does not belong to this run");
  }
  return it->second.evaluation;
}

void JsonlJournal::Record(const EvaluationRecord& r) {
  json j;
  j["start"] = r.start;
  j["index"] = r.index;
  j["stage"] = r.stage;
  j["u"] = Vec(r.u);
  j["cost"] = Num(r.evaluation.cost);
  j["constraints"] = Vec(r.evaluation.constraints);
  j["feasible"] = r.evaluation.feasible;
  j["residuals"] = Vec(r.evaluation.residuals);
  j["pareto"] = Vec(r.evaluation.pareto);
  if (!r.evaluation.terms.empty()) j["terms"] = Vec(r.evaluation.terms);
  j["detail"] = r.evaluation.detail.empty() ? json::object() : json::parse(r.evaluation.detail);
  const std::string line = j.dump() + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  Write(line);  // flushed: one evaluation is never lost to a buffer
}

}  // namespace quadtune::tune

#include "tune/journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cluster/cluster.h"

namespace quadtune::tune {

namespace {
using nlohmann::json;

// Doubles are written with 17 significant digits, which read back to the same bits; that is
// what lets a resumed run replay NLopt's sequence exactly.
json Vec(const std::vector<double>& v) { return json(v); }
json Vec(const Eigen::VectorXd& v) { return json(std::vector<double>(v.data(), v.data() + v.size())); }
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// The journal's text, read through one descriptor that is checked first: no symbolic link
/// (O_NOFOLLOW), no FIFO or device (O_NONBLOCK, then a regular file), one name (no hard link).
std::string ReadJournalFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) throw InputError(path + ": --resume needs the journal of the run to resume");
    throw InputError(path + ": cannot read the journal: " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1) {
    ::close(fd);
    throw InputError(path + ": the journal is not a regular file with a single name (a hard "
                            "link or a device?); it is not read");
  }
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw InputError(path + ": cannot read the journal: " + std::strerror(err));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

/// The header line a journal of `fingerprint` starts with (format 2: resume markers).
std::string HeaderLine(const std::string& fingerprint) {
  return json{{"fingerprint", fingerprint}, {"format", kJournalFormat}}.dump();
}

}  // namespace

JournalContents ParseJournal(std::istream& in, const std::string& path, const std::string& fingerprint) {
  // The format: one header line ({"fingerprint": ...}) first, then records, and after each
  // resume a marker line ({"resumed": n}). A line that is not JSON is torn (a line cut short
  // by a killed process) and is accepted only where a kill can leave one: as the last line, or
  // just before the marker of the resume that followed the kill. Anything else is a damaged
  // or foreign file, refused with its line, never skipped.
  // Format 1 (journals of quadtune before resume markers, whose header has no "format") ended
  // a torn line with a newline and went on: there a line that is not JSON is skipped anywhere.
  JournalContents out;
  std::string line;
  int number = 0;
  int format = 0;     // of the header, once read
  int torn_line = 0;  // the first of unparsed lines not yet followed by a resume marker
  while (std::getline(in, line)) {
    ++number;
    const std::string at = path + ":" + std::to_string(number) + ": ";
    json j;
    bool parsed = true;
    try {
      j = json::parse(line);
    } catch (const json::exception&) {
      parsed = false;
    }
    const bool marker = parsed && j.is_object() && j.contains("resumed") && j.size() == 1;
    if (torn_line != 0 && !marker && parsed && format >= 2) {
      throw InputError(path + ":" + std::to_string(torn_line) +
                       ": not a journal record (not JSON, and not the last line: a killed run "
                       "leaves a cut line only at the end)");
    }
    if (!parsed) {
      if (!out.header) throw InputError(at + "not a quadtune journal (the first line is not JSON)");
      // Consecutive cut lines (a kill, then a resume whose marker was itself cut) count as one
      // stretch, accepted if a marker or the end of the file follows.
      if (torn_line == 0) torn_line = number;
      ++out.torn;  // its evaluation is simply redone
      continue;
    }
    // A line that is JSON but not a record (a value of the wrong type, a missing key, a number
    // out of range) is a damaged or foreign file: refused with its line, never taken as
    // something else.
    try {
      if (!j.is_object()) throw InputError(at + "not a journal record (expected a JSON object)");
      if (j.contains("fingerprint")) {
        if (!j["fingerprint"].is_string() || j["fingerprint"].get<std::string>() != fingerprint) {
          throw InputError(at + "this journal belongs to another run (problem, seed or stages "
                                "differ); start afresh without --resume");
        }
        if (out.header) throw InputError(at + "a second header line: not one run's journal");
        if (number != 1) throw InputError(at + "the header must be the first line");
        format = 1;
        if (j.contains("format")) {
          const json& f = j["format"];
          if (!f.is_number_integer() || f.get<long long>() < 2 || f.get<long long>() > kJournalFormat) {
            throw InputError(at + "format: expected 2 to " + std::to_string(kJournalFormat) +
                             " (a journal of another quadtune version?)");
          }
          format = static_cast<int>(f.get<long long>());
        }
        out.header = true;
        continue;
      }
      if (!out.header) throw InputError(path + ": not a quadtune journal (no header line)");
      if (marker) {
        if (!j["resumed"].is_number_integer() || j["resumed"].get<long long>() < 0) {
          throw InputError(at + "resumed: expected a count of replayed records");
        }
        torn_line = 0;
        continue;
      }
      auto integer = [&](const char* key, long long lo, long long hi) {
        const json& v = j.at(key);
        if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi) {
          throw InputError(at + key + ": expected an integer in [" + std::to_string(lo) + ", " +
                           std::to_string(hi) + "]");
        }
        return static_cast<int>(v.get<long long>());
      };
      auto numbers = [&](const char* key) {
        const json& v = j.at(key);
        if (!v.is_array()) throw InputError(at + key + ": expected a list of numbers");
        std::vector<double> x;
        for (const auto& e : v) {
          if (!e.is_null() && !e.is_number()) throw InputError(at + key + ": expected numbers");
          x.push_back(e.is_null() ? std::numeric_limits<double>::infinity() : e.get<double>());
        }
        return x;
      };
      EvaluationRecord r;
      r.start = integer("start", -1, 1'000'000);
      r.index = integer("index", 0, 2'000'000'000);
      r.stage = integer("stage", -1, 1'000'000);
      const std::vector<double> u = numbers("u");
      r.u = Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<int>(u.size()));
      Evaluation& e = r.evaluation;
      const json& cost = j.at("cost");
      if (!cost.is_null() && !cost.is_number()) throw InputError(at + "cost: expected a number or null");
      e.cost = cost.is_null() ? std::numeric_limits<double>::infinity() : cost.get<double>();
      e.constraints = numbers("constraints");
      if (!j.at("feasible").is_boolean()) throw InputError(at + "feasible: expected true or false");
      e.feasible = j.at("feasible").get<bool>();
      e.residuals = numbers("residuals");
      e.pareto = numbers("pareto");
      if (j.contains("terms")) e.terms = numbers("terms");
      e.detail = j.at("detail").dump();
      // A run evaluates each (start, index) once: a second record of it is not this run's.
      const std::pair<int, int> key{r.start, r.index};
      if (!out.records.emplace(key, std::move(r)).second) {
        throw InputError(at + "a second record of evaluation " + std::to_string(key.second) +
                         " of start " + std::to_string(key.first) + ": not one run's journal");
      }
    } catch (const json::exception& ex) {
      throw InputError(at + "not a journal record (" + ex.what() + ")");
    }
  }
  if (!out.header) throw InputError(path + ": not a quadtune journal (no header line)");
  return out;
}

JsonlJournal::JsonlJournal(std::string path, bool resume, const std::string& fingerprint)
    : path_(std::move(path)) {
  // In an MPI job every rank reads the journal (each replays the same records, as it runs the
  // same search) and rank 0 alone writes it, after every rank has read it; a failure on any
  // rank reaches all of them (cluster::AllAgree) instead of leaving some waiting.
  const bool job = cluster::Size() > 1;
  bool torn_end = false;
  std::exception_ptr failure;
  try {
    ReadForResume(fingerprint, &resume, &torn_end);
  } catch (...) {
    if (!job) throw;
    failure = std::current_exception();
  }
  if (job) {
    const int first = cluster::FirstFailure(failure != nullptr);
    if (first >= 0) {
      // Every rank read the same file: rank 0 says why when it failed too, else the rank
      // that failed does, and rank 0 names it.
      if (failure && (cluster::Rank() == 0 || first != 0)) std::rethrow_exception(failure);
      if (cluster::Rank() == 0) {
        throw InputError(path_ + ": rank " + std::to_string(first) +
                         " of the job could not read the journal (its message is above)");
      }
      throw ReportedByAnotherRank(path_ + ": the journal could not be read on rank " +
                                  std::to_string(first));
    }
  }
  if (!cluster::IsWriter()) {
    if (!cluster::AllAgree(true)) {
      throw InputError(path_ + ": rank 0 of the job could not open the journal for writing");
    }
    return;  // replays only; Record does nothing here
  }
  try {
    OpenForWriting(fingerprint, resume, torn_end);
  } catch (...) {
    if (job) (void)cluster::AllAgree(false);
    throw;
  }
  if (job) (void)cluster::AllAgree(true);
}

void JsonlJournal::ReadForResume(const std::string& fingerprint, bool* resume, bool* torn_end) {
  if (*resume) {
    const std::string text = ReadJournalFile(path_);
    // A run killed before its header line was complete recorded nothing: it starts afresh
    // (robust tuning's later rounds create their journal when the round begins).
    const std::string header = HeaderLine(fingerprint);
    if (text.find('\n') == std::string::npos && header.compare(0, text.size(), text) == 0) {
      *resume = false;
    } else {
      std::istringstream in(text);
      JournalContents c = ParseJournal(in, path_, fingerprint);
      records_ = std::move(c.records);
      torn_ = c.torn;
      *torn_end = text.back() != '\n';
    }
  }
}

void JsonlJournal::OpenForWriting(const std::string& fingerprint, bool resume, bool torn_end) {
  // A new journal truncates the old file, a resumed one is appended to; a symbolic link at
  // the name is refused (O_NOFOLLOW: ELOOP), never written through.
  // O_NONBLOCK: a FIFO at the name fails (ENXIO) instead of blocking the open forever.
  const int flags =
      O_WRONLY | O_CREAT | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK | (resume ? O_APPEND : 0);
  const int fd = ::open(path_.c_str(), flags, 0666);  // less the umask, as any new file
  if (fd < 0) {
    throw InputError(path_ + ": cannot open the journal for writing: " + std::strerror(errno));
  }
  // A hard link at the name would make the run write into another file (O_NOFOLLOW does not
  // see one): the journal must be a regular file with one name, checked before it is emptied.
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1) {
    ::close(fd);
    throw InputError(path_ + ": the journal is not a regular file with a single name (a hard "
                             "link or a device?); it is not written");
  }
  if (!resume && ::ftruncate(fd, 0) != 0) {
    const int err = errno;
    ::close(fd);
    throw InputError(path_ + ": cannot empty the journal: " + std::strerror(err));
  }
  file_ = ::fdopen(fd, resume ? "ab" : "wb");
  if (file_ == nullptr) {
    ::close(fd);
    throw InputError(path_ + ": cannot open the journal for writing");
  }
  try {
    if (!resume) {
      Write(HeaderLine(fingerprint) + "\n");
    } else {
      // The marker of this resume; after a torn line it starts on a fresh line, which is what
      // lets the reader accept that line in the middle of the file and nothing else.
      std::string marker = json{{"resumed", records_.size()}}.dump() + "\n";
      if (torn_end) marker.insert(marker.begin(), '\n');
      Write(marker);
    }
  } catch (...) {
    std::fclose(file_);  // the destructor does not run for a constructor that throws
    file_ = nullptr;
    throw;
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
  if (file_ == nullptr) return;  // another rank than 0 of an MPI job: rank 0 writes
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
  try {
    j["detail"] = r.evaluation.detail.empty() ? json::object() : json::parse(r.evaluation.detail);
  } catch (const json::exception& e) {  // the objective's detail is always JSON; say so if not
    throw InputError(path_ + ": an evaluation's detail is not JSON (" + e.what() + ")");
  }
  const std::string line = j.dump() + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  Write(line);  // flushed: one evaluation is never lost to a buffer
}

}  // namespace quadtune::tune

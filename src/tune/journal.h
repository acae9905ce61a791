// Journal: the append-only record of a tuning run (journal.jsonl, one JSON object per
// evaluation, flushed as each completes). A resumed run answers every recorded evaluation from
// it instead of simulating, so an interrupted run continues without losing or repeating one;
// a line torn by a killed process is ignored (see ParseJournal).
#pragma once

#include <cstdio>
#include <istream>
#include <map>
#include <mutex>
#include <string>

#include "tune/tuner.h"

namespace quadtune::tune {

/// The journal format this build writes: 2 has a "format" key in the header and a resume
/// marker line after each resume (1, before it, has neither and is still read).
inline constexpr int kJournalFormat = 2;

/// What a journal file holds: its records by (start, index), the torn lines skipped.
struct JournalContents {
  std::map<std::pair<int, int>, EvaluationRecord> records;
  int torn = 0;
  bool header = false;
};

/// Reads journal text (what --resume reads): the header line first, then records, and after
/// each resume a marker line {"resumed": n}. A line that is not JSON is torn (skipped) where a
/// killed process leaves one: as the last line, or just before a resume marker. Anything else
/// is an InputError naming `path` and the line: a line not JSON elsewhere, a JSON line that is
/// not a record of this format, a record before the header, a second header, a header of
/// another run (`fingerprint` differs), a second record of one (start, index), no header.
[[nodiscard]] JournalContents ParseJournal(std::istream& in, const std::string& path,
                                           const std::string& fingerprint);

class JsonlJournal final : public EvaluationLog {
 public:
  /// Opens `path` for appending. With `resume`, first reads the records already there (the
  /// file must exist); without, the file is truncated. `fingerprint` identifies the run (problem,
  /// seed, stages); resuming a journal with another fingerprint is an InputError. In an MPI
  /// job (cluster.h) every rank must construct it at the same point: all ranks read it, and
  /// rank 0 alone writes it, once all have read it.
  JsonlJournal(std::string path, bool resume, const std::string& fingerprint);
  ~JsonlJournal() override;
  JsonlJournal(const JsonlJournal&) = delete;
  JsonlJournal& operator=(const JsonlJournal&) = delete;

  std::optional<Evaluation> Replay(int start, int index, const Eigen::VectorXd& u) override;
  /// Appends one record, flushed. @throws InputError when the write fails (a full disk).
  void Record(const EvaluationRecord& record) override;

  [[nodiscard]] int loaded() const { return static_cast<int>(records_.size()); }
  [[nodiscard]] int torn_lines() const { return torn_; }

 private:
  void Write(const std::string& text);  ///< Checked write + flush; throws InputError.
  /// With *resume, reads the records; a journal without a complete header sets *resume false.
  void ReadForResume(const std::string& fingerprint, bool* resume, bool* torn_end);
  /// Opens the file (new or appended) and writes its header or this resume's marker.
  void OpenForWriting(const std::string& fingerprint, bool resume, bool torn_end);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
  std::map<std::pair<int, int>, EvaluationRecord> records_;
  int torn_ = 0;
};

}  // namespace quadtune::tune

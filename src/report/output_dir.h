// OutputDir: all-or-nothing output. Files are staged under temporary names in the target
// directory and renamed into place by Commit(); a directory that is destroyed without Commit()
// removes its staged files (and the directory, if it created it), so a failed command leaves
// nothing half-written.
//
// Guards (issue "hardening"): the directory is locked for the life of the object (flock on
// DIR/.quadtune.lock: a second run into it is refused and the first named; the lock dies with
// its process, so a killed run leaves none behind), an earlier run's files are not replaced
// without --force (or --resume, for the commands that continue a run), no file the command
// writes may be one of its inputs, and temporary files are created exclusively (mkstemp: a
// planted link is never followed).
#pragma once

#include <string>
#include <vector>

namespace quadtune::report {

/// What a command may do to an existing output directory.
struct OutputPolicy {
  /// Files whose presence means an earlier run of this command: refused unless `resume` or
  /// `force` (every file the command writes except problem.yaml, which every command writes and
  /// a later command may rewrite beside an earlier one, e.g. verify into a simulate run).
  /// Literal names: a `*` here (from a user's file name) is a character like any other.
  std::vector<std::string> owns;
  /// Names that depend on the result, each with one `*` ("trace_*.csv"): they count as an
  /// earlier run like `owns`, and at Commit those this run did not write are removed. Stage
  /// refuses a name that neither list covers.
  std::vector<std::string> owns_patterns;
  bool resume = false;  ///< --resume: the run continues in place.
  bool force = false;   ///< --force: replace the earlier run's files.
  /// Files the command reads: none may be one of the files it writes (owns + problem.yaml).
  std::vector<std::string> inputs;
  std::string command;  ///< For the lock file and messages ("quadtune tune").
};

class OutputDir {
 public:
  /// Creates `path` (and parents) if needed, takes its lock and applies `policy`; throws
  /// InputError if any of that fails (nothing is left behind then).
  explicit OutputDir(std::string path, OutputPolicy policy = {});
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Stages `content` as `name` (a plain file name inside the directory).
  void Stage(const std::string& name, const std::string& content);
  /// Renames every staged file into place (each rename is atomic on POSIX), then releases the
  /// directory's lock. All or nothing: if
  /// one rename fails, the files already renamed are undone (replaced files restored from
  /// backups kept until the end) and InputError is thrown; see output_dir.cc for what a crash in
  /// the middle leaves.
  void Commit();
  [[nodiscard]] const std::string& path() const { return path_; }
  /// Full path of `name` inside the directory.
  [[nodiscard]] std::string File(const std::string& name) const;

 private:
  void Release() noexcept;
  /// The owned files present in the directory (patterns expanded, sorted within each).
  [[nodiscard]] std::vector<std::string> Present() const;
  [[nodiscard]] bool Owns(const std::string& name) const;

  std::string path_;
  OutputPolicy policy_;
  int lock_fd_ = -1;
  bool created_ = false;
  bool committed_ = false;
  std::vector<std::pair<std::string, std::string>> staged_;  // (temp path, final path)
};

/// Whether `name` is `pattern` (with at most one `*`, standing for one or more characters).
[[nodiscard]] bool OwnedNameMatches(const std::string& pattern, const std::string& name);

/// The lock file of an output directory.
inline constexpr const char* kLockFileName = ".quadtune.lock";

}  // namespace quadtune::report

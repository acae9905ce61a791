// Test helpers for end-to-end tests: run the quadtune binary (QUADTUNE_BIN) as a child process
// with its stdout and stderr captured to files, and unique temporary directories that clean up
// after themselves. Header-only; used by tests/integration and tests/problem.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>

namespace quadtune::testing {

namespace fs = std::filesystem;

/// The repository root: QUADTUNE_SOURCE_DIR, else the directory the build was configured from
/// (QUADTUNE_TEST_SOURCE_DIR, set by tests/*/CMakeLists.txt), else the working directory.
inline fs::path SourceDir() {
  if (const char* env = std::getenv("QUADTUNE_SOURCE_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
#ifdef QUADTUNE_TEST_SOURCE_DIR
  return QUADTUNE_TEST_SOURCE_DIR;
#else
  return fs::current_path();
#endif
}

/// Path of the quadtune binary: QUADTUNE_BIN, else the build's own binary (QUADTUNE_TEST_BIN,
/// set by tests/*/CMakeLists.txt), else empty. The fallback lets a test binary run by hand (or
/// by a ctest whose ENVIRONMENT did not arrive: gtest_discover_tests once flattened a list of
/// two entries so that QUADTUNE_BIN was lost) still test the binary it was built with.
inline std::string QuadtuneBinary() {
  if (const char* env = std::getenv("QUADTUNE_BIN"); env != nullptr && *env != '\0') return env;
#ifdef QUADTUNE_TEST_BIN
  return QUADTUNE_TEST_BIN;
#else
  return {};
#endif
}

inline std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) ADD_FAILURE() << "cannot write " << path;
}

/// A fresh, empty directory under the system temporary directory, unique per process and per
/// object (test name, pid, counter); removed with its contents on destruction.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    std::string test = "test";
    if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info()) {
      test = std::string(info->test_suite_name()) + "." + info->name();
    }
    for (char& c : test) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
      if (!ok) c = '_';
    }
    path_ = fs::temp_directory_path() /
            ("quadtune_" + test + "_" + std::to_string(::getpid()) + "_" +
             std::to_string(counter.fetch_add(1)));
    std::error_code ec;
    fs::remove_all(path_, ec);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  [[nodiscard]] const fs::path& path() const { return path_; }
  [[nodiscard]] fs::path operator/(const std::string& name) const { return path_ / name; }

  /// Every entry below the directory except those named in `except` (paths relative to it).
  [[nodiscard]] std::vector<std::string> Entries(const std::vector<std::string>& except = {}) const {
    std::vector<std::string> out;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(path_, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const std::string rel = fs::relative(it->path(), path_).string();
      bool skip = false;
      for (const auto& e : except) skip = skip || rel == e;
      if (!skip) out.push_back(rel);
    }
    return out;
  }

 private:
  fs::path path_;
};

/// Outcome of one run of the binary.
struct ProcessResult {
  bool exited = false;   ///< Ended by exit() (not by a signal).
  int exit_code = -1;    ///< When exited.
  int signal = 0;        ///< When killed by a signal.
  std::string out, err;  ///< Captured stdout and stderr.
  std::string command;   ///< The shell command, for messages.

  [[nodiscard]] bool crashed() const { return !exited; }
  [[nodiscard]] std::string Describe() const {
    std::ostringstream s;
    s << "command: " << command << "\n";
    if (exited) {
      s << "exit code " << exit_code << "\n";
    } else {
      s << "killed by signal " << signal << "\n";
    }
    s << "--- stdout ---\n" << out << "--- stderr ---\n" << err;
    return s.str();
  }
};

inline std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

/// Runs `QUADTUNE_BIN args...` in the current working directory (the repository root under
/// ctest) with stdout and stderr captured to files in `capture_dir` (which must not be a
/// directory the test inspects for left-over files). `exec` replaces the shell, so a crash of
/// quadtune shows as a signal rather than as the shell's exit code 128 + n.
/// `stdin_file` is what quadtune reads on stdin (/dev/null unless given).
/// `working_dir`, when given, is the child's working directory (for relative defaults such as
/// the run directory out/NAME/COMMAND); the binary path must then be absolute.
inline ProcessResult RunQuadtune(const std::vector<std::string>& args, const fs::path& capture_dir,
                                 const fs::path& stdin_file = "/dev/null", const fs::path& working_dir = {}) {
  ProcessResult r;
  const std::string bin = QuadtuneBinary();
  const fs::path out = capture_dir / "stdout.txt", err = capture_dir / "stderr.txt";
  r.command = (working_dir.empty() ? std::string() : "cd " + ShellQuote(working_dir.string()) + " && ") + "exec " +
              ShellQuote(bin);
  for (const auto& a : args) r.command += " " + ShellQuote(a);
  const std::string full = r.command + " <" + ShellQuote(stdin_file.string()) + " >" + ShellQuote(out.string()) + " 2>" +
                           ShellQuote(err.string());
  const int status = std::system(full.c_str());
  if (status != -1 && WIFEXITED(status)) {
    r.exited = true;
    r.exit_code = WEXITSTATUS(status);
  } else if (status != -1 && WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
  }
  r.out = ReadText(out);
  r.err = ReadText(err);
  std::error_code ec;
  fs::remove(out, ec);
  fs::remove(err, ec);
  return r;
}

}  // namespace quadtune::testing

/// Fails (and returns from) a test that needs the binary when QUADTUNE_BIN is not set: a test
/// that silently does not run would hide a broken build set-up.
#define QUADTUNE_REQUIRE_BINARY()                                                           \
  do {                                                                                      \
    if (::quadtune::testing::QuadtuneBinary().empty()) {                                    \
      FAIL() << "QUADTUNE_BIN is not set: run the test through ctest, or set it by hand";   \
    }                                                                                       \
  } while (false)

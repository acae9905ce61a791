#include "report/output_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "common/errors.h"

namespace quadtune::report {

namespace fs = std::filesystem;

namespace {
/// The permissions of a new file: 0666 less the process's umask, as open(2) would give (mkstemp
/// makes 0600, which is for secrets; run files are read by others unless the umask says not).
/// Read from /proc/self/status, which leaves the umask alone; umask(2) can only be read by
/// setting it, which would race with files created by other threads.
mode_t NewFileMode() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Umask:", 0) == 0) {
      try {
        return static_cast<mode_t>(0666 & ~std::stoul(line.substr(6), nullptr, 8));
      } catch (const std::exception&) {
        break;
      }
    }
  }
  return 0644;  // no /proc: the usual umask 022
}

/// Writes `content` to a new file next to `final_path` (created exclusively by mkstemp, so a
/// planted file or link is never followed), flushed and synced; returns its name.
std::string WriteTemp(const std::string& final_path, const std::string& content) {
  std::string tmpl = final_path + ".tmp.XXXXXX";
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) throw InputError(final_path + ": cannot write the file: " + std::strerror(errno));
  ::fchmod(fd, NewFileMode());
  std::size_t done = 0;
  bool ok = true;
  while (ok && done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  ok = ok && ::fsync(fd) == 0;
  const bool closed = ::close(fd) == 0;
  if (!ok || !closed) {
    ::unlink(tmpl.c_str());
    throw InputError(final_path + ": writing the file failed (disk full?)");
  }
  return tmpl;
}

bool SameFile(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec) && !ec;
}
}  // namespace

bool OwnedNameMatches(const std::string& pattern, const std::string& name) {
  const std::size_t star = pattern.find('*');
  if (star == std::string::npos) return pattern == name;
  const std::string prefix = pattern.substr(0, star), suffix = pattern.substr(star + 1);
  return name.size() > prefix.size() + suffix.size() && name.rfind(prefix, 0) == 0 &&
         name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::vector<std::string> OutputDir::Present() const {
  std::vector<std::string> present;
  std::error_code ec;
  for (const std::string& name : policy_.owns) {
    if (fs::exists(fs::symlink_status(File(name), ec))) present.push_back(name);
  }
  for (const std::string& pattern : policy_.owns_patterns) {
    std::vector<std::string> found;
    for (fs::directory_iterator it(path_, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (OwnedNameMatches(pattern, name) && name.find(".tmp.") == std::string::npos) {
        found.push_back(name);
      }
    }
    std::sort(found.begin(), found.end());
    present.insert(present.end(), found.begin(), found.end());
  }
  return present;
}

bool OutputDir::Owns(const std::string& name) const {
  if (name == "problem.yaml") return true;
  for (const std::string& owned : policy_.owns) {
    if (owned == name) return true;
  }
  for (const std::string& pattern : policy_.owns_patterns) {
    if (OwnedNameMatches(pattern, name)) return true;
  }
  return false;
}

OutputDir::OutputDir(std::string path, OutputPolicy policy)
    : path_(std::move(path)), policy_(std::move(policy)) {
  std::error_code ec;
  if (!fs::exists(path_, ec)) {
    fs::create_directories(path_, ec);
    if (ec) throw InputError(path_ + ": cannot create the output directory: " + ec.message());
    created_ = true;
  } else if (!fs::is_directory(path_, ec)) {
    throw InputError(path_ + ": exists and is not a directory");
  }
  try {
    // The lock: flock on DIR/.quadtune.lock, held until Release(). After locking, the path must
    // still name the locked file (a run that released and removed it in between would leave us
    // holding a lock nobody else sees): else try again.
    const std::string lock = File(kLockFileName);
    for (int attempt = 0; lock_fd_ < 0; ++attempt) {
      const int fd =
          ::open(lock.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK, 0666);
      if (fd < 0) {
        throw InputError(lock + ": cannot create the lock file of the output directory: " +
                         std::strerror(errno));
      }
      // The lock file is truncated and written below: a hard link planted at its name (which
      // O_NOFOLLOW does not see) would have that done to another file.
      struct stat own {};
      if (::fstat(fd, &own) != 0 || !S_ISREG(own.st_mode) || own.st_nlink != 1) {
        ::close(fd);
        throw InputError(lock + ": is not a regular file with a single name (a hard link?); "
                                "remove it, or choose another --out");
      }
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        char buf[256] = {};
        const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
        ::close(fd);
        std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
        while (!holder.empty() && (holder.back() == '\n' || holder.back() == '\r')) holder.pop_back();
        if (err == EWOULDBLOCK) {
          throw InputError(path_ + ": another quadtune run is writing this directory" +
                           (holder.empty() ? std::string() : " (" + holder + ")") +
                           "; wait for it to end or choose another --out");
        }
        throw InputError(lock + ": cannot lock the output directory: " + std::strerror(err));
      }
      struct stat held {}, named {};
      if (::fstat(fd, &held) == 0 && ::lstat(lock.c_str(), &named) == 0 &&
          held.st_dev == named.st_dev && held.st_ino == named.st_ino) {
        lock_fd_ = fd;
        const std::string who = "pid " + std::to_string(::getpid()) +
                                (policy_.command.empty() ? "" : ": " + policy_.command) + "\n";
        if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, who.data(), who.size(), 0) < 0) {
          // The lock holds without its note; the note only names the holder.
        }
      } else {
        ::close(fd);
        if (attempt >= 5) throw InputError(lock + ": the lock file keeps changing; try again");
      }
    }
    // Inputs: none may be a file this command writes.
    std::vector<std::string> writes = policy_.owns;
    writes.emplace_back("problem.yaml");
    for (const std::string& in : policy_.inputs) {
      for (const std::string& name : writes) {
        if (SameFile(in, File(name))) {
          throw InputError(path_ + ": --out would overwrite the input " + in + " (this command writes " +
                           name + " there); choose another --out");
        }
      }
    }
    // An earlier run's files: not replaced without --force (or continued with --resume).
    if (!created_ && !policy_.resume && !policy_.force) {
      const std::vector<std::string> present = Present();
      if (!present.empty()) {
        std::string list;
        for (const auto& n : present) list += (list.empty() ? "" : ", ") + n;
        throw InputError(path_ + ": holds an earlier run (" + list + "); pass --force to replace "
                         "its files, --resume to continue it (tune, stress), or choose another --out");
      }
    }
  } catch (...) {
    Release();
    if (created_) fs::remove(path_, ec);
    throw;
  }
}

void OutputDir::Release() noexcept {
  if (lock_fd_ < 0) return;
  // Removed while still held: a run waiting on the old file sees the path change and retries.
  std::error_code ec;
  fs::remove(File(kLockFileName), ec);
  ::close(lock_fd_);
  lock_fd_ = -1;
}

OutputDir::~OutputDir() {
  std::error_code ec;
  if (!committed_) {
    for (const auto& [tmp, final_path] : staged_) fs::remove(tmp, ec);
  }
  Release();
  if (!committed_ && created_) fs::remove(path_, ec);  // only removes it if empty
}

std::string OutputDir::File(const std::string& name) const { return (fs::path(path_) / name).string(); }

void OutputDir::Stage(const std::string& name, const std::string& content) {
  // A file the policy does not name would escape the earlier-run check and --force's clean-up:
  // a programming error of the command, caught by every test that runs it.
  if (!Owns(name)) {
    throw std::logic_error(path_ + ": " + name + " is not in the owned files of " +
                           (policy_.command.empty() ? "this command" : policy_.command));
  }
  const std::string final_path = File(name);
  for (const std::string& in : policy_.inputs) {
    if (SameFile(in, final_path)) {
      throw InputError(final_path + ": is an input of this run; it is not overwritten");
    }
  }
  staged_.emplace_back(WriteTemp(final_path, content), final_path);
}

void OutputDir::Commit() {
  // All or nothing, as far as POSIX allows (it has no rename of several files at once):
  //  1. every file that a staged one will replace gets a backup, a hard link (or, where the file
  //     system has none, a copy) under a temporary name: the originals stay in place;
  //  2. the staged files are renamed into place, each rename atomic;
  //  3. if a rename fails (a directory in the way, say), the files already renamed are undone:
  //     a replaced file is renamed back from its backup (atomic), a new one is removed; then the
  //     backups are removed and the error is thrown. Only on success are the backups removed.
  // Remaining window: a crash (power loss, SIGKILL) during step 2 leaves some files new and some
  // old, plus the *.tmp.XXXXXX (mkstemp) and *.bak.PID files; and if the directory stops accepting renames in
  // the middle of step 2, undoing may fail too (the error then says which files are left).
  struct Entry {
    std::string tmp, final_path, backup;  // backup empty: nothing to restore (new file)
  };
  std::vector<Entry> entries;
  entries.reserve(staged_.size());
  auto remove_backups = [&entries] {
    std::error_code ec;
    for (const Entry& e : entries) {
      if (!e.backup.empty()) fs::remove(e.backup, ec);
    }
  };
  for (const auto& [tmp, final_path] : staged_) {
    Entry e{tmp, final_path, ""};
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(final_path, ec);
    if (fs::is_regular_file(st) || fs::is_symlink(st)) {
      e.backup = final_path + ".bak." + std::to_string(::getpid());
      // linkat with no flags links a symlink itself, not its target.
      if (::linkat(AT_FDCWD, final_path.c_str(), AT_FDCWD, e.backup.c_str(), 0) != 0) {
        const auto options = fs::copy_options::copy_symlinks;
        fs::copy(final_path, e.backup, options, ec);
        if (ec) {
          remove_backups();
          throw InputError(final_path + ": cannot keep a backup of the file it replaces (" +
                           e.backup + "): " + ec.message());
        }
      }
    }
    entries.push_back(std::move(e));
  }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    std::error_code ec;
    fs::rename(entries[i].tmp, entries[i].final_path, ec);
    if (!ec) continue;
    std::string message =
        entries[i].final_path + ": cannot move the file into place: " + ec.message();
    std::string not_undone;
    for (std::size_t j = 0; j < i; ++j) {
      Entry& e = entries[j];
      std::error_code undo;
      if (e.backup.empty()) {
        fs::remove(e.final_path, undo);
      } else {
        fs::rename(e.backup, e.final_path, undo);
      }
      if (!undo) continue;
      not_undone += "\n  " + e.final_path + ": " + undo.message();
      if (!e.backup.empty()) {
        not_undone += " (the old file is " + e.backup + ")";
        e.backup.clear();  // the only copy of the old file: keep it
      }
    }
    remove_backups();
    if (!not_undone.empty()) {
      message += "\nand these files already moved into place could not be undone:" + not_undone;
    } else {
      message += "\nNothing in " + path_ + " was changed.";
    }
    throw InputError(message);
  }
  remove_backups();
  committed_ = true;
  // Files of an owned pattern (trace_*.csv, ...) that this run did not write are an earlier
  // run's (kept only under --force or --resume): removed, so the directory holds one run. A
  // file that cannot be removed is left; the report reads only the files the run lists.
  std::vector<std::string> written;
  for (const Entry& e : entries) written.push_back(fs::path(e.final_path).filename().string());
  for (const std::string& name : Present()) {
    const bool pattern_file = std::any_of(
        policy_.owns_patterns.begin(), policy_.owns_patterns.end(),
        [&](const std::string& p) { return OwnedNameMatches(p, name); });
    if (pattern_file && std::find(written.begin(), written.end(), name) == written.end()) {
      std::error_code ec;
      fs::remove(File(name), ec);
    }
  }
  // The run's files are in place: the directory is free for the next command (the report
  // written after a run takes the lock again).
  Release();
}

}  // namespace quadtune::report

#include "report/output_dir.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "common/errors.h"

namespace quadtune::report {

namespace fs = std::filesystem;

namespace {
std::string TempName(const std::string& final_path) {
  return final_path + ".tmp." + std::to_string(::getpid());
}

void WriteAndSync(const std::string& path, const std::string& content) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw InputError(path + ": cannot write the file");
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size() &&
                  std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::remove(path.c_str());
    throw InputError(path + ": writing the file failed (disk full?)");
  }
}
}  // namespace

OutputDir::OutputDir(std::string path) : path_(std::move(path)) {
  std::error_code ec;
  if (!fs::exists(path_, ec)) {
    fs::create_directories(path_, ec);
    if (ec) throw InputError(path_ + ": cannot create the output directory: " + ec.message());
    created_ = true;
  } else if (!fs::is_directory(path_, ec)) {
    throw InputError(path_ + ": exists and is not a directory");
  }
}

OutputDir::~OutputDir() {
  if (committed_) return;
  std::error_code ec;
  for (const auto& [tmp, final_path] : staged_) fs::remove(tmp, ec);
  if (created_) fs::remove(path_, ec);  // only removes it if empty
}

std::string OutputDir::File(const std::string& name) const { return (fs::path(path_) / name).string(); }

void OutputDir::Stage(const std::string& name, const std::string& content) {
  const std::string final_path = File(name);
  const std::string tmp = TempName(final_path);
  WriteAndSync(tmp, content);
  staged_.emplace_back(tmp, final_path);
}

void OutputDir::Commit() {
  for (const auto& [tmp, final_path] : staged_) {
    std::error_code ec;
    fs::rename(tmp, final_path, ec);
    if (ec) throw InputError(final_path + ": cannot move the file into place: " + ec.message());
  }
  committed_ = true;
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = TempName(path);
  WriteAndSync(tmp, content);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path + ": cannot move the file into place");
  }
}

}  // namespace quadtune::report

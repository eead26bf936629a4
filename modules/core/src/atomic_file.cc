#include "mmt/core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <fstream>

#include "mmt/core/error.h"

namespace mmt {
namespace {

std::filesystem::path TempNameFor(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string stem = path.stem().string();
  const std::string tag = ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return path.parent_path() / ("." + stem + tag + path.extension().string());
}

void EnsureParent(const std::filesystem::path& path) {
  const auto parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) throw Error(parent.string() + ": cannot create directory: " + ec.message());
}

}  // namespace

AtomicOutputFile::AtomicOutputFile(const std::filesystem::path& path)
    : path_(path), temp_(TempNameFor(path)) {
  EnsureParent(path_);
}

AtomicOutputFile::~AtomicOutputFile() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void AtomicOutputFile::Commit() {
  std::error_code ec;
  if (!std::filesystem::exists(temp_, ec)) {
    throw Error(path_.string() + ": nothing was written");
  }
  std::filesystem::rename(temp_, path_, ec);
  if (ec) throw Error(path_.string() + ": cannot move into place: " + ec.message());
  committed_ = true;
}

void WriteFileAtomic(const std::filesystem::path& path, std::string_view content) {
  AtomicOutputFile out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary | std::ios::trunc);
    if (!f) throw Error(path.string() + ": cannot open for writing");
    f.write(content.data(), static_cast<std::streamsize>(content.size()));
    f.flush();
    if (!f) throw Error(path.string() + ": write failed");
  }
  out.Commit();
}

}  // namespace mmt

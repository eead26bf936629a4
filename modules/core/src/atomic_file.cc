#include "mmt/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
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

// Whether two regular files hold the same bytes (false when either cannot be read).
bool SameBytes(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(b, ec)) return false;
  const auto size = std::filesystem::file_size(a, ec);
  if (ec || std::filesystem::file_size(b, ec) != size || ec) return false;
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  if (!fa || !fb) return false;
  char ba[1 << 14], bb[1 << 14];
  for (std::uintmax_t left = size; left > 0;) {
    const std::streamsize n = static_cast<std::streamsize>(std::min<std::uintmax_t>(left, sizeof(ba)));
    if (!fa.read(ba, n) || !fb.read(bb, n) || std::memcmp(ba, bb, static_cast<size_t>(n)) != 0) return false;
    left -= static_cast<std::uintmax_t>(n);
  }
  return true;
}

}  // namespace

AtomicOutputFile::AtomicOutputFile(const std::filesystem::path& path) : path_(path), temp_(TempNameFor(path)) { EnsureParent(path_); }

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
  // The same bytes again leave the file as it was, its modification time too: the resume stamps
  // of later stages (which name their inputs by size and time) stay valid when a rerun rewrites
  // an input unchanged, even while another process reads it.
  if (SameBytes(temp_, path_)) {
    std::filesystem::remove(temp_, ec);
    committed_ = true;
    return;
  }
  std::filesystem::rename(temp_, path_, ec);
  if (ec) throw Error(path_.string() + ": cannot move into place: " + ec.message());
  committed_ = true;
}

void WriteFileAtomic(const std::filesystem::path& path, std::string_view content) {
  AtomicOutputFile out(path);
  // POSIX calls rather than a stream, so a full disk names itself (ENOSPC) and close() is checked:
  // some file systems (NFS, quotas) report a failed write only there.
  const int fd = ::open(out.temp_path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(path.string() + ": cannot open for writing: " + std::strerror(errno));
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      throw Error(path.string() + ": write failed after " + std::to_string(written) + " of " + std::to_string(content.size()) +
                  " bytes: " + std::strerror(err));
    }
    written += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) throw Error(path.string() + ": write failed on closing: " + std::strerror(errno));
  out.Commit();
}

}  // namespace mmt

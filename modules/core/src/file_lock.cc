#include "mmt/core/file_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "mmt/core/error.h"

namespace mmt {

FileLock::FileLock(const std::filesystem::path& path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(path.string() + ": cannot open: " + std::strerror(errno));
  while (::flock(fd_, LOCK_EX) != 0) {
    if (errno != EINTR) {
      const int e = errno;
      ::close(fd_);
      throw Error(path.string() + ": cannot lock: " + std::strerror(e));
    }
  }
}

FileLock::~FileLock() { ::close(fd_); }  // closing releases the lock

}  // namespace mmt

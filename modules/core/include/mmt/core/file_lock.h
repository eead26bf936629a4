#pragma once
// An exclusive lock on a file (flock), held for the object's lifetime: processes that share a
// folder (benches sharing a cache, the ranks of an MPI job) take turns through it. The kernel
// releases it when the holder closes the file or dies, killed or not.

#include <filesystem>

namespace mmt {

class FileLock {
 public:
  // Opens (creating) `path` and waits for the lock; throws Error naming the file when it can do
  // neither (a read-only folder; a file system without flock, such as Lustre without its option).
  explicit FileLock(const std::filesystem::path& path);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace mmt

#pragma once
// A full disk on demand: a tmpfs of a given size (or read-only) mounted at a fresh folder for one
// test and lazily unmounted afterwards. Mounting needs root, which CI has; without it the test is
// skipped, saying why (GTEST_SKIP in the test, on !mounted()).

#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

namespace mmt::testing {

class SmallDisk {
 public:
  SmallDisk(const std::filesystem::path& where, size_t bytes, bool read_only = false) : path_(where) {
    std::filesystem::create_directories(path_);
    const std::string size = "size=" + std::to_string(bytes);
    mounted_ = ::mount("tmpfs", path_.c_str(), "tmpfs", read_only ? MS_RDONLY : 0, size.c_str()) == 0;
    if (!mounted_) why_ = std::string("cannot mount a tmpfs (") + std::strerror(errno) + "; the test needs root)";
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;

  bool mounted() const { return mounted_; }
  const std::string& why_not() const { return why_; }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  // Grows (or shrinks) the file system, keeping what is on it: the disk after the user made room.
  bool Resize(size_t bytes) {
    const std::string size = "size=" + std::to_string(bytes);
    return ::mount("tmpfs", path_.c_str(), "tmpfs", MS_REMOUNT, size.c_str()) == 0;
  }

 private:
  std::filesystem::path path_;
  bool mounted_ = false;
  std::string why_;
};

}  // namespace mmt::testing

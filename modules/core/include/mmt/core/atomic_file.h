#pragma once
// Every output is written to a temporary name beside its destination and renamed into place,
// so a reader (or a rerun after a crash) never sees a half-written file. Rewriting a file with the
// bytes it already holds leaves it untouched (its modification time too).

#include <filesystem>
#include <string_view>

namespace mmt {

// Writes `content` to `path` atomically; creates the parent directory. Throws mmt::Error on failure.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

// For writers that insist on a file name (OpenCV, PCL, VTK): write to temp_path(), then Commit().
// Without Commit() the destructor removes the temporary file.
class AtomicOutputFile {
 public:
  explicit AtomicOutputFile(const std::filesystem::path& path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  // Temporary name in the destination's directory, keeping its extension (writers choose the
  // format by it).
  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& path() const { return path_; }
  // Renames the temporary file onto the destination (or drops it when the destination already
  // holds the same bytes); throws when it does not exist.
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

}  // namespace mmt

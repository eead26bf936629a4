#pragma once
// Runs that resume: a long job (mmt track, mmt render) records each unit of work (a frame) as it
// completes, every file renamed into place (atomic_file.h). A rerun with the same settings keeps
// what is complete and does the rest; a rerun with other settings starts over. The settings are a
// stamp: key = value lines, input files by path, size and content.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mmt {

class ResumeStamp {
 public:
  void Add(std::string_view key, std::string_view value);
  void Add(std::string_view key, double value);  // round-trip precision
  // The file's absolute path, size and a digest of its bytes ("missing" when it does not exist):
  // a rerun that rewrote an input with the same bytes (a model folder built again) keeps the stamp.
  void AddFile(std::string_view key, const std::filesystem::path& file);
  // The file's absolute path, size and modification time: for a file too large to read each time
  // (mmt's own binary).
  void AddFileTime(std::string_view key, const std::filesystem::path& file);
  // A 64-bit FNV-1a digest of the bytes (a model's points, a motion's poses).
  void AddContent(std::string_view key, std::string_view bytes);
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

// A 64-bit FNV-1a digest of the bytes as 16 hex digits: names what a stamp or a kept result is of
// (not cryptographic: a reader that must be sure compares the bytes too).
std::string DigestHex(std::string_view bytes);

// Compares `stamp` with the one saved in `stamp_file`. Same: returns true (resume). Different or
// none: returns false after removing the files and folders of `clear` (the partial outputs of
// other settings) and saving the new stamp, so that the next run resumes from this one.
bool ResumeOrStartOver(const std::filesystem::path& stamp_file, const ResumeStamp& stamp, const std::vector<std::filesystem::path>& clear);

// Removes, under `dir` (recursively), the temporary files and folders of runs that were killed
// before they could rename them into place (".NAME.tmp-PID-N.EXT", ".NAME.tmp-PID"), except those
// of processes still running. Returns how many were removed.
int RemoveStaleTemporaries(const std::filesystem::path& dir);
// Whether a file name is such a temporary (a hidden name holding ".tmp-").
bool IsTemporaryName(std::string_view filename);

}  // namespace mmt

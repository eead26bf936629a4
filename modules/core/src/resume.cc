#include "mmt/core/resume.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt {
namespace fs = std::filesystem;

void ResumeStamp::Add(std::string_view key, std::string_view value) {
  text_.append(key);
  text_ += " = ";
  for (char c : value) text_ += c == '\n' ? ' ' : c;
  text_ += '\n';
}

void ResumeStamp::Add(std::string_view key, double value) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", value);
  Add(key, buf);
}

void ResumeStamp::AddFile(std::string_view key, const fs::path& file) {
  std::error_code ec;
  const fs::path abs = fs::absolute(file, ec);
  if (!fs::is_regular_file(file, ec)) {
    Add(key, abs.string() + " missing");
    return;
  }
  std::string bytes;
  try {
    bytes = ReadTextFile(file);
  } catch (const std::exception&) {
    Add(key, abs.string() + " unreadable");
    return;
  }
  Add(key, abs.string() + " " + std::to_string(bytes.size()) + " bytes, digest " + DigestHex(bytes));
}

void ResumeStamp::AddFileTime(std::string_view key, const fs::path& file) {
  std::error_code ec;
  const fs::path abs = fs::absolute(file, ec);
  const auto size = fs::file_size(file, ec);
  if (ec) {
    Add(key, abs.string() + " missing");
    return;
  }
  const auto mtime = fs::last_write_time(file, ec).time_since_epoch();
  const long long ns = std::chrono::duration_cast<std::chrono::nanoseconds>(mtime).count();
  Add(key, abs.string() + " " + std::to_string(size) + " bytes, modified " + std::to_string(ns));
}

void ResumeStamp::AddContent(std::string_view key, std::string_view bytes) {
  Add(key, DigestHex(bytes) + " (" + std::to_string(bytes.size()) + " bytes)");
}

std::string DigestHex(std::string_view bytes) {
  uint64_t h = 14695981039346656037ull;  // FNV-1a, 64 bits
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[24];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

bool ResumeOrStartOver(const fs::path& stamp_file, const ResumeStamp& stamp, const std::vector<fs::path>& clear) {
  std::error_code ec;
  if (fs::exists(stamp_file, ec)) {
    std::FILE* f = std::fopen(stamp_file.c_str(), "rb");
    std::string saved;
    if (f) {
      char buf[4096];
      size_t n;
      while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) saved.append(buf, n);
      std::fclose(f);
    }
    if (saved == stamp.text()) return true;
  }
  for (const fs::path& p : clear) {
    fs::remove_all(p, ec);
    if (ec) throw Error(p.string() + ": cannot remove the outputs of other settings: " + ec.message());
  }
  WriteFileAtomic(stamp_file, stamp.text());
  return false;
}

bool IsTemporaryName(std::string_view name) { return !name.empty() && name[0] == '.' && name.find(".tmp-") != std::string_view::npos; }

namespace {

// The process id of a temporary's name (".x.tmp-PID-N.ext" or ".x.tmp-PID"), 0 when none.
pid_t OwnerOf(std::string_view name) {
  const size_t at = name.find(".tmp-");
  if (at == std::string_view::npos) return 0;
  const std::string digits(name.substr(at + 5));
  char* end = nullptr;
  const long pid = std::strtol(digits.c_str(), &end, 10);
  return end == digits.c_str() ? 0 : static_cast<pid_t>(pid);
}

bool Running(pid_t pid) {
  if (pid <= 0) return false;
  if (pid == ::getpid()) return true;
  return ::kill(pid, 0) == 0 || errno == EPERM;
}

}  // namespace

int RemoveStaleTemporaries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  std::vector<fs::path> stale;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!IsTemporaryName(name)) continue;
    if (!Running(OwnerOf(name))) stale.push_back(it->path());
    if (it->is_directory(ec)) it.disable_recursion_pending();
  }
  int removed = 0;
  for (const auto& p : stale) removed += fs::remove_all(p, ec) > 0;
  return removed;
}

}  // namespace mmt

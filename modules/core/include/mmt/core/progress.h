#pragma once
// A progress bar for long work: drawn on stderr when it is a terminal, silent otherwise
// (pipes, CI logs, tests). MMT_PROGRESS=0 silences it on a terminal, MMT_PROGRESS=1 forces it.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>

namespace mmt {

class Progress {
 public:
  // `total` units of work; `stream` defaults to stderr.
  Progress(std::string label, int64_t total, std::FILE* stream = nullptr);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Thread-safe: workers call Advance() as units complete. Redraws at most every 100 ms.
  void Advance(int64_t units = 1);
  // Draws the final state and ends the line (also done by the destructor).
  void Finish();

  bool enabled() const { return enabled_; }
  int64_t done() const { return done_.load(); }

  // "label [#######.............] 35/100  35%  2.1 s, eta 3.9 s", `width` characters of bar.
  static std::string Format(const std::string& label, int64_t done, int64_t total, double elapsed_s, int width = 30);

  // Whether a bar would be drawn on `stream` (a terminal, unless MMT_PROGRESS says otherwise).
  static bool ShouldDraw(std::FILE* stream);

 private:
  void Draw(bool final_line);

  std::string label_;
  int64_t total_;
  std::FILE* stream_;
  bool enabled_;
  bool finished_ = false;
  std::atomic<int64_t> done_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace mmt

#include "mmt/core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace mmt {

Progress::Progress(std::string label, int64_t total, std::FILE* stream)
    : label_(std::move(label)),
      total_(std::max<int64_t>(total, 0)),
      stream_(stream ? stream : stderr),
      enabled_(ShouldDraw(stream_)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

Progress::~Progress() { Finish(); }

bool Progress::ShouldDraw(std::FILE* stream) {
  if (const char* env = std::getenv("MMT_PROGRESS")) {
    if (std::strcmp(env, "0") == 0) return false;
    if (std::strcmp(env, "1") == 0) return true;
  }
  return ::isatty(::fileno(stream)) == 1;
}

std::string Progress::Format(const std::string& label, int64_t done, int64_t total, double elapsed_s, int width) {
  const double frac = total > 0 ? std::clamp(static_cast<double>(done) / total, 0.0, 1.0) : 1.0;
  const int filled = static_cast<int>(frac * width + 0.5);
  std::string bar(filled, '#');
  bar.append(width - filled, '.');
  char tail[96];
  if (done > 0 && done < total) {
    const double eta = elapsed_s * (1.0 - frac) / frac;
    std::snprintf(tail, sizeof(tail), " %lld/%lld %3d%%  %.1f s, eta %.1f s", static_cast<long long>(done), static_cast<long long>(total),
                  static_cast<int>(frac * 100.0), elapsed_s, eta);
  } else {
    std::snprintf(tail, sizeof(tail), " %lld/%lld %3d%%  %.1f s", static_cast<long long>(done), static_cast<long long>(total),
                  static_cast<int>(frac * 100.0), elapsed_s);
  }
  return label + " [" + bar + "]" + tail;
}

void Progress::Advance(int64_t units) {
  done_.fetch_add(units);
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;
  if (now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  Draw(false);
}

void Progress::Finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (enabled_) Draw(true);
}

void Progress::Draw(bool final_line) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string line = Format(label_, std::min(done_.load(), total_), total_, elapsed);
  std::fprintf(stream_, "\r%s\033[K%s", line.c_str(), final_line ? "\n" : "");
  std::fflush(stream_);
}

}  // namespace mmt

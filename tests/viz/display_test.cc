// viz::RequireDisplay against an X server that resets: Xvfb started without -noreset resets when
// its last client disconnects and drops the clients that connect meanwhile (VTK, which opens a
// connection per window, then crashed in XSync under mpirun). Four processes open and close
// connections as fast as they can on one such server (the test's own, not ctest's xvfb-run's),
// first as they are, then each after RequireDisplay, which holds its first connection: then none
// is refused.

#include "mmt/viz/display.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../support/temp_dir.h"
#include "mmt/core/text.h"

// Last: Xlib defines macros (None, Bool, Status) that gtest's headers would trip on.
#include <X11/Xlib.h>

namespace mmt::viz {
namespace {

constexpr int kProcesses = 4;
constexpr int kConnections = 300;  // a process's connections opened and closed in turn
// A worker's exit status: kRefusedBase + its refused connections (at most kMaxRefused), or
// kCouldNotHold; anything else is Xlib ending it (its I/O error handler exits with 1).
constexpr int kRefusedBase = 10;
constexpr int kMaxRefused = 200;
constexpr int kCouldNotHold = 255;

// How the workers of one round ended.
struct Round {
  int refused = 0;  // connections XOpenDisplay refused, summed
  int ended_by_server = 0;  // workers Xlib ended on a connection the server dropped (exit 1)
  std::string failures;  // workers that did not run their loop: how each ended
};

// In `kProcesses` processes at once, each `kConnections` connections opened and closed, after
// RequireDisplay when `hold`.
Round OpenAndCloseConnections(bool hold) {
  std::fflush(nullptr);
  std::vector<pid_t> workers;
  for (int p = 0; p < kProcesses; ++p) {
    const pid_t pid = fork();
    if (pid != 0) {
      workers.push_back(pid);
      continue;
    }
    // A connection the server drops while Xlib writes to it raises SIGPIPE, which ended a worker
    // of the round without the held connection in 3 of 30 runs here (and failed CI); ignored,
    // XOpenDisplay returns null instead, or Xlib's I/O error handler exits with 1.
    std::signal(SIGPIPE, SIG_IGN);
    int refused = 0;
    try {
      if (hold) RequireDisplay();
    } catch (...) {
      _exit(kCouldNotHold);
    }
    for (int i = 0; i < kConnections; ++i) {
      if (Display* d = XOpenDisplay(nullptr)) {
        XCloseDisplay(d);
      } else {
        ++refused;
      }
    }
    _exit(kRefusedBase + (refused > kMaxRefused ? kMaxRefused : refused));
  }
  Round round;
  for (const pid_t pid : workers) {
    int status = 0;
    if (waitpid(pid, &status, 0) < 0) {
      round.failures += " waitpid failed;";
    } else if (WIFSIGNALED(status)) {
      round.failures += " killed by signal " + std::to_string(WTERMSIG(status)) + ";";
    } else if (WEXITSTATUS(status) == kCouldNotHold) {
      round.failures += " RequireDisplay threw;";
    } else if (WEXITSTATUS(status) >= kRefusedBase) {
      round.refused += WEXITSTATUS(status) - kRefusedBase;
    } else {
      ++round.ended_by_server;
    }
  }
  return round;
}

// An Xvfb of the test's own, as xvfb-run starts it but without -noreset: it resets whenever its
// last client leaves. Stopped when the test ends.
class ResettingXvfb {
 public:
  explicit ResettingXvfb(const std::string& log) {
    int fds[2];
    if (pipe(fds) != 0) return;
    std::fflush(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[0]);
      if (FILE* f = std::freopen(log.c_str(), "w", stderr)) (void)f;
      const std::string fd = std::to_string(fds[1]);
      // -displayfd: the server takes a free display number and writes it there once it listens.
      execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "64x64x24", "-nolisten", "tcp", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    // Kept open while the server runs: Xvfb writes its number there again at every reset, and a
    // closed pipe is a fatal error to it ("Cannot write display number to fd").
    numbers_ = fds[0];
    char buf[32] = {0};
    const ssize_t n = read(numbers_, buf, sizeof buf - 1);
    if (n > 0) display_ = ":" + std::to_string(std::atoi(buf));
  }
  ~ResettingXvfb() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
    if (numbers_ >= 0) close(numbers_);
  }
  const std::string& display() const { return display_; }
  // "running", or how it ended.
  std::string State() const {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == 0) return "running";
    if (r < 0) return "gone";
    return WIFEXITED(status) ? "exited with " + std::to_string(WEXITSTATUS(status)) : "killed by signal " + std::to_string(WTERMSIG(status));
  }

 private:
  pid_t pid_ = -1;
  int numbers_ = -1;  // the read end of -displayfd's pipe
  std::string display_;
};

TEST(Display, AHeldConnectionKeepsAResettingServerFromDroppingClients) {
  testing::TempDir dir;
  const std::string log = (dir / "xvfb.log").string();
  const ResettingXvfb server(log);
  ASSERT_FALSE(server.display().empty()) << "Xvfb did not start (package xvfb)";
  setenv("DISPLAY", server.display().c_str(), 1);
  const Round as_they_are = OpenAndCloseConnections(false);
  // The last of those connections to close reset the server; the next round starts after it.
  usleep(300 * 1000);
  const Round held = OpenAndCloseConnections(true);
  // Not asserted: how the round without the held connection went (by chance: 14 to 48 of 1200
  // refused in 20 runs here).
  RecordProperty("refused_without_held_connection", as_they_are.refused);
  RecordProperty("ended_by_server_without_held_connection", as_they_are.ended_by_server);
  RecordProperty("failures_without_held_connection", as_they_are.failures);
  ASSERT_EQ(held.failures, "") << "with RequireDisplay on " << server.display() << ", Xvfb " << server.State() << ":\n" << ReadTextFile(log);
  EXPECT_EQ(held.refused, 0) << "of " << kProcesses * kConnections << " connections, with each process holding one (" << as_they_are.refused
                             << " without)";
  EXPECT_EQ(held.ended_by_server, 0) << "workers ended by Xlib on a dropped connection, with each process holding one ("
                                     << as_they_are.ended_by_server << " without)";
}

}  // namespace
}  // namespace mmt::viz

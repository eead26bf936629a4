#include "mmt/viz/display.h"

#include <X11/Xlib.h>
#include <vtkLogger.h>
#include <vtkObject.h>
#include <vtkOutputWindow.h>

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>

#include "mmt/core/error.h"
#include "mmt/core/gl_leak_scope.h"

namespace mmt::viz {

namespace {

// An X server started without -noreset (xvfb-run's Xvfb by default) resets when its last client
// disconnects, and drops every client that connects while it does: XOpenDisplay returns null, and
// VTK, which opens a connection of its own for each window, then crashes in XSync. Two processes
// drawing on one server (ranks under mpirun, tests in parallel), or one process closing its last
// window and opening the next, hit that window now and then. The first connection is therefore
// held for the life of the process (the server does not reset while a client is connected), and
// connecting is tried again for a while, in case another process's exit has just begun a reset.
Display* g_held = nullptr;
std::mutex g_held_mutex;

// Up to 2 s (a display that is not there is then named after 2 s).
constexpr int kConnectTries = 40;
constexpr auto kConnectPause = std::chrono::milliseconds(50);

}  // namespace

void RequireDisplay() {
  std::lock_guard<std::mutex> lock(g_held_mutex);
  if (g_held) return;
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) throw Error("VTK rendering needs an X display: run under `xvfb-run -a` (package xvfb)");
  // VTK aborts the process when the server does not answer; ask first.
  MMT_GL_ALLOCATIONS_NOT_LEAK_CHECKED();
  for (int attempt = 0; attempt < kConnectTries && !g_held; ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(kConnectPause);
    g_held = XOpenDisplay(nullptr);
  }
  if (!g_held) throw Error(std::string("cannot connect to the X display ") + display + ": is its server running? (or run under `xvfb-run -a`)");
}

void ShowVtkLogs(bool visible) {
  vtkObject::SetGlobalWarningDisplay(visible ? 1 : 0);
  vtkOutputWindow::SetGlobalWarningDisplay(visible ? 1 : 0);
  vtkLogger::SetStderrVerbosity(visible ? vtkLogger::VERBOSITY_INFO : vtkLogger::VERBOSITY_OFF);
}

}  // namespace mmt::viz

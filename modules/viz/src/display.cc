#include "mmt/viz/display.h"

#include <X11/Xlib.h>
#include <vtkLogger.h>
#include <vtkObject.h>
#include <vtkOutputWindow.h>

#include <atomic>
#include <cstdlib>
#include <string>

#include "mmt/core/error.h"
#include "mmt/core/gl_leak_scope.h"

namespace mmt::viz {

void RequireDisplay() {
  static std::atomic<bool> answered{false};
  if (answered) return;
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) throw Error("VTK rendering needs an X display: run under `xvfb-run -a` (package xvfb)");
  // VTK aborts the process when the server does not answer; ask first.
  MMT_GL_ALLOCATIONS_NOT_LEAK_CHECKED();
  Display* x = XOpenDisplay(nullptr);
  if (!x) throw Error(std::string("cannot connect to the X display ") + display + ": is its server running? (or run under `xvfb-run -a`)");
  XCloseDisplay(x);
  answered = true;
}

void ShowVtkLogs(bool visible) {
  vtkObject::SetGlobalWarningDisplay(visible ? 1 : 0);
  vtkOutputWindow::SetGlobalWarningDisplay(visible ? 1 : 0);
  vtkLogger::SetStderrVerbosity(visible ? vtkLogger::VERBOSITY_INFO : vtkLogger::VERBOSITY_OFF);
}

}  // namespace mmt::viz

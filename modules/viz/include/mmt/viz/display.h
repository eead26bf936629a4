#pragma once
// What VTK needs before it renders, checked so that a missing or dead X display is one clear
// error line instead of VTK's coloured log and abort(); and VTK's own logging, off unless asked.

namespace mmt::viz {

// Throws mmt::Error unless an X display is set and answers (run headless under `xvfb-run -a`).
// The first connection made is kept open until the process exits, so that the server does not
// reset (and drop the connections VTK opens meanwhile) while this process renders.
void RequireDisplay();

// VTK's warnings, errors and log lines on stderr: shown when `visible` (mmt --verbose), else
// dropped (mmt reports what failed in its own words). Off by default.
void ShowVtkLogs(bool visible);

}  // namespace mmt::viz

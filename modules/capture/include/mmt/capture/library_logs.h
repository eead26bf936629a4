#pragma once
// OpenCV's own log lines ("[ WARN:0@0.8] global ...") on stderr: shown when `visible` (mmt
// --verbose), else none (mmt checks what OpenCV returns and reports failures in its own words).
// Off by default in the mmt executable.

namespace mmt::capture {

void ShowOpenCvLogs(bool visible);

}  // namespace mmt::capture

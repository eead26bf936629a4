#pragma once
// Each file registers its subcommands; parsing stays thin, the work is in library functions.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace mmt::capture {
struct Rig;
}

namespace mmt::cli {

void AddMotionCommands(CLI::App& app);
void AddRigCommands(CLI::App& app);
void AddCalibrateCommands(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddBenchCommands(CLI::App& app);
void AddSynthCommand(CLI::App& app);
void AddViewCommand(CLI::App& app);
void AddHullCommand(CLI::App& app);
void AddModelCommands(CLI::App& app);
void AddImportCommands(CLI::App& app);
void AddSegmentCommand(CLI::App& app);
void AddTrackCommand(CLI::App& app);
void AddMeshCommand(CLI::App& app);
void AddRenderCommand(CLI::App& app);
void AddTransferCommand(CLI::App& app);

// Every number a user types gets a sane bound (docs/reliability.md): a value that is not a finite
// number or lies outside [lo, hi] is refused in one line naming the option (exit status 2) before
// any work starts. BoundedLength is the same for lengths with a unit ("5mm"), bounds in metres.
CLI::Validator Bounded(double lo, double hi);
CLI::Validator BoundedLength(double lo_m, double hi_m);

// The cameras of several rig files (a camera each from mmt calibrate intrinsics, or whole rigs),
// in order, their readers' notes printed; names must not repeat.
capture::Rig ReadCameraFiles(const std::vector<std::string>& files);

// This process's command, recorded by main before parsing: what a spread command's kept work
// items depend on (dist::KeepFinishedItems, docs/scale.md): the binary (by path, size and
// modification time), every file the arguments name and the built-in scene files (by content),
// the working folder and every argument.
void RecordCommand(int argc, const char* const* argv);
const std::string& CommandSettings();

// Prints "wrote FILE" to stdout (so scripts can follow what a command produced).
void Wrote(const std::string& path);

}  // namespace mmt::cli

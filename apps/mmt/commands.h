#pragma once
// Each file registers its subcommands; parsing stays thin, the work is in library functions.

#include <CLI/CLI.hpp>
#include <string>

namespace mmt::cli {

void AddMotionCommands(CLI::App& app);
void AddRigCommands(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddBenchCommands(CLI::App& app);
void AddSynthCommand(CLI::App& app);
void AddViewCommand(CLI::App& app);
void AddHullCommand(CLI::App& app);
void AddModelCommands(CLI::App& app);
void AddImportCommands(CLI::App& app);
void AddTrackCommand(CLI::App& app);
void AddMeshCommand(CLI::App& app);
void AddRenderCommand(CLI::App& app);
void AddTransferCommand(CLI::App& app);

// Prints "wrote FILE" to stdout (so scripts can follow what a command produced).
void Wrote(const std::string& path);

}  // namespace mmt::cli

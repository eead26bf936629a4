// mmt: one executable, one subcommand per pipeline stage (`mmt --help`).

#include <cstdio>

#include "commands.h"
#include "mmt/core/error.h"
#include "mmt/core/version.h"

namespace mmt::cli {
void Wrote(const std::string& path) { std::printf("wrote %s\n", path.c_str()); }
}  // namespace mmt::cli

int main(int argc, char** argv) {
  CLI::App app{
      "mmt: markerless human motion transfer (after Cheung, Baker, Hodgins and Kanade).\n"
      "Kinematic models from silhouettes, markerless motion capture and image-based rendering\n"
      "of one person performing another's motion. See README.md and docs/."};
  app.set_version_flag("--version", "mmt " + mmt::VersionString());
  app.require_subcommand(1);
  mmt::cli::AddDemoCommand(app);
  mmt::cli::AddSynthCommand(app);
  mmt::cli::AddViewCommand(app);
  mmt::cli::AddHullCommand(app);
  mmt::cli::AddModelCommands(app);
  mmt::cli::AddImportCommands(app);
  mmt::cli::AddTrackCommand(app);
  mmt::cli::AddMeshCommand(app);
  mmt::cli::AddRenderCommand(app);
  mmt::cli::AddTransferCommand(app);
  mmt::cli::AddMotionCommands(app);
  mmt::cli::AddRigCommands(app);
  mmt::cli::AddBenchCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // A usage error, like bad input, is one line; exit status 2 (1 is for bad input files).
    std::fprintf(stderr, "mmt: error: %s (mmt --help, mmt SUBCOMMAND --help)\n", e.what());
    return 2;
  } catch (const mmt::Error& e) {
    std::fprintf(stderr, "mmt: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmt: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}

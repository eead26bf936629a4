// mmt: one executable, one subcommand per pipeline stage (`mmt --help`).

#include <malloc.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "commands.h"
#include "mmt/align/library_logs.h"
#include "mmt/capture/library_logs.h"
#include "mmt/core/error.h"
#include "mmt/core/resume.h"
#include "mmt/core/text.h"
#include "mmt/core/version.h"
#include "mmt/dist/cluster.h"
#include "mmt/synth/scene.h"
#include "mmt/viz/display.h"

namespace mmt::cli {
void Wrote(const std::string& path) { std::printf("wrote %s\n", path.c_str()); }

namespace {

// The words of the command line that name subcommands, followed down from `app`: when one is not a
// subcommand where one is required ("mmt frobnicate", "mmt model bild"), the line that says so and
// lists what there is; empty otherwise.
std::string UnknownSubcommand(CLI::App& app, int argc, char** argv) {
  CLI::App* at = &app;
  std::string path = "mmt";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return "";
    CLI::App* sub = nullptr;
    for (CLI::App* s : at->get_subcommands({}))
      if (s->check_name(word)) sub = s;
    if (sub) {
      at = sub;
      path += " " + word;
      continue;
    }
    if (at->get_require_subcommand_min() == 0) return "";
    std::string known;
    for (const CLI::App* s : at->get_subcommands({})) known += (known.empty() ? "" : ", ") + s->get_name();
    return "'" + Excerpt(word) + "' is not a command of " + path + "; there are: " + known + " (" + path + " --help)";
  }
  return "";
}

// The subcommands the command line names, followed down from `app`: "mmt bench all".
std::string CommandPath(CLI::App& app, int argc, char** argv) {
  CLI::App* at = &app;
  std::string path = "mmt";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    CLI::App* sub = nullptr;
    if (!word.empty() && word[0] != '-') {
      for (CLI::App* s : at->get_subcommands({}))
        if (s->check_name(word)) sub = s;
    }
    if (!sub) {
      if (!word.empty() && word[0] == '-') continue;  // an option of the command above (-v, --verbose)
      break;
    }
    at = sub;
    path += " " + word;
  }
  return path;
}

std::vector<std::string> g_command;  // RecordCommand's arguments

}  // namespace

void RecordCommand(int argc, const char* const* argv) { g_command.assign(argv + 1, argv + argc); }

// Made when first asked for (only the spread commands ask): the files are read for their digests.
const std::string& CommandSettings() {
  static const std::string settings = [] {
    namespace fs = std::filesystem;
    ResumeStamp st;
    std::error_code ec;
    st.Add("version", VersionString());
    st.AddFileTime("binary", fs::read_symlink("/proc/self/exe", ec));
    st.Add("folder", fs::current_path(ec).string());
    for (const std::string& arg : g_command) {
      st.Add("argument", arg);
      // A file named by the argument ("--scene F") or after its '=' ("--scene=F").
      const size_t eq = arg.rfind("--", 0) == 0 ? arg.find('=') : std::string::npos;
      const std::string value = eq == std::string::npos ? arg : arg.substr(eq + 1);
      if (!value.empty() && fs::is_regular_file(value, ec)) st.AddFile("file", value);
    }
    // The built-in synthetic world's scene files, which commands read when no --scene is given.
    std::vector<fs::path> scenes;
    for (const auto& e : fs::directory_iterator(synth::DefaultScenePath().parent_path(), ec))
      if (e.is_regular_file(ec)) scenes.push_back(e.path());
    std::sort(scenes.begin(), scenes.end());
    for (const auto& f : scenes) st.AddFile("scene file", f);
    return st.text();
  }();
  return settings;
}

namespace {

// The commands that spread their work over the ranks of an MPI job (docs/scale.md); every other
// command runs as one process.
bool SpreadsOverRanks(const std::string& path) {
  for (const char* c : {"mmt bench all", "mmt bench hull", "mmt bench model", "mmt bench track", "mmt bench mesh", "mmt bench render", "mmt demo",
                        "mmt render", "mmt transfer"}) {
    if (path == c) return true;
  }
  return false;
}

// An error is one line: what the library said, without line breaks.
std::string OneLine(const char* what) {
  std::string s;
  for (const char* c = what; *c; ++c) s += *c == '\n' || *c == '\r' ? ' ' : *c;
  return s;
}

// The stages make and free buffers of a megabyte or more every frame (images, distance transforms,
// summed-area tables, grids). glibc hands each of those out as freshly mapped pages and unmaps them
// when freed, so every frame pays a page fault per 4 kB touched, which the kernel also zeroes: a
// third of tracking's time on these machines (docs/performance.md). Up to 32 MB (glibc's most) they
// now come from the heap and are reused, and freed memory is kept until 1 GB of it lies at the
// heap's top. glibc's own environment variables still decide when set.
void KeepLargeBuffersInTheHeap() {
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") == nullptr) mallopt(M_MMAP_THRESHOLD, 32 << 20);
  if (std::getenv("MALLOC_TRIM_THRESHOLD_") == nullptr) mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace
}  // namespace mmt::cli

int main(int argc, char** argv) {
  mmt::cli::KeepLargeBuffersInTheHeap();
  // A rank of an MPI job when a launcher started this process (docs/scale.md), else a world of one.
  const mmt::dist::World& world = mmt::dist::Init(&argc, &argv);
  struct EndMpi {
    ~EndMpi() { mmt::dist::Finalize(); }
  } end_mpi;
  mmt::cli::RecordCommand(argc, argv);
  CLI::App app{
      "mmt: markerless human motion transfer (after Cheung, Baker, Hodgins and Kanade).\n"
      "Kinematic models from silhouettes, markerless motion capture and image-based rendering\n"
      "of one person performing another's motion. See README.md and docs/."};
  app.set_version_flag("--version", "mmt " + mmt::VersionString());
  app.require_subcommand(1);
  app.fallthrough();  // --verbose after the subcommand too
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "show the libraries' own log lines on stderr (OpenCV, PCL, VTK), which are hidden by default");
  // The libraries' logging is set before any subcommand runs (their callbacks come after this one).
  auto set_logs = [&verbose] {
    mmt::capture::ShowOpenCvLogs(verbose);
    mmt::align::ShowPclLogs(verbose);
    mmt::viz::ShowVtkLogs(verbose);
  };
  set_logs();
  app.parse_complete_callback(set_logs);
  mmt::cli::AddDemoCommand(app);
  mmt::cli::AddSynthCommand(app);
  mmt::cli::AddViewCommand(app);
  mmt::cli::AddHullCommand(app);
  mmt::cli::AddModelCommands(app);
  mmt::cli::AddImportCommands(app);
  mmt::cli::AddSegmentCommand(app);
  mmt::cli::AddTrackCommand(app);
  mmt::cli::AddMeshCommand(app);
  mmt::cli::AddRenderCommand(app);
  mmt::cli::AddTransferCommand(app);
  mmt::cli::AddMotionCommands(app);
  mmt::cli::AddRigCommands(app);
  mmt::cli::AddCalibrateCommands(app);
  mmt::cli::AddBenchCommands(app);
  // Exit status: 0 done, 1 bad input or an output that cannot be written, 2 a usage error, 3 a
  // fault of mmt's own.
  // What a command printed before it failed goes out before its error line.
  // With other ranks in the job, one rank's error ends them all (they would wait for it forever).
  auto error_line = [&world](const char* kind, const std::string& text) {
    std::fflush(stdout);
    const std::string rank = world.size > 1 ? "rank " + std::to_string(world.rank) + ": " : "";
    std::fprintf(stderr, "mmt: %s%s: %s\n", rank.c_str(), kind, text.c_str());
  };
  auto fail = [&world](int code) {
    if (world.size > 1) mmt::dist::AbortJob("mmt: the job stops (every rank)", code);
    return code;
  };
  if (world.size > 1) {
    const std::string path = mmt::cli::CommandPath(app, argc, argv);
    bool help = false;
    for (int i = 1; i < argc; ++i) help = help || std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h";
    if (path != "mmt" && !help && !mmt::cli::SpreadsOverRanks(path)) {
      if (world.rank == 0) {
        error_line("error", path + " runs as one process, not as " + std::to_string(world.size) +
                                " ranks under MPI: run it without mpirun, or give mpirun -np 1 (docs/scale.md lists the commands that spread)");
      }
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    const std::string unknown = mmt::cli::UnknownSubcommand(app, argc, argv);
    error_line("error", unknown.empty() ? std::string(e.what()) + " (mmt --help, mmt SUBCOMMAND --help)" : unknown);
    return fail(2);
  } catch (const mmt::Error& e) {
    error_line("error", mmt::cli::OneLine(e.what()));
    return fail(1);
  } catch (const std::filesystem::filesystem_error& e) {
    // A folder that cannot be made or a file that cannot be moved (a read-only or full disk): the
    // user's to fix, like bad input.
    std::string where = e.path1().string();
    if (!e.path2().empty()) where += " -> " + e.path2().string();
    error_line("error", where + ": " + e.code().message());
    return fail(1);
  } catch (const std::bad_alloc&) {
    error_line("error", "out of memory (a smaller size, resolution or frame count?)");
    return fail(1);
  } catch (const std::exception& e) {
    error_line("internal error", mmt::cli::OneLine(e.what()));
    return fail(3);
  }
  return 0;
}

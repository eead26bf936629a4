// 5. Every number a user types on the command line has a bound (issue 22; the other points are in
// new_user_test.cc). It runs mmt once per option, about 120 times: in the Release phase with the
// other long command-line runs (label e2e), where each start takes 0.3 s instead of ASan's 1 s.
// The validator itself runs instrumented in the sanitizer phase (NewUser.SilentSuccessesAreErrors,
// NewUser.BadOptionsLeaveNoOutputBehind, NewUser.MessagesSayWhatToDo).

#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../support/error_line.h"
#include "../support/mmt_command.h"

namespace mmt {
namespace {

using testing::CommandResult;
using testing::ExpectOneErrorLine;
using testing::Mmt;

// The commands of `mmt` down to the leaves ("model build", "bench hull", ...), from --help.
std::vector<std::string> Subcommands(const std::string& path) {
  const std::string help = Mmt(path + " --help").out;
  const size_t at = help.find("Subcommands:");
  if (at == std::string::npos) return {path};
  std::vector<std::string> out;
  std::istringstream in(help.substr(at));
  std::string line;
  std::getline(in, line);
  const std::regex entry(R"(^  ([a-z][a-z_-]*)\s)");
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_search(line, m, entry)) continue;
    for (const std::string& leaf : Subcommands((path.empty() ? "" : path + " ") + m[1].str())) out.push_back(leaf);
  }
  return out;
}

// 5. Every number a user types has a bound: far outside it, or not a number, the command refuses
// in one line naming the option (exit status 2) before doing anything.
TEST(NewUser, EveryNumberTypedIsBounded) {
  const std::regex numeric(R"(^\s+(?:-\w,)?(--[a-z][a-z-]*) (INT|FLOAT|UINT)\b)");
  int options = 0;
  std::set<std::string> commands;
  for (const std::string& command : Subcommands("")) {
    std::istringstream in(Mmt(command + " --help").out);
    std::string line;
    while (std::getline(in, line)) {
      std::smatch m;
      if (!std::regex_search(line, m, numeric)) continue;
      const std::string opt = m[1].str(), type = m[2].str();
      // Above every bound (the validator is one function; what is checked here is that every
      // option has one). Below the bounds, and not-a-number, are checked on the options below.
      const std::string args = command + " " + opt + " " + (type == "FLOAT" ? "1e300" : "1000000000") + (opt == "--look-at" ? " 0 0" : "");
      ExpectOneErrorLine(Mmt(args), 2, {opt, "outside"}, "mmt " + args);
      ++options;
      commands.insert(command);
    }
  }
  EXPECT_GE(options, 90) << "numeric options found in the help texts";
  EXPECT_GE(commands.size(), 20u);
  // The two named in the report, and lengths with units.
  ExpectOneErrorLine(Mmt("rig generate --cameras 100000000 --out x.yaml"), 2, {"--cameras", "100000000", "outside"}, "rig generate");
  ExpectOneErrorLine(Mmt("rig generate --cameras -3 --out x.yaml"), 2, {"--cameras", "-3", "outside"}, "rig generate --cameras -3");
  ExpectOneErrorLine(Mmt("rig generate --radius nan --out x.yaml"), 2, {"--radius", "not a finite number"}, "rig generate --radius nan");
  ExpectOneErrorLine(Mmt("track --capture c --sequence s --truth model --image-scale inf"), 2, {"--image-scale", "not a finite number"},
                     "--image-scale inf");
  ExpectOneErrorLine(Mmt("view . --size 100000"), 2, {"--size", "outside"}, "view --size");
  ExpectOneErrorLine(Mmt("hull --capture c --sequence s --out h.ply --voxel 0.001mm"), 2, {"--voxel", "outside"}, "hull --voxel");
  ExpectOneErrorLine(Mmt("model turntable --capture c --out m --refined-voxel 20m"), 2, {"--refined-voxel", "outside"}, "--refined-voxel");
  std::printf("%d numeric options of %zu commands refuse absurd values\n", options, commands.size());
}

}  // namespace
}  // namespace mmt

// Bad input anywhere on the command line: every subcommand against missing, empty, truncated and
// contradictory inputs gets one line, "mmt: error: ", naming the file (and the field where there is
// one), exit status 1, and leaves no output behind.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "../support/mmt_command.h"
#include "../support/paths.h"
#include "../support/small_capture.h"
#include "../support/temp_dir.h"
#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/text.h"

namespace mmt {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::Mmt;

// The first half of a file's text (a truncated copy).
std::string FirstHalf(const fs::path& p) {
  const std::string text = ReadTextFile(p);
  return text.substr(0, text.size() / 2);
}

// A capture folder beside `cap` whose rig is `rig_text` and whose images are cap's (linked).
fs::path CaptureWithRig(const fs::path& dir, const fs::path& cap, const std::string& name, const std::string& rig_text, bool with_info = true) {
  const fs::path c = dir / name / "subject1";
  fs::create_directories(c);
  WriteFileAtomic(c / "rig.yaml", rig_text);
  if (with_info) fs::copy_file(cap / "capture.json", c / "capture.json");
  fs::create_directory_symlink(cap / "sequences", c / "sequences");
  return c;
}

// The rig file's text without its last camera.
std::string RigWithoutLastCamera(const fs::path& rig, const fs::path& scratch) {
  capture::Rig r = capture::ReadRig(rig);
  r.cameras.pop_back();
  capture::WriteRig(r, scratch);
  return ReadTextFile(scratch);
}

struct Case {
  std::string args;  // after "mmt "
  std::vector<std::string> expected;  // each must be in the error line (the file, the field, what is wrong)
  std::vector<fs::path> not_written;  // outputs that must not exist afterwards
};

TEST(Robustness, BadInputAcrossTheCommandLine) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  const fs::path& d = tmp.path();
  const std::string D = d.string() + "/", C = cap.string();
  const std::string motion = (cap / "truth" / "throw" / "motion.bvh").string();

  WriteFileAtomic(d / "empty.yaml", "");
  WriteFileAtomic(d / "empty.bvh", "");
  WriteFileAtomic(d / "trunc.bvh", FirstHalf(motion));
  WriteFileAtomic(d / "trunc_scene.yaml", FirstHalf(fs::path(::mmt::testing::SourceDir()) / "datasets_synthetic/scenes/quick.yaml"));
  WriteFileAtomic(d / "trunc_rig.yaml", FirstHalf(cap / "rig.yaml"));
  // A well-formed BVH whose skeleton is not a human's: nothing maps onto the body model.
  WriteFileAtomic(
      d / "unmapped.bvh",
      "HIERARCHY\nROOT Base\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT Arm\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 10 0\n    }\n  }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.033333\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 10 0 0\n");
  // An AMC without its ASF skeleton.
  WriteFileAtomic(d / "lonely" / "01_01.amc", ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\n");
  // Captures contradicting themselves: a rig with one camera fewer than the sequences' camera
  // folders (capture.json agreeing with the rig, and without capture.json); an empty and a
  // truncated rig.
  const std::string rig3 = RigWithoutLastCamera(cap / "rig.yaml", d / "rig3.yaml");
  const fs::path fewer = CaptureWithRig(d, cap, "fewer", rig3);
  WriteFileAtomic(fewer / "capture.json", std::string("{\"subject\": \"subject1\", \"fps\": 30, \"cameras\": 3, \"sequences\": ") +
                                              "[{\"name\": \"turntable\", \"frames\": 6}, {\"name\": \"throw\", \"frames\": 20}]}\n");
  const fs::path fewer_noinfo = CaptureWithRig(d, cap, "fewer_noinfo", rig3, false);
  const fs::path disagree = CaptureWithRig(d, cap, "disagree", rig3);  // capture.json says 4 cameras, the rig 3
  const fs::path empty_rig = CaptureWithRig(d, cap, "empty_rig", "");
  const fs::path trunc_rig = CaptureWithRig(d, cap, "trunc_rig", FirstHalf(cap / "rig.yaml"));
  // Model folders: the subject's own (a control that must work), one of another subject, an empty
  // and a truncated model.yaml, a truncated parts.ply.
  const std::string model_yaml = ReadTextFile(cap / "truth" / "model.yaml");
  ASSERT_NE(model_yaml.find("name: subject1"), std::string::npos) << "the true model names its subject";
  auto model_folder = [&](const std::string& name, const std::string& yaml, const std::string& ply) {
    const fs::path m = d / name;
    fs::create_directories(m);
    WriteFileAtomic(m / "model.yaml", yaml);
    WriteFileAtomic(m / "parts.ply", ply);
    WriteFileAtomic(m / "mesh.ply", ply);
    return m;
  };
  const std::string ply = ReadTextFile(cap / "truth" / "subject.ply");
  std::string other_yaml = model_yaml;
  other_yaml.replace(other_yaml.find("name: subject1"), 14, "name: subject2");
  const fs::path own = model_folder("own", model_yaml, ply);
  const fs::path other = model_folder("other", other_yaml, ply);
  const fs::path empty_model = model_folder("empty_model", "", ply);
  const fs::path trunc_model = model_folder("trunc_model", model_yaml.substr(0, model_yaml.size() / 2), ply);
  const fs::path trunc_parts = model_folder("trunc_parts", model_yaml, ply.substr(0, ply.size() / 2));
  fs::create_directories(d / "not_middlebury");

  // The control: the subject's own model folder tracks (so the other subject's fails for its name only).
  const CommandResult ok =
      Mmt("track --capture " + C + " --sequence throw --model " + own.string() + " --initial truth --count 2 --threads 1 --out " + D + "ok.bvh");
  ASSERT_EQ(ok.code, 0) << ok.out;

  const std::string track = "track --sequence throw --initial truth --count 2 --threads 1 --out " + D + "t.bvh ";
  const std::string render = "render --frames 2 --source-frames 2 --out " + D + "r ";
  const std::string transfer = "transfer --camera rig:0 --frames 2 --source-frames 2 --out " + D + "x ";
  const std::vector<fs::path> none;
  const std::vector<Case> cases = {
      // demo and synth: scene files missing, empty, truncated.
      {"demo --quick --no-render --scene " + D + "missing.yaml --out " + D + "demo", {"missing.yaml"}, {d / "demo"}},
      {"demo --quick --no-render --scene " + D + "empty.yaml --out " + D + "demo", {"empty.yaml"}, {d / "demo"}},
      {"synth --scene " + D + "missing.yaml --out " + D + "s", {"missing.yaml", "cannot open"}, {d / "s"}},
      {"synth --scene " + D + "empty.yaml --out " + D + "s", {"empty.yaml"}, {d / "s"}},
      {"synth --scene " + D + "trunc_scene.yaml --out " + D + "s", {"trunc_scene.yaml"}, {d / "s"}},
      // view: nothing there to show.
      {"view " + D + "nothing_here --snapshot " + D + "v.png", {"nothing_here"}, {d / "v.png"}},
      {"view " + D + "empty.bvh --snapshot " + D + "v.png", {"empty.bvh"}, {d / "v.png"}},
      // hull: the capture folder missing, its rig empty, truncated, or contradicting the images.
      {"hull --capture " + D + "missing_capture --sequence throw --out " + D + "h.ply", {"missing_capture", "no such capture folder"}, {d / "h.ply"}},
      {"hull --capture " + empty_rig.string() + " --sequence throw --out " + D + "h.ply", {"empty_rig/subject1/rig.yaml"}, {d / "h.ply"}},
      {"hull --capture " + trunc_rig.string() + " --sequence throw --out " + D + "h.ply", {"trunc_rig/subject1/rig.yaml"}, {d / "h.ply"}},
      {"hull --capture " + fewer.string() + " --sequence throw --out " + D + "h.ply", {"cam03", "3 cameras"}, {d / "h.ply"}},
      {"hull --capture " + fewer_noinfo.string() + " --sequence throw --out " + D + "h.ply", {"cam03", "3 cameras"}, {d / "h.ply"}},
      {"hull --capture " + disagree.string() + " --sequence throw --out " + D + "h.ply",
       {"disagree/subject1/capture.json", "cameras"},
       {d / "h.ply"}},
      {"hull --capture " + C + " --sequence nosuch --out " + D + "h.ply", {"sequence", "no sequence 'nosuch'"}, {d / "h.ply"}},
      {"hull --capture " + C + " --sequence throw --frame 99 --out " + D + "h.ply", {"frame 99"}, {d / "h.ply"}},
      // model: capture and model folders missing, contradicting, of another subject.
      {"model turntable --capture " + fewer.string() + " --out " + D + "m", {"cam03"}, {d / "m"}},
      {"model build --capture " + D + "missing_capture --out " + D + "m", {"missing_capture"}, {d / "m"}},
      {"model evaluate --capture " + C + " --model " + other.string(), {"other/model.yaml", "name", "subject2", "subject1"}, none},
      {"model evaluate --capture " + C + " --model " + D + "missing_model", {"missing_model/model.yaml"}, none},
      {"model evaluate --capture " + C + " --model " + trunc_parts.string(), {"trunc_parts/parts.ply"}, none},
      {"model joint --capture " + C + " --model " + own.string() + " --joint elbow_l", {"own/turntable/refined_hull.ply"}, none},
      {"model joint --capture " + C + " --model " + own.string() + " --joint nose", {"--joint", "nose"}, none},
      // import: no data set there.
      {"import middlebury --dir " + D + "missing_dir --out " + D + "i", {"missing_dir"}, {d / "i"}},
      {"import middlebury --dir " + D + "not_middlebury --out " + D + "i", {"not_middlebury"}, {d / "i"}},
      // track: models of another subject, empty, truncated; captures contradicting themselves.
      {track + "--capture " + C + " --model " + other.string(), {"other/model.yaml", "name", "subject2"}, {d / "t.bvh"}},
      {track + "--capture " + C + " --model " + empty_model.string(), {"empty_model/model.yaml"}, {d / "t.bvh"}},
      {track + "--capture " + C + " --model " + trunc_model.string(), {"trunc_model/model.yaml"}, {d / "t.bvh"}},
      {track + "--capture " + C + " --model " + trunc_parts.string(), {"trunc_parts/parts.ply"}, {d / "t.bvh"}},
      {track + "--capture " + fewer.string() + " --truth model", {"cam03", "3 cameras"}, {d / "t.bvh"}},
      {track + "--capture " + C + " --truth model --first 50", {"frame"}, {d / "t.bvh"}},
      // mesh: the model folder missing or truncated.
      {"mesh --model " + D + "missing_model --out " + D + "mesh.ply", {"missing_model/model.yaml"}, {d / "mesh.ply"}},
      {"mesh --model " + trunc_parts.string() + " --out " + D + "mesh.ply", {"trunc_parts/parts.ply"}, {d / "mesh.ply"}},
      // render: motions truncated, empty, not mapping; a model of another subject; a missing camera
      // file; a source contradicting itself.
      {render + "--camera rig:0 --truth --source " + C + "/turntable --motion " + D + "trunc.bvh", {"trunc.bvh:"}, {d / "r"}},
      {render + "--camera rig:0 --truth --source " + C + "/turntable --motion " + D + "empty.bvh", {"empty.bvh"}, {d / "r"}},
      {render + "--camera orbit --truth --source " + C + "/turntable --motion " + D + "unmapped.bvh",
       {"unmapped.bvh", "skeleton", "does not map"},
       {d / "r"}},
      {render + "--camera rig:0 --model " + other.string() + " --source " + C + "/turntable --motion " + motion,
       {"other/model.yaml", "name", "subject2"},
       {d / "r"}},
      {render + "--truth --source " + C + "/turntable --motion " + motion + " --camera " + D + "missing_camera.yaml",
       {"missing_camera.yaml"},
       {d / "r"}},
      {render + "--truth --source " + C + "/turntable --motion " + motion + " --camera " + D + "trunc_rig.yaml", {"trunc_rig.yaml"}, {d / "r"}},
      {render + "--camera rig:0 --truth --source " + fewer.string() + "/turntable --motion " + motion, {"cam03"}, {d / "r"}},
      {render + "--camera rig:0 --truth --source " + C + "/nosuch --motion " + motion, {"no sequence 'nosuch'"}, {d / "r"}},
      // transfer: the same inputs through the whole transfer.
      {transfer + "--model " + other.string() + " --source " + C + "/turntable --motion " + motion,
       {"other/model.yaml", "name", "subject2"},
       {d / "x"}},
      {transfer + "--truth --source " + C + "/turntable --motion " + D + "unmapped.bvh", {"unmapped.bvh", "skeleton"}, {d / "x"}},
      {transfer + "--truth --source " + C + "/turntable --motion " + D + "empty.bvh", {"empty.bvh"}, {d / "x"}},
      // motion and rig files.
      {"motion info " + D + "empty.bvh", {"empty.bvh"}, none},
      {"motion info " + D + "lonely/01_01.amc", {"01_01.amc", "ASF"}, none},
      {"motion convert " + D + "unmapped.bvh " + D + "o.bvh --to-model", {"unmapped.bvh", "skeleton"}, {d / "o.bvh"}},
      {"motion convert " + D + "trunc.bvh " + D + "o.bvh", {"trunc.bvh:"}, {d / "o.bvh"}},
      {"rig info " + D + "empty.yaml", {"empty.yaml"}, none},
      {"rig info " + D + "trunc_rig.yaml", {"trunc_rig.yaml"}, none},
      {"rig info " + D + "missing.yaml", {"missing.yaml"}, none},
      // bench: every stage's scene missing, empty or truncated; a motion file truncated.
      {"bench motion --file " + D + "trunc.bvh --json " + D + "b.json", {"trunc.bvh:"}, {d / "b.json"}},
      {"bench synth --scene " + D + "missing.yaml --json " + D + "b.json", {"missing.yaml"}, {d / "b.json"}},
      {"bench hull --scene " + D + "empty.yaml --json " + D + "b.json", {"empty.yaml"}, {d / "b.json"}},
      {"bench align --scene " + D + "trunc_scene.yaml --table '' --json " + D + "b.json", {"trunc_scene.yaml"}, {d / "b.json"}},
      {"bench model --scene " + D + "missing.yaml --json " + D + "b.json", {"missing.yaml"}, {d / "b.json"}},
      {"bench track --scene " + D + "missing.yaml --json " + D + "b.json", {"missing.yaml"}, {d / "b.json"}},
      {"bench mesh --scene " + D + "empty.yaml --json " + D + "b.json", {"empty.yaml"}, {d / "b.json"}},
      {"bench render --scene " + D + "trunc_scene.yaml --json " + D + "b.json", {"trunc_scene.yaml"}, {d / "b.json"}},
      {"bench all --stages motion,nosuch --out-dir " + D + "ba", {"--stages", "nosuch"}, {d / "ba"}},
  };
  int passed = 0;
  for (const Case& c : cases) {
    const CommandResult r = Mmt(c.args);
    bool good = r.code == 1 && r.out.rfind("mmt: error: ", 0) == 0 && std::count(r.out.begin(), r.out.end(), '\n') == 1;
    EXPECT_EQ(r.code, 1) << "mmt " << c.args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind("mmt: error: ", 0), 0u) << "mmt " << c.args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one line: mmt " << c.args << "\n" << r.out;
    for (const std::string& e : c.expected) {
      const bool found = r.out.find(e) != std::string::npos;
      EXPECT_TRUE(found) << "'" << e << "' in: " << r.out << "(mmt " << c.args << ")";
      good = good && found;
    }
    for (const fs::path& p : c.not_written) {
      EXPECT_FALSE(fs::exists(p)) << p << " after: mmt " << c.args;
      good = good && !fs::exists(p);
      std::error_code ec;
      fs::remove_all(p, ec);  // the next case starts clean either way
    }
    passed += good;
  }
  // Usage errors are one line too, with exit status 2.
  for (const std::string args : {"frobnicate", "hull --sequence throw",
                                 "render --camera rig:0 --camera orbit --truth --source x/y --motion m.bvh --out o", "track --first x"}) {
    const CommandResult r = Mmt(args);
    EXPECT_EQ(r.code, 2) << "mmt " << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind("mmt: error: ", 0), 0u) << "mmt " << args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one line: mmt " << args << "\n" << r.out;
  }
  std::printf("bad input: %d of %zu cases one clear line, exit 1, nothing written\n", passed, cases.size());
}

}  // namespace
}  // namespace mmt

// What a new user ran into (issue 22), one test per fault class: a full or read-only disk, skeletons
// nested deeper than a stack, sizes nobody meant, silhouettes that say nothing, options that were
// silently dropped, outputs left behind by bad input, messages a user cannot act on and library
// noise. Each injects the fault and asserts the one clear error line, or the intact output.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "../support/error_line.h"
#include "../support/mmt_command.h"
#include "../support/paths.h"
#include "../support/small_capture.h"
#include "../support/small_disk.h"
#include "../support/temp_dir.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/capture/png.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/resume.h"
#include "mmt/core/text.h"

namespace mmt {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::ExpectOneErrorLine;
using testing::Mmt;
using testing::SmallDisk;

// A run that failed part of the way: its last line is "mmt: error: ..." holding every one of
// `expected`, exit status 1 (what it reported before failing may come first).
void ExpectErrorLast(const CommandResult& r, const std::vector<std::string>& expected, const std::string& what) {
  EXPECT_EQ(r.code, 1) << what << "\n" << r.out;
  std::string last = r.out.substr(0, r.out.size() - (r.out.empty() || r.out.back() != '\n' ? 0 : 1));
  last = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
  EXPECT_EQ(last.rfind("mmt: error: ", 0), 0u) << what << "\n" << r.out;
  for (const std::string& e : expected) EXPECT_NE(last.find(e), std::string::npos) << "'" << e << "' in: " << last << "(" << what << ")";
}

// Files under `dir` that a reader must not trust: temporaries left behind, PNGs cut short or empty.
std::vector<std::string> IncompleteFiles(const fs::path& dir, int width, int height) {
  std::vector<std::string> bad;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    const fs::path& p = it->path();
    const std::string name = p.filename().string();
    if (IsTemporaryName(name))
      bad.push_back(p.string() + " (a temporary)");
    else if (fs::file_size(p) == 0 && name.rfind(".", 0) != 0)
      bad.push_back(p.string() + " (empty)");  // a lock file is empty
    else if (p.extension() == ".png" && !capture::PngIsComplete(p, width, height))
      bad.push_back(p.string() + " (not a whole PNG)");
  }
  return bad;
}

#define MMT_NEEDS_DISK(disk) \
  if (!(disk).mounted()) GTEST_SKIP() << (disk).why_not()

// A scene small enough to synthesise in a second, large enough to fill a small disk.
fs::path SmallScene(const fs::path& dir) {
  const fs::path scene = dir / "small.yaml";
  WriteFileAtomic(scene,
                  "name: small\nseed: 7\nfps: 30\n"
                  "rig: {cameras: 4, radius_m: 3.5, height_m: 1.3, look_at: [0.0, 0.0, 0.95], focal_px: 150, width: 160, height: 120}\n"
                  "subjects:\n  - {name: subject1, base: subject1, cell_m: 0.015, target_edge_m: 0.025}\n"
                  "sequences:\n  - {name: turntable, type: turntable, frames: 6}\n  - {name: throw, type: throw, frames: 6}\n");
  return scene;
}

// 1. A hull written to a full disk is an error, and no partial PLY is left under its name.
TEST(NewUser, HullOnAFullDiskFailsAndLeavesNothing) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  SmallDisk disk(tmp / "disk", 256 * 1024);  // the PLY takes 1.2 MB
  MMT_NEEDS_DISK(disk);
  const CommandResult r = Mmt("hull --capture " + cap.string() + " --sequence throw --out " + (disk / "h.ply").string());
  ExpectOneErrorLine(r, 1, {"h.ply", "No space left on device"}, "hull on a full disk");
  EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(disk / "h.ply"));
  EXPECT_TRUE(IncompleteFiles(disk.path(), 160, 120).empty());
  // With room, the same command writes the whole file.
  ASSERT_TRUE(disk.Resize(16 << 20));
  const CommandResult ok = Mmt("hull --capture " + cap.string() + " --sequence throw --out " + (disk / "h.ply").string());
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_GT(fs::file_size(disk / "h.ply"), 1000000u);
}

// 2. Synthesis on a full disk fails naming the file; nothing cut short is left; after room is
// made, the rerun completes, and a resumed run re-makes files it finds damaged instead of keeping
// them by name.
TEST(NewUser, SynthOnAFullDiskThenResumesWithWholeFiles) {
  testing::TempDir tmp;
  const fs::path scene = SmallScene(tmp.path());
  SmallDisk disk(tmp / "disk", 1 << 20);  // the capture takes about 3 MB
  MMT_NEEDS_DISK(disk);
  const std::string synth = "synth --threads 2 --scene " + scene.string() + " --out " + (disk / "s").string();
  const CommandResult full = Mmt(synth);
  ExpectErrorLast(full, {"No space left on device"}, "synth on a full disk");
  for (const std::string& f : IncompleteFiles(disk.path(), 160, 120)) ADD_FAILURE() << "left incomplete: " << f;

  ASSERT_TRUE(disk.Resize(64 << 20));
  const CommandResult ok = Mmt(synth);
  ASSERT_EQ(ok.code, 0) << ok.out;
  for (const std::string& f : IncompleteFiles(disk.path(), 160, 120)) ADD_FAILURE() << "incomplete after the rerun: " << f;
  const fs::path cap = disk / "s" / "subject1";
  EXPECT_EQ(Mmt("hull --capture " + cap.string() + " --sequence throw --out " + (tmp / "h.ply").string()).code, 0);

  // Files damaged under their final names (a copy cut short, another tool's failed write): the
  // resumed run finds them and renders those views again.
  const fs::path mask = capture::MaskPath(cap, "throw", "cam01", 2), color = capture::ColorPath(cap, "turntable", "cam03", 4);
  WriteFileAtomic(mask, "");
  const std::string bytes = ReadTextFile(color);
  WriteFileAtomic(color, bytes.substr(0, bytes.size() / 2));
  const CommandResult again = Mmt(synth);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("8 views rendered"), std::string::npos) << "the two damaged frames' 4 views each:\n" << again.out;
  EXPECT_TRUE(capture::PngIsComplete(mask, 160, 120));
  EXPECT_TRUE(capture::PngIsComplete(color, 160, 120));
  EXPECT_EQ(capture::ReadMaskImage(mask).width, 160);
}

// 3. Rendering on a full disk: no PNG cut short in frames/, parts/, holes/, provenance/ or truth/,
// and the rerun with room completes every frame; a damaged frame of a finished render is rendered
// again, not kept.
TEST(NewUser, RenderOnAFullDiskLeavesNoIncompleteFrame) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  SmallDisk disk(tmp / "disk", 64 * 1024);  // 6 frames take about 180 KB
  MMT_NEEDS_DISK(disk);
  const std::string render = "render --truth --source " + cap.string() + "/turntable --motion " + (cap / "truth/throw/motion.bvh").string() +
                             " --camera rig:0 --frames 6 --source-frames 3 --out " + (disk / "r").string();
  const CommandResult full = Mmt(render);
  ExpectErrorLast(full, {"No space left on device"}, "render on a full disk");
  for (const std::string& f : IncompleteFiles(disk.path(), 160, 120)) ADD_FAILURE() << "left incomplete: " << f;

  ASSERT_TRUE(disk.Resize(16 << 20));
  const CommandResult ok = Mmt(render);
  ASSERT_EQ(ok.code, 0) << ok.out;
  for (const std::string& f : IncompleteFiles(disk.path(), 160, 120)) ADD_FAILURE() << "incomplete after the rerun: " << f;
  for (const char* sub : {"frames", "holes", "provenance", "parts", "truth"})
    for (int i = 0; i < 6; ++i) EXPECT_TRUE(capture::PngIsComplete(disk / "r" / sub / (capture::FrameName(i) + ".png"), 160, 120)) << sub << " " << i;

  WriteFileAtomic(disk / "r" / "parts" / "000003.png", "");
  const CommandResult again = Mmt(render);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("5 of 6 frames complete"), std::string::npos) << again.out;
  EXPECT_TRUE(capture::PngIsComplete(disk / "r" / "parts" / "000003.png", 160, 120));
}

// A BVH whose joints nest `depth` deep, with one frame.
std::string DeepBvh(int depth) {
  std::string s = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n";
  for (int i = 1; i < depth; ++i) s += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
  s += "End Site\n{\nOFFSET 0 1 0\n}\n";
  for (int i = 0; i < depth; ++i) s += "}\n";
  return s + "MOTION\nFrames: 1\nFrame Time: 0.033333\n0 0 0\n";
}

// 4. Skeletons nested far deeper than any body's are refused in one line, by every command that
// reads a motion, instead of overflowing the stack.
TEST(NewUser, DeepSkeletonsAreRefusedInOneLine) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp / "deep.bvh", DeepBvh(12000));
  EXPECT_GT(fs::file_size(tmp / "deep.bvh"), 300000u);
  std::string asf =
      ":version 1.10\n:units\n  mass 1.0\n  length 0.45\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n"
      "  position 0 0 0\n  orientation 0 0 0\n:bonedata\n";
  const int bones = 50000;
  for (int i = 0; i < bones; ++i) {
    asf += "  begin\n    id " + std::to_string(i + 1) + "\n    name b" + std::to_string(i) +
           "\n    direction 0 1 0\n    length 1\n    axis 0 0 0 XYZ\n  end\n";
  }
  asf += ":hierarchy\n  begin\n    root b0\n";
  for (int i = 0; i + 1 < bones; ++i) asf += "    b" + std::to_string(i) + " b" + std::to_string(i + 1) + "\n";
  asf += "  end\n";
  WriteFileAtomic(tmp / "deep.asf", asf);
  WriteFileAtomic(tmp / "deep.amc", ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\n");
  const std::string bvh = (tmp / "deep.bvh").string();
  const std::string cap = testing::SmallCapture().string();
  for (const std::string& args : {"motion info " + bvh, "motion convert " + bvh + " " + (tmp / "o.bvh").string(),
                                  "motion convert " + bvh + " " + (tmp / "o.bvh").string() + " --to-model", "bench motion --file " + bvh,
                                  "render --truth --source " + cap + "/turntable --motion " + bvh + " --out " + (tmp / "r").string(),
                                  "transfer --truth --source " + cap + "/turntable --motion " + bvh + " --out " + (tmp / "x").string()}) {
    ExpectOneErrorLine(Mmt(args), 1, {"deep.bvh", "nested more than 256"}, args);
  }
  ExpectOneErrorLine(Mmt("motion info " + (tmp / "deep.amc").string() + " --asf " + (tmp / "deep.asf").string()), 1,
                     {"deep.asf", "nested more than 256"}, "a 50,000-deep ASF");
  for (const char* out : {"o.bvh", "r", "x"}) EXPECT_FALSE(fs::exists(tmp / out)) << out;
  // At the limit itself a file still reads.
  WriteFileAtomic(tmp / "limit.bvh", DeepBvh(256));
  const CommandResult limit = Mmt("motion info " + (tmp / "limit.bvh").string());
  EXPECT_EQ(limit.code, 0) << limit.out;
  EXPECT_NE(limit.out.find("joints:     256"), std::string::npos) << limit.out;
}

// 6. A damaged file's error quotes a short excerpt of what it found, not the whole of a 10 MB line.
TEST(NewUser, LongLinesAreQuotedShort) {
  testing::TempDir tmp;
  const std::string junk(10 << 20, 'x');
  WriteFileAtomic(tmp / "line.bvh", junk);
  WriteFileAtomic(tmp / "name.bvh", "HIERARCHY\nROOT " + junk + "\n{\n");
  WriteFileAtomic(tmp / "frame.bvh",
                  "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n" + junk + "\n");
  for (const char* f : {"line.bvh", "name.bvh", "frame.bvh"}) {
    const CommandResult r = Mmt("motion info " + (tmp / f).string());
    ExpectOneErrorLine(r, 1, {f}, f);
    EXPECT_LT(r.out.size(), 400u) << f << ": " << r.out.substr(0, 400);
  }
}

// `from`'s folders made again under `to`, its files linked (a copy to damage one file of).
void LinkCopy(const fs::path& from, const fs::path& to) {
  for (const auto& e : fs::recursive_directory_iterator(from)) {
    const fs::path rel = fs::relative(e.path(), from);
    if (e.is_directory())
      fs::create_directories(to / rel);
    else
      fs::create_symlink(fs::absolute(e.path()), to / rel);
  }
}

// A copy of the small capture whose masks of `sequence`'s frames [0, frames) are all `value` in the
// cameras `which` (colour images and the rest linked).
fs::path CaptureWithMasks(const fs::path& cap, const fs::path& dir, const std::string& sequence, int frames, uint8_t value,
                          const std::vector<int>& which) {
  fs::create_directories(dir);
  LinkCopy(cap, dir);
  const capture::CaptureFolder folder(cap);
  for (int k : which) {
    const std::string cam = folder.rig().cameras[k].name;
    for (int f = 0; f < frames; ++f) {
      const fs::path m = capture::MaskPath(dir, sequence, cam, f);
      fs::remove(m);
      capture::WriteImagePng(Image8(160, 120, 1, value), m);
    }
  }
  return dir;
}

// 7. Silhouettes that say nothing (all background, or all subject) are refused, naming the cameras,
// where the hull would fill its box and tracking would lose every frame by a metre.
TEST(NewUser, MasksWithoutASilhouetteAreRefused) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  const fs::path empty = CaptureWithMasks(cap, tmp / "empty", "throw", 3, 0, {0, 1, 2, 3});
  const fs::path full = CaptureWithMasks(cap, tmp / "full", "throw", 3, 255, {2});
  ExpectOneErrorLine(Mmt("hull --capture " + empty.string() + " --sequence throw --out " + (tmp / "h.ply").string()), 1,
                     {"every camera", "cam00, cam01, cam02 and cam03", "empty", "frame 0 of throw"}, "hull, empty masks");
  ExpectOneErrorLine(Mmt("hull --capture " + full.string() + " --sequence throw --frame 1 --out " + (tmp / "h.ply").string()), 1,
                     {"cam02", "whole image", "frame 1 of throw"}, "hull, a full mask");
  EXPECT_FALSE(fs::exists(tmp / "h.ply"));
  ExpectOneErrorLine(Mmt("track --capture " + empty.string() + " --sequence throw --truth model --initial truth --count 2 --threads 1 --out " +
                         (tmp / "t.bvh").string()),
                     1, {"cam00, cam01, cam02 and cam03", "empty", "frame 0 of throw"}, "track, empty masks");
  EXPECT_FALSE(fs::exists(tmp / "t.bvh"));
}

// 8. Options that named nothing, or meant nothing, are errors instead of runs that quietly drop them.
TEST(NewUser, SilentSuccessesAreErrors) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  const std::string C = cap.string(), D = tmp.path().string() + "/";
  const std::string motion = (cap / "truth/throw/motion.bvh").string();
  const std::string transfer = "transfer --truth --no-charts --frames 2 --source-frames 2 --camera rig:0 --source " + C + "/turntable --motion " +
                               motion + " --out " + D + "x ";
  ExpectOneErrorLine(Mmt(transfer + "--performance " + C + "/nosuch"), 1, {"nosuch", "no sequence"}, "--performance CAPTURE/nosuch");
  ExpectOneErrorLine(Mmt(transfer + "--performance " + C + "/throw --performance-camera 17"), 1, {"--performance-camera", "'17'", "cam00"},
                     "--performance-camera 17");
  EXPECT_FALSE(fs::exists(tmp / "x"));
  ExpectOneErrorLine(Mmt("view " + C + " --frame 999 --snapshot " + D + "v.png"), 1, {"--frame", "999"}, "view --frame 999");
  ExpectOneErrorLine(Mmt("view " + C + " --sequence nosuch --snapshot " + D + "v.png"), 1, {"nosuch", "there are"}, "view --sequence nosuch");
  EXPECT_FALSE(fs::exists(tmp / "v.png"));
  const std::string quick = (fs::path(::mmt::testing::SourceDir()) / "datasets_synthetic/scenes/quick.yaml").string();
  ExpectOneErrorLine(Mmt("synth --scene " + quick + " --subjects nobody --out " + D + "s"), 1, {"nobody", "subject1"}, "synth --subjects nobody");
  ExpectOneErrorLine(Mmt("synth --scene " + quick + " --sequences nosuch --out " + D + "s"), 1, {"nosuch", "turntable"}, "synth --sequences nosuch");
  EXPECT_FALSE(fs::exists(tmp / "s"));
  ExpectOneErrorLine(Mmt("track --capture " + C + " --sequence throw --truth model --count 0 --out " + D + "t.bvh"), 1, {"--count 0"},
                     "track --count 0");
  EXPECT_FALSE(fs::exists(tmp / "t.bvh"));
  ExpectOneErrorLine(Mmt("track --capture " + C + " --sequence throw --truth model --image-scale 0 --out " + D + "t.bvh"), 2, {"--image-scale"},
                     "--image-scale 0");
  for (const char* opt : {"--units-per-metre 100", "--z-up", "--up y", "--map upper_arm_l=LeftArm"}) {
    ExpectOneErrorLine(Mmt("motion convert " + motion + " " + D + "o.bvh " + opt), 2, {"requires --to-model"}, opt);
  }
  EXPECT_FALSE(fs::exists(tmp / "o.bvh"));
}

// 9. Every option is checked before anything is written: a bad one leaves no output behind.
TEST(NewUser, BadOptionsLeaveNoOutputBehind) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  const std::string C = cap.string(), D = tmp.path().string() + "/";
  const std::string motion = (cap / "truth/throw/motion.bvh").string();
  const std::string transfer = "transfer --truth --frames 2 --source-frames 2 --source " + C + "/turntable --motion " + motion + " --out " + D + "x ";
  ExpectOneErrorLine(Mmt(transfer + "--camera rig:42"), 1, {"rig:42", "rig:3"}, "transfer --camera rig:42");
  ExpectOneErrorLine(Mmt(transfer + "--camera rig:0 --n 0"), 2, {"--n"}, "transfer --n 0");
  ExpectOneErrorLine(Mmt(transfer + "--camera rig:0", "env -u DISPLAY"), 1, {"X display"}, "transfer without a display");
  ExpectOneErrorLine(Mmt(transfer + "--camera rig:0", "env DISPLAY=:97"), 1, {"X display :97"}, "transfer with a dead display");
  EXPECT_FALSE(fs::exists(tmp / "x")) << "no BVH, contacts.csv or skate.png of a transfer that could not run";
  const std::string render = "render --truth --frames 2 --source-frames 2 --source " + C + "/turntable --motion " + motion + " --out " + D + "r ";
  ExpectOneErrorLine(Mmt(render + "--n 0"), 2, {"--n"}, "render --n 0");
  ExpectOneErrorLine(Mmt(render + "--camera rig:9"), 1, {"rig:9"}, "render --camera rig:9");
  EXPECT_FALSE(fs::exists(tmp / "r")) << "no resume.txt";
}

// 10. An output folder that cannot be written (read-only) is the user's to fix: exit 1 naming it.
TEST(NewUser, UnwritableOutputIsAnOrdinaryError) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  SmallDisk ro(tmp / "ro", 1 << 20, /*read_only=*/true);
  MMT_NEEDS_DISK(ro);
  const std::string motion = (cap / "truth/throw/motion.bvh").string();
  ExpectOneErrorLine(Mmt("demo --quick --no-render --out " + (ro / "demo").string()), 1, {(ro / "demo").string(), "Read-only file system"}, "demo");
  ExpectOneErrorLine(Mmt("transfer --truth --no-charts --frames 2 --source-frames 2 --camera rig:0 --source " + cap.string() +
                         "/turntable --motion " + motion + " --out " + (ro / "x").string()),
                     1, {(ro / "x").string(), "Read-only file system"}, "transfer");
  ExpectOneErrorLine(Mmt("rig generate --out " + (ro / "rig.yaml").string()), 1, {"rig.yaml", "Read-only file system"}, "rig generate");
}

// 11. Errors in the user's terms, saying what is wrong and what to do.
TEST(NewUser, MessagesSayWhatToDo) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  const std::string C = cap.string(), D = tmp.path().string() + "/";
  const std::string motion = (cap / "truth/throw/motion.bvh").string();
  ExpectOneErrorLine(Mmt("render --truth --source " + C + " --motion " + motion + " --out " + D + "r"), 1,
                     {"a capture folder; give one of its sequences", "turntable, throw"}, "render --source CAPTURE");
  ExpectOneErrorLine(Mmt("motion info " + D), 1, {"a folder, not a motion file"}, "motion info DIR");
  ExpectOneErrorLine(Mmt("view /nonexistent"), 1, {"/nonexistent", "no such file or folder"}, "view /nonexistent");
  fs::create_directories(tmp / "bare");
  ExpectOneErrorLine(Mmt("view " + D + "bare"), 1, {"not a capture, model, mesh, render or run folder"}, "view of a bare folder");
  // A capture.json cut short.
  const fs::path cut = tmp / "cut";
  fs::create_directories(cut);
  LinkCopy(cap, cut);
  fs::remove(cut / "capture.json");
  const std::string json = ReadTextFile(cap / "capture.json");
  WriteFileAtomic(cut / "capture.json", json.substr(0, json.size() / 2));
  ExpectOneErrorLine(Mmt("hull --capture " + cut.string() + " --sequence throw --out " + D + "h.ply"), 1, {"capture.json", "truncated"},
                     "a truncated capture.json");
  ExpectOneErrorLine(Mmt("frobnicate"), 2, {"'frobnicate' is not a command", "demo", "track"}, "mmt frobnicate");
  ExpectOneErrorLine(Mmt("model bild"), 2, {"'bild' is not a command of mmt model", "build"}, "mmt model bild");
  const CommandResult zero = Mmt("motion convert " + motion + " " + D + "o.bvh --to-model --units-per-metre 0");
  ExpectOneErrorLine(zero, 2, {"--units-per-metre", "outside"}, "--units-per-metre 0");
  EXPECT_EQ(zero.out.find("ModelMotionToClip"), std::string::npos) << "no internal function names: " << zero.out;
}

// 12. Only mmt's own line on the terminal: no libpng, VTK or OpenCV lines before it, no OpenCV
// warning in a render; the libraries' lines come back with --verbose.
TEST(NewUser, OnlyMmtsOwnLinesOnTheTerminal) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  const fs::path bad = tmp / "bad";
  fs::create_directories(bad);
  LinkCopy(cap, bad);
  const fs::path mask = capture::MaskPath(bad, "throw", "cam00", 0);
  std::string bytes = ReadTextFile(mask);
  fs::remove(mask);
  for (size_t i = 60; i < bytes.size() && i < 90; ++i) bytes[i] = static_cast<char>(~bytes[i]);  // damaged compressed data
  WriteFileAtomic(mask, bytes);
  ExpectOneErrorLine(Mmt("hull --capture " + bad.string() + " --sequence throw --out " + (tmp / "h.ply").string()), 1, {"000000.png", "libpng"},
                     "a damaged mask");
  ExpectOneErrorLine(Mmt("view " + cap.string() + " --snapshot " + (tmp / "v.png").string(), "env DISPLAY=:97"), 1, {"X display :97"},
                     "view with a dead display");
  const std::string render = "render --truth --frames 2 --source-frames 2 --camera rig:0 --source " + cap.string() + "/turntable --motion " +
                             (cap / "truth/throw/motion.bvh").string() + " --out ";
  const CommandResult r = Mmt(render + (tmp / "r").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("WARN"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\x1b["), std::string::npos) << "no colour codes: " << r.out;
  const CommandResult v = Mmt("--verbose " + render + (tmp / "rv").string());
  EXPECT_EQ(v.code, 0) << v.out;
}

// 14. The hull's PLY holds the fields docs/formats.md names, under the names other tools read
// (MeshLab, CloudCompare, Open3D: nx ny nz, red green blue), and nothing else.
TEST(NewUser, HullPlyHoldsTheDocumentedFields) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  ASSERT_EQ(Mmt("hull --capture " + cap.string() + " --sequence throw --out " + (tmp / "h.ply").string() + " --csp " + (tmp / "c.ply").string()).code,
            0);
  auto header = [](const fs::path& ply) {
    const std::string text = ReadTextFile(ply);
    std::vector<std::string> lines;
    std::istringstream in(text.substr(0, text.find("end_header")));
    for (std::string line; std::getline(in, line);)
      if (line.rfind("element", 0) == 0 || line.rfind("property", 0) == 0) lines.push_back(line);
    return lines;
  };
  const std::vector<std::string> hull = header(tmp / "h.ply"), csp = header(tmp / "c.ply");
  ASSERT_FALSE(hull.empty());
  EXPECT_EQ(hull[0].rfind("element vertex ", 0), 0u);
  EXPECT_EQ(std::vector<std::string>(hull.begin() + 1, hull.end()),
            (std::vector<std::string>{"property float x", "property float y", "property float z", "property float nx", "property float ny",
                                      "property float nz", "property uchar red", "property uchar green", "property uchar blue"}));
  EXPECT_EQ(std::vector<std::string>(csp.begin() + 1, csp.end()),
            (std::vector<std::string>{"property float x", "property float y", "property float z", "property uchar red", "property uchar green",
                                      "property uchar blue"}));
  const std::string formats = ReadTextFile(fs::path(::mmt::testing::SourceDir()) / "docs/formats.md");
  const std::string hull_doc = formats.substr(formats.find("- `hull.ply`"), 600);
  for (const char* name : {"`x y z`", "`nx ny nz`", "`red green blue`"}) EXPECT_NE(hull_doc.find(name), std::string::npos) << name;
  EXPECT_EQ(formats.find("normal_x"), std::string::npos);
}

}  // namespace
}  // namespace mmt

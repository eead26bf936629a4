// mmt import: other people's data sets as capture folders.

#include <cmath>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/capture/middlebury.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/ingest/video_import.h"

namespace mmt::cli {

void AddImportCommands(CLI::App& app) {
  auto* imp = app.add_subcommand("import", "Convert other data sets into capture folders");
  imp->require_subcommand(1);
  struct Args {
    capture::MiddleburyOptions options;
    std::string dir, out;
  };
  auto a = std::make_shared<Args>();
  auto* mb = imp->add_subcommand("middlebury", "A Middlebury multi-view data set (dino, temple): calibration, images, silhouettes by its recipe");
  mb->add_option("--dir", a->dir, "the data set's folder (with <name>_par.txt)")->required();
  mb->add_option("--out", a->out, "capture folder to write")->required();
  mb->add_option("--threshold", a->options.threshold, "foreground: largest channel above this (0..1; 0: Otsu's level per image)")
      ->check(Bounded(0, 1))
      ->capture_default_str();
  mb->add_option("--dilate", a->options.dilate_px, "then dilate by a disc of this radius (px)")->check(Bounded(0, 200))->capture_default_str();
  mb->add_option("--erode", a->options.erode_px, "then erode by a disc of this radius (px)")->check(Bounded(0, 200))->capture_default_str();
  mb->add_option("--sequence", a->options.sequence, "sequence name of the one frame")->capture_default_str();
  mb->add_flag("--all-views", a->options.all_views, "also the views not listed as having good silhouettes");
  mb->callback([a] {
    const capture::MiddleburyImport r = capture::ImportMiddlebury(a->dir, a->out, a->options);
    std::printf("import: %s, %zu views as cameras of sequence '%s'%s\n", r.name.c_str(), r.cameras.size(), a->options.sequence.c_str(),
                r.volume ? ", volume from README.txt" : "");
    Wrote(a->out);
  });

  struct VideoArgs {
    ingest::VideoImportOptions options;
    std::vector<std::string> videos;
    std::string rig, out, offsets, clean_plate;
  };
  auto v = std::make_shared<VideoArgs>();
  auto* vid = imp->add_subcommand("video", "A studio's videos, one per camera: decoded, aligned in time, written as a capture folder with masks");
  vid->add_option("--videos", v->videos, "one video per camera of the rig, in its order (comma-separated)")->required()->delimiter(',');
  vid->add_option("--rig", v->rig, "the calibrated rig (rig.yaml; its camera sizes must be the videos')")->required();
  vid->add_option("--out", v->out, "capture folder to write (other sequences in it are kept)")->required();
  vid->add_option("--sequence", v->options.sequence, "name of the sequence")->required();
  vid->add_option("--offsets", v->offsets,
                  "per video, the frame that is the sequence's first, counted from --start (comma-separated), or 'auto': by cross-correlating "
                  "each camera's motion energy with the first camera's (default: all 0)");
  vid->add_option("--max-offset", v->options.max_offset_frames,
                  "with --offsets auto: the largest offset searched, frames (0: a quarter of the shortest video)")
      ->check(Bounded(0, 1000000))
      ->capture_default_str();
  vid->add_option("--start", v->options.start_s, "seconds skipped at the start")->check(Bounded(0, 1e6))->capture_default_str();
  vid->add_option("--frames", v->options.frames, "frames to import (0: every frame all cameras have)")
      ->check(Bounded(0, 10000000))
      ->capture_default_str();
  vid->add_option("--clean-plate", v->clean_plate,
                  "folder of clean plates (the studio without the subject): per camera <camera>.png or <video stem>.png|.jpg, or a video of it; "
                  "masks then come from them, else from the sequence's median");
  vid->add_flag("--crop-to-videos", v->options.crop_to_videos,
                "a video up to 16 px narrower or lower than its camera in the rig is that camera's image cropped at the right and bottom "
                "(H.264's 1088 to 1080): the camera takes the video's size");
  vid->add_option("--threads", v->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  vid->callback([v] {
    ingest::VideoImportOptions& o = v->options;
    for (const auto& f : v->videos) o.videos.emplace_back(f);
    o.rig = v->rig;
    o.out = v->out;
    o.clean_plate = v->clean_plate;
    if (v->offsets == "auto") {
      o.auto_offsets = true;
    } else if (!v->offsets.empty()) {
      for (const auto cell : SplitFields(v->offsets)) {
        double x;
        if (ParseNumber(cell, &x) != NumberStatus::kOk || x != std::floor(x) || std::abs(x) > 1e7) {
          throw Error("--offsets: '" + std::string(cell) + "' is not a whole number of frames (or give --offsets auto)");
        }
        o.offsets.push_back(static_cast<int>(x));
      }
    }
    const ingest::VideoImportResult r = ingest::ImportVideos(o);
    for (const auto& note : r.notes) std::printf("note: %s\n", note.c_str());
    std::printf("import: %zu cameras, %d frames at %.3f fps into sequence '%s'; offsets", r.cameras.size(), r.frames, r.fps, o.sequence.c_str());
    for (size_t k = 0; k < r.offsets.size(); ++k) std::printf("%s%d", k ? "," : " ", r.offsets[k]);
    if (o.auto_offsets) {
      std::printf(" (motion-energy correlation");
      for (size_t k = 1; k < r.offset_scores.size(); ++k) std::printf(" %s %.2f", r.cameras[k].c_str(), r.offset_scores[k]);
      std::printf(")");
    }
    std::printf("; masks by %s (redo them with mmt segment)\n", r.segment_method.c_str());
    Wrote(v->out);
  });
}

}  // namespace mmt::cli

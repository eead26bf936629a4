#pragma once
// A studio's videos, one per camera, as a capture folder (docs/formats.md): decoded with OpenCV
// (FFmpeg), aligned in time by given frame offsets or by cross-correlating each camera's motion
// energy, written as colour PNGs with the rig, capture.json (the source videos, their rates and the
// offsets) and masks by SegmentSequence (against clean plates when given, else the median).
//
// Time: frame i of the sequence is, in camera k's video, the frame nearest in time to
//   t_k(i) = t_k(0) + start + (offset_k + i) / fps
// with t_k(0) the video's first timestamp and fps the cameras' common rate. For a video of constant
// rate that is frame round(start fps) + offset_k + i; a video of variable rate is sampled by its
// timestamps, so its frames are picked at the common rate (some repeated or skipped, said so).

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/ingest/segment.h"

namespace mmt::ingest {

// One video's decoded properties (a first pass reads every frame: containers miscount).
struct VideoInfo {
  std::filesystem::path path;
  int width = 0, height = 0;  // of the decoded frames, after the file's rotation tag
  int frames = 0;  // decoded
  double fps_nominal = 0;  // the container's rate
  double fps = 0;  // measured: 1 / the median interval between timestamps
  bool variable_rate = false;  // intervals that differ by over a quarter of the median
  std::vector<double> times_s;  // per decoded frame, from the first
  std::vector<double> motion_energy;  // per frame: mean |difference| from the previous (grey, ~96 px wide), 0 for the first
};

// Decodes every frame once: its size, timestamps and motion energy. Throws InputError naming the
// video when it cannot be opened, has no frames or changes size.
VideoInfo ProbeVideo(const std::filesystem::path& path);

// The lag L (frames) that best aligns b to a: b's frame j + L shows a's frame j, by the normalised
// cross-correlation of their motion energies over lags |L| <= max_lag with an overlap of at least
// half the shorter. `score` receives the correlation at L.
int BestLag(const std::vector<double>& a, const std::vector<double>& b, int max_lag, double* score = nullptr);

struct VideoImportOptions {
  std::vector<std::filesystem::path> videos;  // one per camera of the rig, in its order
  std::filesystem::path rig;
  std::filesystem::path out;
  std::string sequence;
  std::vector<int> offsets;  // frames, one per video; empty: all 0 (ignored when auto_offsets)
  bool auto_offsets = false;
  int max_offset_frames = 0;  // auto: lags searched (0: a quarter of the shortest video)
  double start_s = 0;  // skipped at the start of the (aligned) videos
  int frames = 0;  // frames imported (0: every common frame)
  // A video up to 16 px narrower or lower than its camera is taken as cropped at the right and
  // bottom (as H.264 encoders crop 1088 rows of macroblocks to 1080): the camera takes its size,
  // its pixel coordinates unchanged. Otherwise such a video is refused.
  bool crop_to_videos = false;
  std::filesystem::path clean_plate;  // folder: per camera <camera>.png|jpg or <video stem>.png|jpg, or a video of the empty studio
  SegmentOptions segment;  // method: clean_plate when plates are given, else median (set by the import)
  int threads = 0;
  bool progress = true;
};

struct VideoImportResult {
  std::vector<VideoInfo> videos;
  std::vector<std::string> cameras;
  std::vector<int> offsets;  // used
  std::vector<double> offset_scores;  // auto: the correlation at the lag chosen (camera 0: 1)
  double fps = 0;
  int frames = 0;
  std::string segment_method;
  std::vector<std::string> notes;  // e.g. "cam03.mp4 ends after 80 frames: 80 frames imported, not 100"
};

// Throws InputError naming the video, the camera or the option at fault: a video that cannot be
// opened or has no frames, a count that differs from the rig's, frame sizes that differ from the
// rig camera's, rates that differ between cameras, offsets that leave no common frames.
VideoImportResult ImportVideos(const VideoImportOptions& options);

}  // namespace mmt::ingest

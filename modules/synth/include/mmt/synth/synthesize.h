#pragma once
// Synthesis of capture folders from a scene (`mmt synth --scene FILE --out DIR`):
//   DIR/<subject>/ is a capture folder of docs/formats.md (rig.yaml, capture.json, sequences/...)
//   with the ground truth under truth/ (docs/synthetic_world.md lists its files).
// Every file is written atomically; a rerun with the same scene skips the views already complete
// (random streams are keyed by subject, sequence, camera and frame, so skipping changes nothing),
// and a changed scene regenerates the folder.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "mmt/capture/rig.h"
#include "mmt/synth/effects.h"
#include "mmt/synth/motions.h"
#include "mmt/synth/scene.h"
#include "mmt/synth/studio.h"
#include "mmt/synth/subject.h"

namespace mmt::synth {

// One camera's output for one frame, after every named effect.
struct ViewResult {
  ViewImages images;  // colour and mask as written; depth and labels are truth
  std::vector<uint8_t> true_mask;  // the exact silhouette when a mask effect changed images.mask, else empty
  double time_s = 0;  // when this camera exposed (sync jitter)

  const std::vector<uint8_t>& exact_mask() const { return true_mask.empty() ? images.mask : true_mask; }
};

// Everything needed to render one subject of a scene.
class SubjectWorld {
 public:
  // It keeps a reference to the scene, which must outlive it (a temporary is refused).
  SubjectWorld(const Scene& scene, const SubjectSpec& spec, int threads = 0);
  SubjectWorld(Scene&&, const SubjectSpec&, int = 0) = delete;
  ~SubjectWorld();

  const Subject& subject() const { return subject_; }
  const capture::Rig& true_rig() const { return true_rig_; }
  const capture::Rig& written_rig() const { return written_rig_; }
  // The studio a sequence is filmed in (the turntable's has the platform).
  Studio studio(const SequenceSpec& seq) const;
  // The clean plate (studio without subject, lit when lighting is named) of a camera.
  const std::vector<uint8_t>& CleanPlate(const SequenceSpec& seq, int camera);
  std::unique_ptr<MotionCurve> Motion(const SequenceSpec& seq) const;
  double FrameTime(int frame) const { return frame / scene_.fps; }

  // All cameras of one frame with every named effect.
  std::vector<ViewResult> RenderFrame(const SequenceSpec& seq, const MotionCurve& motion, int frame);
  // The bare renderer on the same frame: pose at the frame time, skinning, rasterising - no effect
  // logic. `effects_unnamed_overhead` divides the time of RenderFrame by this one.
  std::vector<ViewImages> RenderFrameBare(const SequenceSpec& seq, const MotionCurve& motion, int frame);

  // Per-camera exposure time of a frame (frame time plus sync jitter when named).
  double CameraTime(const SequenceSpec& seq, int camera, int frame) const;

 private:
  struct CameraState;
  const Scene& scene_;
  Subject subject_;
  capture::Rig true_rig_, written_rig_;
  int threads_;
  std::vector<std::unique_ptr<CameraState>> cams_;  // studio without platform
  std::vector<std::unique_ptr<CameraState>> cams_platform_;  // turntable sequences
  CameraState& Cam(const SequenceSpec& seq, int k);
  void EnsureCameras(bool platform);  // camera states are made on first use
};

struct SynthOptions {
  std::filesystem::path out;
  int threads = 0;  // 0: all hardware threads
  bool progress = true;  // a progress bar on a terminal
  std::vector<std::string> subjects;  // only these (empty: all)
  std::vector<std::string> sequences;  // only these (empty: all)
};

struct SynthStats {
  int subjects = 0, sequences = 0, frames = 0, views = 0, views_skipped = 0;
  double ms_total = 0, ms_subjects = 0, ms_render = 0, ms_write = 0;
  std::vector<double> ms_render_frames, ms_write_frames;  // each frame made, in order (skipped ones not)
};

SynthStats Synthesize(const Scene& scene, const SynthOptions& options);

// Paths of the truth files (docs/synthetic_world.md).
std::filesystem::path TruthSequenceDir(const std::filesystem::path& capture, const std::string& sequence);

}  // namespace mmt::synth

#pragma once
// `mmt render`: a subject's mesh and source images, a target motion and a virtual camera in;
// PNG frames, an MP4, provenance maps and hole masks out (docs/rendering.md).

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/ibr/render.h"

namespace mmt::pipeline {

// The source set: `frames` frames spread evenly over sequence `sequence` of the capture (all when
// 0 or more than it has), every camera's colour image, and the subject's part transforms in each:
// from truth/<sequence>/poses.csv with `truth`, else from MODELDIR/turntable/poses.csv (the rigid
// turntable motion relative to its frame 0, which is the model's frame) for the turntable, else
// from `source_motion` (a BVH of that sequence, e.g. from mmt track).
ibr::SourceSet LoadSources(const std::filesystem::path& capture, const std::string& sequence, const body::BodyModel& model, bool truth,
                           const std::filesystem::path& model_dir, const std::filesystem::path& source_motion, int frames);

struct RenderJobOptions {
  std::filesystem::path model_dir;  // model folder (mesh.ply, model.yaml); ignored with truth
  bool truth = false;  // the capture's truth/subject.ply, model.yaml and source poses
  std::filesystem::path capture;  // source capture folder
  std::string sequence = "turntable";
  std::filesystem::path source_motion;  // BVH of the source sequence when it is not the turntable
  std::filesystem::path motion;  // target motion (BVH or ASF/AMC, retargeted onto the model)
  std::string camera = "rig:0";  // rig:K (a camera of the source rig), orbit, or a rig YAML file (its first camera)
  int source_frames = 30;
  int max_frames = 0;  // 0: every frame of the motion
  ibr::RenderOptions render;
  std::filesystem::path out;
  bool video = true;
  // The true images' area sensor (synthetic captures): sub-pixels a pixel along each axis, the
  // scene's point spread; 0: the scene's own. Fewer is faster but moves the scores: a 30-frame CMU
  // transfer with the true model, 2 against paper.yaml's 4: rig:0 27.56 -> 27.09 dB, orbit 30.15
  // -> 30.19, the true image 65 -> 25 ms (rig:0) and 667 -> 192 ms (orbit, its plate made for
  // every position) a frame.
  int truth_supersample = 0;
};

struct RenderJobResult {
  int frames = 0;
  double hole_fraction = 0;  // body pixels no source saw, over all frames
  double ms_setup = 0;  // source skinning and depth maps, once
  double ms_per_frame = 0;  // median
  ibr::StepTimes median;  // per step, medians over the frames
  double psnr_db = -1, ssim = -1;  // against the exact images (synthetic captures), else -1
  // Medians over the frames whose records hold them (records before these timings do not): PNG
  // writing, the true image made and scored, the video frame, the frame's whole wall time.
  double ms_write_per_frame = 0, ms_truth_per_frame = 0, ms_video_per_frame = 0, ms_wall_per_frame = 0;
  // The renderer's settings asked for (those away from their defaults) and as used
  // (ibr/settings.h), and the job's phases in order: load (capture, model, mesh, motion), sources
  // (the source images and their poses), setup (skinning and depth maps), frames (every frame
  // rendered, written and scored); the render.json's "requested", "config" and "timings_ms".
  std::vector<std::pair<std::string, std::string>> requested, used;
  std::vector<std::pair<std::string, double>> phases_ms;
  std::vector<std::filesystem::path> written;
};

// world_from_rest of every part in `pose` (body::WorldFromParts), as the renderer takes them.
ibr::PartTransforms PartsFromPose(const body::BodyModel& model, const body::Pose& pose);

// The virtual camera of `spec` for frame `frame` of `frames` (orbit: once around the subject's
// root over the motion, 3.2 m away, 1.3 m high, at the source rig's first camera's intrinsics).
capture::Camera VirtualCamera(const std::string& spec, const capture::Rig& rig, const Eigen::Vector3d& subject, int frame, int frames);

// Renders every frame not complete from a run before (OUT/record), then the video and
// render.json. Under several ranks (docs/scale.md) the frames are spread in chunks and every rank
// must call it; rank 0 alone writes the video and render.json and returns the result (the others
// an empty one).
RenderJobResult RunRenderJob(const RenderJobOptions& options);

}  // namespace mmt::pipeline

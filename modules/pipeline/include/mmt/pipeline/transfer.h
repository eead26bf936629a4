#pragma once
// `mmt transfer`: one subject performing another's captured motion (the paper's figure 6), with
// the foot skate of playing one person's joint angles on another's bones measured, and removed by
// retargeting that keeps planted feet planted (docs/transfer.md).
//
// In: the target subject's model folder (model.yaml, mesh.ply, turntable/) and capture (its source
// images), the performer's motion (a BVH, e.g. of mmt track) and optionally the model it was
// tracked with (contacts are found on the performer's own bones) and the performer's capture (its
// images go beside the rendering). Out, in one folder: motion_direct.bvh (the angles as captured,
// the root scaled by the leg lengths), motion_retargeted.bvh (feet planted), contacts.csv,
// skate.png (planted-foot travel before and after), per virtual camera render_<name>/ (mmt render's
// folder) and transfer_<name>.mp4 (performer | rendering side by side), figure6.png, transfer.json.

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/core/report.h"
#include "mmt/ibr/render.h"

namespace mmt::pipeline {

struct TransferOptions {
  std::filesystem::path model_dir;  // target subject: model.yaml, mesh.ply, turntable/
  bool truth = false;  // instead: the capture's true model, mesh and source poses (synthetic)
  std::filesystem::path capture;  // target subject's capture (source images)
  std::string sequence = "turntable";  // ... and its sequence
  std::filesystem::path motion;  // the performer's motion (BVH or ASF/AMC)
  std::filesystem::path performer_model;  // the model folder the motion was tracked with (optional)
  std::filesystem::path performance;  // the performer's capture (optional: side by side)
  std::string performance_sequence;  // its sequence (default: the motion file's stem)
  std::string performance_camera = "cam00";
  std::vector<std::string> cameras = {"rig:0", "orbit"};  // virtual cameras (mmt render --camera)
  bool retarget = true;  // render the retargeted motion (else the direct one)
  int source_frames = 30;
  int max_frames = 0;  // 0: every frame
  ibr::RenderOptions render;
  std::filesystem::path out;
  bool charts = true;  // skate.png (VTK, needs an X display)
};

struct TransferResult {
  BenchReport report;  // stage "transfer": frames, foot_skate_mm_s, foot_skate_mm_s_retargeted, psnr_db (synthetic), ...
  std::vector<std::filesystem::path> written;
};

TransferResult RunTransfer(const TransferOptions& options);

}  // namespace mmt::pipeline

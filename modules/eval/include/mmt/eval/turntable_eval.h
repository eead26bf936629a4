#pragma once
// Accuracy of shape from silhouette across time against the synthetic world's truth
// (<capture>/truth/turntable/platform.csv and surface_000000.ply).

#include <string>
#include <vector>

#include "mmt/capture/capture_folder.h"
#include "mmt/eval/geometry_eval.h"
#include "mmt/model/turntable.h"

namespace mmt::eval {

struct TurntableAccuracy {
  std::vector<double> rot_err_deg;  // per pair, after loop closure
  std::vector<double> rot_err_deg_chain;  // per pair, as aligned (before closure)
  std::vector<double> signed_yaw_err_deg;  // per pair after closure: estimated minus true turn about the vertical
  std::vector<double> trans_err_mm;  // per pair: displacement error at frame 0's hull centroid
  double rot_err_deg_mean = 0, rot_err_deg_max = 0, trans_err_mm_mean = 0;
  double rot_err_deg_chain_mean = 0;
  double loop_drift_deg = 0;  // the chain's, before closure
  double hull_iou = 0;  // frame 0's hull against the true volume
  double refined_iou = 0;  // the refined hull against the true volume at frame 0
  DistanceStats refined_dist_visible;  // true surface (visible part) to the refined hull surface, m
  DistanceStats refined_dist_all;  // the whole true surface to it, m
  double visible_fraction = 0;  // share of the true surface that silhouettes can see at all
};

// Frame t's true pose relative to frame 0 (x_t = pose * x_0), from truth/<sequence>/platform.csv.
std::vector<Rigid3d> TrueTurntablePoses(const capture::CaptureFolder& capture, const std::string& sequence);

// The part of the true surface silhouettes can see at all is measured on the hull carved from the
// exact silhouettes with the true motions: true surface points within 1.5 voxels of its surface.
TurntableAccuracy EvaluateTurntable(const capture::CaptureFolder& capture, const model::TurntableResult& result,
                                    const model::TurntableOptions& options);

}  // namespace mmt::eval

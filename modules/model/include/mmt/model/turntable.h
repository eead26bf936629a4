#pragma once
// Shape from silhouette across time on the turntable (the paper's section 3 and Cheung's SFSAT):
// the unknown platform motion is recovered frame to frame by a named alignment strategy, made
// consistent over the revolution by loop closure, and one refined hull is carved from all J x K
// views in the reference frame (frame 0).

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/align/strategy.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/hull/visual_hull.h"

namespace mmt::model {

struct TurntableOptions {
  std::string sequence = "turntable";
  std::string strategy = "csp";
  align::ObserveOptions observe;  // per-frame hull (7.8 mm in the 2 m cube) and CSPs
  // A pair's alignment uses 1200 CSPs a direction (AlignOptions' 800 elsewhere): with the
  // residuals' closed-form derivatives, 1200 cost less time than 800 did before, and took the
  // rotation error from 0.091 / 0.029 / 0.074 to 0.071 / 0.025 / 0.060 deg on paper.yaml's three
  // subjects (docs/performance.md).
  static constexpr int kDefaultPoints = 1200;
  align::AlignOptions align = [] {
    align::AlignOptions a;
    a.max_points = kDefaultPoints;
    return a;
  }();
  // The sequence covers one revolution, so frame J-1 is followed by frame 0: align that pair too and
  // distribute the chain's disagreement over the loop (a pose graph in Ceres). The first pair,
  // which has no velocity to start from, also starts from +-360/J degrees.
  bool loop_closure = true;
  double refined_voxel_m = 0.005;
  // The refined hull keeps voxels outside at most this share of the J x K silhouettes
  // (HullOptions::max_miss_fraction): silhouette holes and calibration error in single views
  // would otherwise cut into the shape that 240 views intersect.
  double refined_miss_fraction = 0.0;
  bool refined_colors = true;  // colour the refined surface from all J x K images
  int frames = 0;  // 0: all of the sequence
  int threads = 0;
  bool progress = true;
};

struct TurntableResult {
  int frames = 0;
  // Pair t: frame t to frame t + 1 (with loop closure the last pair is J-1 -> 0): x_{t+1} = motion * x_t.
  std::vector<Rigid3d> pair_motions;
  std::vector<align::AlignSummary> pair_summaries;
  std::vector<Rigid3d> chain_poses;  // x_t = chain_poses[t] * x_0, composing the pairs (before closure)
  std::vector<Rigid3d> poses;  // the same after loop closure
  double loop_drift_deg = 0;  // rotation left over when the chain comes back to frame 0
  double loop_drift_mm = 0;  // ... and displacement at the hull's centroid
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of frame 0's hull
  hull::OccupancyGrid frame0_hull;
  hull::SurfaceCloud frame0_surface;  // its surface voxels, coloured from frame 0's images
  hull::OccupancyGrid refined;  // in frame 0's coordinates
  hull::SurfaceCloud refined_surface;
  std::vector<std::pair<std::string, double>> timings_ms;
};

// The capture's volume (capture.json) when it gives one, else `fallback`.
hull::HullVolume CaptureVolume(const capture::CaptureFolder& capture, const hull::HullVolume& fallback);

// Hulls are carved in the capture's volume when capture.json gives one. Throws when `frames`
// leaves part of the revolution out while loop closure is on.
TurntableResult BuildTurntableModel(const capture::CaptureFolder& capture, const TurntableOptions& options);

// Poses of a closed loop (x_t = pose_t * x_0, pose_0 = identity) from the J measured pair motions
// (pair t: frame t to t+1, the last J-1 -> 0): the pose graph in Ceres spreads the chain's
// disagreement over the loop, weighting every pair alike.
std::vector<Rigid3d> CloseLoop(const std::vector<Rigid3d>& pair_motions);

// Relative motion of pair t from the final poses: poses[t+1] poses[t]^-1.
Rigid3d PairFromPoses(const std::vector<Rigid3d>& poses, int t);

// MODELDIR/turntable/: motions.csv, poses.csv, summary.json, hull_frame0.ply, refined_hull.ply,
// refined_hull.occ (docs/formats.md).
void WriteTurntableModel(const TurntableResult& result, const TurntableOptions& options, const std::filesystem::path& model_dir);

}  // namespace mmt::model

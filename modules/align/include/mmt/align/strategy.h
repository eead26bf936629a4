#pragma once
// Rigid alignment of two frames (x_to = motion * x_from), as strategies chosen by name that all
// return one summary type, so `mmt bench align` can compare them blindly (docs/alignment.md):
//
//   icp_point   ICP point-to-point on the hulls' surface voxels, FLANN nearest neighbours,
//               closed-form (Kabsch) updates, trimmed correspondences
//   icp_plane   ICP point-to-plane, FLANN correspondences inside Ceres (Huber loss)
//   silhouette  CSPs of each frame must project inside the other frame's silhouettes: distance
//               transforms (bicubic) in Ceres, both directions, Huber loss
//   csp         Cheung's SFSAT: the silhouette terms plus colour constancy of the CSPs in the cameras
//               that see them in the other frame, both directions, Cauchy loss; a FLANN
//               point-to-plane term while comparing starts
//   gicp        PCL's Generalized-ICP on the surface voxels (an outside baseline), 8 voxels per
//               point of max_points (its covariances need dense neighbourhoods)
//
// Every strategy runs from several starts (rotations about the vertical axis through the source's
// centroid, added to the initial guess) to escape the symmetric minima a standing person offers:
// each start gets a short solve on a subsample, the start of least cost is refined in full. Starts
// that end as good as the best but elsewhere are reported as an ambiguity (a body of near
// rotational symmetry), never hidden.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mmt/align/observation.h"
#include "mmt/core/rigid.h"

namespace mmt::align {

struct AlignOptions {
  Rigid3d initial;  // initial guess of the motion
  std::vector<double> start_yaws_deg = {0.0, -15.0, 15.0, 180.0};  // starts, about the vertical axis
  int max_points = 800;  // points (CSPs or voxels) used per direction
  // CSPs used by silhouette and csp: a short bounding edge and agreeing colours locate a CSP best
  // (a CSP can only err outwards, off the surface, and an outward error makes a rotation look
  // smaller by error / radius; long edges are where it errs most).
  double max_edge_m = 1.0;
  double edge_scale_m = 0.025;  // > 0: weight each CSP's residuals by 1 / (1 + (edge / scale)^2)
  double max_csp_std = 1e9;  // colour standard deviation across its views, 8-bit levels
  int outer_iterations = 2;  // correspondence / visibility updates
  int max_solver_iterations = 20;  // Ceres iterations per update
  double color_sigma = 12.0;  // csp: colour residual scale, 8-bit levels
  // csp: weight of colour against silhouette residuals. The silhouette term is one-sided (zero
  // wherever a point projects inside), so it leaves a flat basin and stops motions at its edge
  // nearest the start; colour is what places the motion inside it.
  double color_weight = 2.0;
  // csp: weight of the FLANN point-to-plane term (per pixel of ~6 mm) while starts are compared.
  // Visual hulls carry artefacts fixed to the cameras, not to the body, so this term pulls towards
  // zero motion (the ICP strategies under-turn by 0.4-0.7 degrees a frame on the turntable): it
  // helps find the basin and is left out of the final refinement (final_point_weight).
  double point_weight = 0.2;
  double final_point_weight = 0.0;
  // Starts are compared after a short solve on a subsample; only the best is refined in full.
  int start_points = 300;  // points per direction in that comparison
  int start_solver_iterations = 8;
  double ambiguity_cost_ratio = 1.05;  // a start within this factor of the best cost ...
  double ambiguity_deg = 3.0;  // ... and this far from it makes the result ambiguous
  int threads = 0;
};

struct AlignSummary {
  std::string strategy;
  std::vector<std::pair<std::string, std::string>> requested;  // settings asked for
  std::vector<std::pair<std::string, std::string>> used;  // settings as used (after clamping)
  Rigid3d motion;
  int starts = 0;
  int best_start = -1;
  int iterations = 0;  // solver (or ICP) iterations over all starts
  double initial_cost = 0, final_cost = 0;
  std::vector<double> start_costs;
  std::vector<Rigid3d> start_motions;
  std::vector<std::pair<std::string, double>> phase_ms;  // time per phase
  bool ambiguous = false;
  double ambiguity_spread_deg = 0;  // largest rotation between near-best starts
  double ambiguity_cost_ratio = 0;  // the cost ratio that counted as near-best
  std::string message;

  double TotalMs() const;
  std::string BriefReport() const;
  std::string FullReport() const;
};

class Strategy {
 public:
  virtual ~Strategy() = default;
  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  // Points a strategy takes per unit of AlignOptions::max_points (and start_points).
  virtual int points_per_budget() const { return 1; }
  // Whether it aligns CSPs (and needs them observed) rather than surface voxels.
  virtual bool uses_csps() const { return false; }
  // Aligns `from` onto `to`.
  AlignSummary Align(const FrameObservation& from, const FrameObservation& to, const AlignOptions& options) const;

 protected:
  struct LocalResult {
    Rigid3d motion;
    double initial_cost = 0, final_cost = 0;
    int iterations = 0;
  };
  // What the starts of one Align call share (nearest-neighbour indices), built on first use.
  struct PairCache;
  // One local optimisation from a start.
  virtual LocalResult Solve(const FrameObservation& from, const FrameObservation& to, const Rigid3d& start, const AlignOptions& options,
                            PairCache& cache, std::vector<std::pair<std::string, double>>* phase_ms) const = 0;
};

// Throws mmt::Error listing the known names for an unknown one.
std::unique_ptr<Strategy> MakeStrategy(const std::string& name);
// (name, one-line description) of every strategy.
std::vector<std::pair<std::string, std::string>> ListStrategies();

// Rotation by `yaw_rad` about the vertical axis through `centre`, as a rigid motion.
Rigid3d YawAbout(const Eigen::Vector3d& centre, double yaw_rad);

}  // namespace mmt::align

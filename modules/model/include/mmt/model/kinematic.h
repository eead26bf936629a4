#pragma once
// The subject's kinematic model (the paper's section 3): the refined turntable hull split into the
// nine parts by the eight joint exercises, with joint centres, DOF axes and limits
// (docs/kinematic_model.md; files in docs/formats.md, "Model folder").

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/hull/visual_hull.h"
#include "mmt/model/articulated.h"
#include "mmt/model/turntable.h"

namespace mmt::model {

struct BuildOptions {
  TurntableOptions turntable;
  ExerciseOptions exercise;
  std::string exercise_prefix = "exercise_";  // joint j's exercise is <prefix><joint name>
  bool reuse_turntable = false;  // take MODELDIR/turntable/ when it is there instead of rebuilding it
  bool progress = true;
  int threads = 0;
};

// How one joint was found.
struct JointEstimate {
  std::string sequence;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // model frame
  double centre_std_mm = 0;
  bool ill_conditioned = false;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // hinges
  double axis_spread_deg = 0;
  std::vector<double> observed_min_deg, observed_max_deg;  // per DOF, in the joint's frame
  int alternations = 0;
  std::vector<int> label_changes;
  int moving_points = 0;
  double placement_cost_px = 0;
  double ms = 0;
  std::string message;
};

struct KinematicModel {
  body::BodyModel body;  // joints, frames, limits, sites; rest frame = the turntable's frame 0
  hull::SurfaceCloud surface;  // the refined hull's surface voxels
  std::vector<uint8_t> labels;  // per surface point: its part (body::Part)
  hull::OccupancyGrid voxels;  // the refined hull
  std::vector<uint8_t> voxel_labels;  // per occupied voxel, in grid order (x fastest): its part
  std::array<JointEstimate, body::kNumJoints> joints;
  double height_m = 0;
  std::vector<std::pair<std::string, double>> timings_ms;
};

// Runs the turntable step (or reuses MODELDIR/turntable when asked and `model_dir` has one) and
// every joint's exercise. A missing exercise sequence is an error naming it and listing the
// sequences there are.
KinematicModel BuildKinematicModel(const capture::CaptureFolder& capture, const BuildOptions& options, const std::filesystem::path& model_dir);

// The build in its steps, BuildKinematicModel being them in turn: a job can run a subject's
// exercises apart from each other (mmt bench model over the ranks of an MPI job, docs/scale.md),
// with the same model as one process makes.
struct ModelTurntable {
  hull::SurfaceCloud surface;  // the refined hull's surface
  hull::OccupancyGrid refined;  // the refined hull
  double ms = 0;  // its time
};
// Every joint's exercise sequence (<prefix><joint name>), checked to be in the capture.
std::array<std::string, body::kNumJoints> ExerciseSequences(const capture::CaptureFolder& capture, const std::string& prefix);
// The turntable step: built and written into MODELDIR/turntable (or reused from there when asked).
ModelTurntable BuildModelTurntable(const capture::CaptureFolder& capture, const BuildOptions& options, const std::filesystem::path& model_dir);
// One joint from its exercise, its figures checked finite.
ExerciseResult EstimateModelJoint(const capture::CaptureFolder& capture, const BuildOptions& options, const ModelTurntable& turntable, int joint);
// The model from the turntable and every joint; `ms_exercises` is the exercises' time (timings_ms).
KinematicModel AssembleKinematicModel(const ModelTurntable& turntable, const std::array<ExerciseResult, body::kNumJoints>& exercises,
                                      const std::string& name, double ms_exercises);
// A step's result as bytes and back, bit for bit (core/bytes.h: between the ranks of a job).
std::string PackTurntable(const ModelTurntable& turntable);
ModelTurntable UnpackTurntable(std::string_view bytes);
std::string PackExercise(const ExerciseResult& exercise);
ExerciseResult UnpackExercise(std::string_view bytes);

// From the refined surface and the exercises' segmentations: part labels, joints, frames, limits.
KinematicModel AssembleModel(const hull::SurfaceCloud& surface, const hull::OccupancyGrid& voxels,
                             const std::array<ExerciseResult, body::kNumJoints>& exercises, const std::string& name);

// MODELDIR/: model.yaml (the body model), parts.ply (labelled surface), voxels.ply (labelled voxel
// centres), joints.json (how each joint was found). Written into a temporary folder and moved in.
void WriteKinematicModel(const KinematicModel& model, const std::filesystem::path& model_dir);
KinematicModel ReadKinematicModel(const std::filesystem::path& model_dir);

// RGB of a part in views and clouds.
Eigen::Matrix<uint8_t, 3, 1> PartColor(int part);

}  // namespace mmt::model

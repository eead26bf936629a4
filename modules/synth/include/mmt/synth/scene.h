#pragma once
// Scene files (datasets_synthetic/scenes/*.yaml, schema in datasets_synthetic/README.md): which
// subjects, which studio, which sequences, and which effects. An effect is simulated only when the
// scene names it (its block is present under `effects:`), with the parameters given there.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mmt/capture/rig.h"
#include "mmt/synth/studio.h"
#include "mmt/synth/subject.h"

namespace mmt::synth {

struct NoiseEffect {
  double sigma = 2.0;  // Gaussian sensor noise, 8-bit levels, per channel
};
struct SilhouetteEffect {
  int erode_px = 0;  // erosion radius
  int dilate_px = 0;  // dilation radius
  int holes = 0;  // discs cut out of the silhouette, per view
  double hole_radius_px = 3.0;
  int blobs = 0;  // spurious discs added around it, per view
  double blob_radius_px = 5.0;
};
struct ColorImbalanceEffect {
  double gain_sigma = 0.05;  // per camera and channel: colour * (1 + N(0, gain_sigma))
  double bias_sigma = 4.0;  // ... + N(0, bias_sigma) levels
};
struct CalibrationErrorEffect {
  double rotation_deg = 0.2;  // written rig: rotation perturbed by N(0, rotation_deg) about a random axis
  double translation_mm = 5.0;  // centre moved by N(0, translation_mm) per axis
  double focal_percent = 0.5;  // focal length scaled by 1 + N(0, focal_percent %)
};
struct LensDistortionEffect {
  std::array<double, 5> coefficients{-0.12, 0.02, 0.0, 0.0, 0.0};  // k1 k2 p1 p2 k3, every camera
};
struct LightingEffect {
  int lights = 4;  // ceiling lights on a circle
  double height_m = 3.0;
  double radius_m = 1.5;
  double ambient = 0.35;  // share of light that reaches everywhere
  bool shadows = true;  // self-shadows and shadows on the floor
  int shadow_map_px = 1024;
};
struct BackgroundEffect {
  double threshold = 30.0;  // background subtraction: largest channel difference, 8-bit levels
  int open_px = 1;  // morphological opening radius after thresholding (at 640 px width;
                    // radii and areas scale with the image)
  int min_area_px = 150;  // connected components smaller than this (at 640x480) are dropped
};
struct MotionBlurEffect {
  int samples = 5;  // renders averaged over the exposure
  double shutter = 0.5;  // exposure as a fraction of the frame interval
};
struct SyncJitterEffect {
  double sigma_ms = 4.0;  // each camera's frame time offset by N(0, sigma_ms)
};

struct Effects {
  std::optional<NoiseEffect> noise;
  std::optional<SilhouetteEffect> silhouette;
  std::optional<ColorImbalanceEffect> color_imbalance;
  std::optional<CalibrationErrorEffect> calibration_error;
  std::optional<LensDistortionEffect> lens_distortion;
  std::optional<LightingEffect> lighting;
  std::optional<BackgroundEffect> background;
  std::optional<MotionBlurEffect> motion_blur;
  std::optional<SyncJitterEffect> sync_jitter;

  bool any() const;
  std::vector<std::string> Names() const;
};

struct SequenceSpec {
  std::string name;  // folder name under sequences/
  std::string type;  // turntable | exercise | throw | kungfu | walk | file
  int frames = 30;
  double revolutions = 1.0;  // turntable
  double speed_wobble = 0.03;
  int joint = -1;  // exercise: the joint
  std::string file;  // file: BVH or AMC path (relative to the scene file)
  std::string board;  // board: the calibration board moved through the studio (mmt bench calibrate), e.g. checkerboard:9x6:100mm
  // board: a second board that lies on the floor in the first frame and fixes the world, where the
  // carried board is too fine to be found lying there (empty: the carried board lies there first).
  std::string floor_board;
  double start_s = 0.0;  // file: where to start
  std::vector<std::string> subjects;  // empty: every subject of the scene
};

struct TruthOptions {
  bool depth = true;
  bool labels = true;
  std::string surfaces = "first";  // posed surfaces as PLY: none | first (of each sequence) | all
};

struct Scene {
  std::string name;
  std::filesystem::path path;  // the file it came from
  std::string text;  // its text (hashed for idempotent reruns)
  uint64_t seed = 1;
  double fps = 30.0;
  capture::RigGeneratorOptions rig;
  // rig: {file: rig.yaml, scale: s}: the cameras of a rig file (relative to the scene's folder)
  // instead of the generator's, their images scaled by s (one size for all of them); without
  // distortion unless the scene names lens_distortion. rig.num_cameras, width, height and look_at
  // (where their axes meet) are set from them.
  std::vector<capture::Camera> rig_cameras;
  // sensor: {model: area | point4, psf_sigma_px: 0.5, supersample: 4}: how every image's pixels
  // integrate the light (studio.h).
  Sensor sensor;
  Studio studio;
  std::vector<SubjectSpec> subjects;
  std::vector<SequenceSpec> sequences;  // "exercises" expanded into one per joint
  Effects effects;
  TruthOptions truth;

  bool HasSequenceForSubject(const SequenceSpec& s, const std::string& subject) const;
};

// Parses a scene; errors name the file, the line and the field.
Scene ParseScene(const std::string& yaml_text, const std::filesystem::path& file);
Scene LoadScene(const std::filesystem::path& file);

// The scene's cameras as they are: its rig generator's, with the lens of its lens_distortion effect
// (the rig a capture's images are rendered through, before any calibration_error).
capture::Rig TrueRig(const Scene& scene);

// The scene bench commands use when none is given: datasets_synthetic/scenes/paper.yaml,
// found from the working directory or next to the executable's source tree.
std::filesystem::path DefaultScenePath(const std::string& name = "paper");

}  // namespace mmt::synth

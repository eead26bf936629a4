#pragma once
// The effects a scene can name (scene.h). Each is a function of its parameters and a seeded random
// stream, applied only when named; these are the pieces Synthesize() chains.

#include <cstdint>
#include <random>
#include <vector>

#include "mmt/capture/rig.h"
#include "mmt/raster/mesh.h"
#include "mmt/synth/scene.h"
#include "mmt/synth/studio.h"

namespace mmt::synth {

// A random stream for one purpose: the same (seed, keys) give the same numbers on every run.
std::mt19937_64 Stream(uint64_t seed, std::initializer_list<uint64_t> keys);
uint64_t HashString(const std::string& s);

// colour = colour * gain + bias per channel (8-bit, clamped).
void ApplyColorImbalance(const std::array<float, 3>& gain, const std::array<float, 3>& bias, std::vector<uint8_t>* rgb);
// Draws a camera's gains and biases.
void DrawColorImbalance(const ColorImbalanceEffect& e, std::mt19937_64& rng, std::array<float, 3>* gain, std::array<float, 3>* bias);
// Gaussian sensor noise (8-bit, clamped).
void ApplyNoise(const NoiseEffect& e, std::mt19937_64& rng, std::vector<uint8_t>* rgb);
// Erosion, dilation, holes and spurious blobs on a 0/255 mask.
void ApplySilhouetteErrors(const SilhouetteEffect& e, std::mt19937_64& rng, int width, int height, std::vector<uint8_t>* mask);
// Silhouette by background subtraction against the clean plate (OpenCV): threshold on the largest
// channel difference, morphological opening, small components dropped, holes closed.
std::vector<uint8_t> SubtractBackground(const BackgroundEffect& e, int width, int height, const std::vector<uint8_t>& rgb,
                                        const std::vector<uint8_t>& plate);
// The rig written to disk under calibration error.
capture::Rig PerturbRig(const capture::Rig& rig, const CalibrationErrorEffect& e, std::mt19937_64& rng);

// Ceiling lights with shadow maps: the light factor of a point with a normal,
// ambient + (1 - ambient) * mean over lights of visibility * max(0, n . l) / k, with k the factor
// of an unoccluded floor point under the centre of the lights (so the lit floor is about 1).
class CeilingLights : public SurfaceLight {
 public:
  CeilingLights(const LightingEffect& e, const Eigen::Vector3d& centre);
  // Shadow maps of the posed surface (only with shadows on).
  void Update(const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& faces);
  float At(const Eigen::Vector3f& point, const Eigen::Vector3f& normal) const override;
  // The same without occlusion (the lit studio without the subject).
  float Unoccluded(const Eigen::Vector3f& point, const Eigen::Vector3f& normal) const;
  // Whether a floor point can lie in the subject's shadow (inside the floor box of the shadows of
  // its vertices from every light, as of the last Update).
  bool MayShadow(const Eigen::Vector2f& xy) const;

 private:
  float Factor(const Eigen::Vector3f& point, const Eigen::Vector3f& normal, bool shadows) const;
  struct Light {
    Eigen::Vector3d position;
    capture::Camera camera;  // looking down at the capture area, for the shadow map
    raster::Rasterizer depth;
  };
  LightingEffect e_;
  std::vector<Light> lights_;
  float norm_ = 1.0f;
  Eigen::Vector2f shadow_lo_ = Eigen::Vector2f::Constant(1e9f), shadow_hi_ = Eigen::Vector2f::Constant(-1e9f);
};

// The studio under the lights without the subject: the clean plate of a lit scene.
// `floor_points` holds, per pixel, the floor point the pixel's centre sees (NaN elsewhere).
std::vector<uint8_t> LitPlate(const std::vector<uint8_t>& plate, const std::vector<Eigen::Vector3f>& floor_points, const CeilingLights& lights);
// The background of one view under lighting: the lit plate, with the subject's shadows on the
// floor where they can fall (recomputed from the unlit `plate` there).
std::vector<uint8_t> ShadowedBackground(const std::vector<uint8_t>& plate, const std::vector<uint8_t>& lit_plate,
                                        const std::vector<Eigen::Vector3f>& floor_points, const CeilingLights& lights);
std::vector<Eigen::Vector3f> FloorPoints(const capture::Camera& camera, const Studio& studio);

}  // namespace mmt::synth

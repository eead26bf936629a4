#pragma once
// The synthetic camera's sensor: how a pixel turns the light that reaches it into a value
// (docs/synthetic_world.md, "Sensor").

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "mmt/capture/camera.h"

namespace mmt::synth {

// The camera's sensor (docs/synthetic_world.md, "Sensor"). A real camera's pixel integrates the
// light over its area after the lens has blurred it; the earlier synthetic camera averaged four
// point samples a pixel, so its images were aliased wherever the albedo has edges of 1-2 pixels.
struct Sensor {
  enum class Model {
    kArea,  // the irradiance after a Gaussian point spread, integrated over each pixel's area
    kPoint4,  // the earlier camera: four point samples a pixel (a rotated grid), averaged
  };
  // Every scene's default; `sensor: {model: point4}` names the earlier camera (paper_point4.yaml).
  Model model = Model::kArea;
  double psf_sigma_px = 0.5;  // the lens's point spread (Gaussian sigma, pixels); 0: none, the box alone
  // Area: each pixel's integral taken on supersample x supersample sub-pixels of the rasteriser's
  // four samples each (4 supersample^2 samples a pixel, docs/synthetic_world.md says what converges).
  int supersample = 4;

  void Check() const;  // throws Error naming the field out of range
};
const char* SensorModelName(Sensor::Model model);  // "area", "point4"
// Throws Error naming the value and the choices.
Sensor::Model ParseSensorModel(const std::string& name);

// The area sensor's separable filter over a strip of sub-pixels. Sub-pixel (i, j) of the strip
// whose first image row is y0 is the square of side 1 / F (F = supersample) centred at image point
// (x, y) = ((i + 0.5) / F - R - 0.5, y0 + (j + 0.5) / F - R - 0.5), pixel centres at integers: the
// strip reaches R pixels beyond the image on each side and beyond its rows above and below (the
// lens sees there too), R = ceil(3 sigma). A pixel's value is the sum over the (2R + 1) F
// sub-pixels around it along each axis of k[j], the pixel's box convolved with the Gaussian point
// spread and taken at the sub-pixel's centre u from the pixel centre, Phi((u + 1/2) / sigma) -
// Phi((u - 1/2) / sigma) (the box alone for sigma 0), normalised to sum to 1.
class SensorFilter {
 public:
  static constexpr int kStripRows = 32;  // image rows a strip gives

  SensorFilter(const capture::Camera& camera, const Sensor& sensor);

  int supersample() const { return F_; }
  int radius() const { return R_; }
  int fine_width() const { return (camera_.width + 2 * R_) * F_; }
  int fine_height() const { return (kStripRows + 2 * R_) * F_; }
  // The image point of sub-pixel (i, j)'s centre in the strip starting at image row y0.
  Eigen::Vector2d SubPixelCentre(int y0, int i, int j) const;
  // The camera whose pixels are the strip's sub-pixels (the same lens, K scaled).
  capture::Camera StripCamera(int y0) const;
  // Filters a strip's premultiplied RGBA sub-pixels (fine_width x fine_height x 4) into `rows`
  // image rows of RGBA (camera width x rows x 4) at `out`, columns [x0, x1) only (the rest of
  // `out` is left as it is; those pixels need the sub-pixels of columns x0 - R to x1 + R only).
  void Apply(const std::vector<float>& fine, int rows, float* out) { Apply(fine, rows, 0, camera_.width, out); }
  void Apply(const std::vector<float>& fine, int rows, int x0, int x1, float* out);

 private:
  capture::Camera camera_;
  int F_, R_ = 0;
  std::vector<float> k_;
  std::vector<float> across_;  // a strip filtered along its rows
};

// The image of `radiance` (premultiplied RGBA at an image point, pixels) through the area sensor:
// radiance taken at the rasteriser's four sample positions of every sub-pixel where it bends
// across the sub-pixel (second differences of the sub-pixels' centres above 0.25 / 255), at the
// centre alone where it is linear there (the same value), filtered. Returns
// width x height x 4 floats, row-major. Strips are integrated on `threads` threads (0: all cores), so
// `radiance` must be safe to call from several at once.
std::vector<float> IntegrateImage(const capture::Camera& camera, const Sensor& sensor,
                                  const std::function<Eigen::Vector4f(const Eigen::Vector2d&)>& radiance, int threads = 0);

}  // namespace mmt::synth

#include "mmt/synth/sensor.h"

#include <algorithm>
#include <cmath>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/raster/rasterizer.h"
#include "mmt/raster/subpixel.h"

namespace mmt::synth {

void Sensor::Check() const {
  if (!(psf_sigma_px >= 0 && psf_sigma_px <= 5)) throw Error("sensor: psf_sigma_px must be in [0, 5] pixels");
  if (supersample < 1 || supersample > 32) throw Error("sensor: supersample must be 1 to 32");
}

const char* SensorModelName(Sensor::Model model) { return model == Sensor::Model::kArea ? "area" : "point4"; }

Sensor::Model ParseSensorModel(const std::string& name) {
  if (name == "area") return Sensor::Model::kArea;
  if (name == "point4") return Sensor::Model::kPoint4;
  throw Error("sensor: model '" + name + "' is not one of area, point4");
}

SensorFilter::SensorFilter(const capture::Camera& camera, const Sensor& sensor) : camera_(camera), F_(sensor.supersample) {
  sensor.Check();
  k_ = raster::PixelFilterTaps(sensor.psf_sigma_px, F_, &R_);
}

Eigen::Vector2d SensorFilter::SubPixelCentre(int y0, int i, int j) const {
  return Eigen::Vector2d((i + 0.5) / F_ - R_ - 0.5, y0 + (j + 0.5) / F_ - R_ - 0.5);
}

capture::Camera SensorFilter::StripCamera(int y0) const {
  return raster::SubPixelCamera(camera_, -R_, y0 - R_, camera_.width + 2 * R_, kStripRows + 2 * R_, F_);
}

void SensorFilter::Apply(const std::vector<float>& fine, int rows, int x0, int x1, float* out) {
  const int W = camera_.width, fw = fine_width(), taps = static_cast<int>(k_.size());
  x0 = std::max(x0, 0);
  x1 = std::min(x1, W);
  if (x1 <= x0) return;
  across_.resize(static_cast<size_t>(fine_height()) * W * 4);
  for (int r = 0; r < fine_height(); ++r) {
    const float* in = &fine[static_cast<size_t>(r) * fw * 4];
    float* o = &across_[static_cast<size_t>(r) * W * 4];
    for (int x = x0; x < x1; ++x) {
      float acc[4] = {0, 0, 0, 0};
      const float* p = in + static_cast<size_t>(x) * F_ * 4;
      for (int j = 0; j < taps; ++j)
        for (int c = 0; c < 4; ++c) acc[c] += k_[j] * p[4 * j + c];
      for (int c = 0; c < 4; ++c) o[4 * x + c] = acc[c];
    }
  }
  for (int y = 0; y < rows; ++y) {
    float* o = out + (static_cast<size_t>(y) * W + x0) * 4;
    std::fill(o, o + static_cast<size_t>(x1 - x0) * 4, 0.0f);
    for (int j = 0; j < taps; ++j) {
      const float* in = &across_[((static_cast<size_t>(y) * F_ + j) * W + x0) * 4];
      for (int i = 0; i < (x1 - x0) * 4; ++i) o[i] += k_[j] * in[i];
    }
  }
}

namespace {
// IntegrateImage's test for an edge across a sub-pixel: the second difference of the centres'
// radiance, along either axis, in any channel.
constexpr float kBendLimit = 0.25f / 255;
}  // namespace

std::vector<float> IntegrateImage(const capture::Camera& camera, const Sensor& sensor,
                                  const std::function<Eigen::Vector4f(const Eigen::Vector2d&)>& radiance, int threads) {
  sensor.Check();
  const int W = camera.width, H = camera.height;
  std::vector<float> image(static_cast<size_t>(W) * H * 4);
  const auto& offsets = raster::SampleOffsets();
  const int strips = (H + SensorFilter::kStripRows - 1) / SensorFilter::kStripRows;
  ParallelFor(
      strips,
      [&](int strip) {
        SensorFilter filter(camera, sensor);  // its row buffer is the strip's own
        const int F = filter.supersample(), y0 = strip * SensorFilter::kStripRows, fw = filter.fine_width(), fh = filter.fine_height();
        // The radiance at every sub-pixel's centre first; then, where it bends across a sub-pixel (or
        // at the strip's border), the mean of the rasteriser's four sample positions in it instead.
        // Where the radiance is linear across a sub-pixel the two are equal (the samples are symmetric
        // about its centre), so only edges pay for four.
        std::vector<Eigen::Vector4f> centre(static_cast<size_t>(fw) * fh);
        for (int j = 0; j < fh; ++j)
          for (int i = 0; i < fw; ++i) centre[static_cast<size_t>(j) * fw + i] = radiance(filter.SubPixelCentre(y0, i, j));
        std::vector<float> fine(static_cast<size_t>(fw) * fh * 4);
        for (int j = 0; j < fh; ++j)
          for (int i = 0; i < fw; ++i) {
            const size_t q = static_cast<size_t>(j) * fw + i;
            bool bend = i == 0 || j == 0 || i + 1 == fw || j + 1 == fh;
            for (const size_t step : {size_t{1}, static_cast<size_t>(fw)}) {
              if (bend) break;
              bend = ((centre[q - step] + centre[q + step] - 2 * centre[q]).cwiseAbs().array() > kBendLimit).any();
            }
            Eigen::Vector4f v = centre[q];
            if (bend) {
              v.setZero();
              for (int s = 1; s <= raster::kColorSamples; ++s) v += radiance(filter.SubPixelCentre(y0, i, j) + offsets[s] / static_cast<double>(F));
              v /= raster::kColorSamples;
            }
            for (int c = 0; c < 4; ++c) fine[4 * q + c] = v[c];
          }
        filter.Apply(fine, std::min(SensorFilter::kStripRows, H - y0), &image[static_cast<size_t>(y0) * W * 4]);
      },
      threads);
  return image;
}

}  // namespace mmt::synth

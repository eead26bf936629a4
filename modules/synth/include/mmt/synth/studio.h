#pragma once
// The studio around the subject and one camera's view of it: floor, optional walls, the turntable
// platform, and the renderer that composites the subject over the clean plate.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "mmt/capture/camera.h"
#include "mmt/raster/rasterizer.h"
#include "mmt/synth/sensor.h"
#include "mmt/synth/subject.h"

namespace mmt::synth {

struct Studio {
  bool floor = true;  // tiled floor at z = 0
  bool walls = false;  // a square room with panelled walls
  bool textured = false;  // "background" effect: a busy studio (posters, cables, props)
  double room_half_size_m = 5.0;
  double wall_height_m = 3.2;
  bool platform = false;  // the turntable: a uniform disc, which looks the same at any angle
  double platform_radius_m = 0.5;
  double platform_height_m = 0.04;
  Eigen::Vector2d platform_center = Eigen::Vector2d::Zero();
  Eigen::Vector3f backdrop = Eigen::Vector3f(0.12f, 0.12f, 0.13f);  // where a ray meets nothing
};

// Colour of the studio seen along a ray (no subject), RGB in [0, 1].
Eigen::Vector3f StudioColor(const Studio& studio, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction);

// One frame of one camera. Images are row-major from the top-left pixel.
struct ViewImages {
  int width = 0, height = 0;
  std::vector<uint8_t> color;  // RGB8, anti-aliased
  std::vector<uint8_t> mask;  // 255 where the pixel centre sees the subject, else 0
  std::vector<float> depth;  // camera z (m) at the pixel centre, 0 for background
  std::vector<uint8_t> label;  // part + 1 at the pixel centre, 0 for background
};

// Per-sample light on the subject, for the lighting effect (1 everywhere without it).
class SurfaceLight {
 public:
  virtual ~SurfaceLight() = default;
  // Light factor at a world point with unit normal n.
  virtual float At(const Eigen::Vector3f& point, const Eigen::Vector3f& normal) const = 0;
};

// Renders views of a subject for one camera; keeps the camera's clean plate (the studio alone).
class ViewRenderer {
 public:
  // `threads`: for the clean plate (RenderStudio); the views themselves are drawn on one.
  ViewRenderer(const capture::Camera& camera, const Studio& studio, const Sensor& sensor = {}, int threads = 1);

  const capture::Camera& camera() const { return camera_; }
  // The studio alone, anti-aliased like the views: the clean plate (RGB8).
  const std::vector<uint8_t>& clean_plate() const { return plate_; }

  // Rasterises the posed subject (vertices in the world, normals needed only with `light`) and
  // composites it over the clean plate. `background` replaces the clean plate when given (e.g. a
  // floor with shadows), RGB8.
  void Render(const Subject& subject, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3f>* normals,
              const SurfaceLight* light, const std::vector<uint8_t>* background, ViewImages* out);

  const raster::Rasterizer& rasterizer() const { return raster_; }
  const Sensor& sensor() const { return sensor_; }

 private:
  // The area sensor's colour: the subject drawn strip by strip on the sub-pixel grid, filtered,
  // over `background`.
  void AreaColor(const Subject& subject, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3f>* normals,
                 const SurfaceLight* light, const std::vector<uint8_t>& background, ViewImages* out);

  capture::Camera camera_;
  Sensor sensor_;
  raster::Rasterizer raster_;
  raster::Rasterizer fine_raster_;  // the area sensor's strip of sub-pixels
  std::vector<float> fine_;  // its premultiplied RGBA
  std::vector<uint8_t> plate_;
};

// Renders the clean plate of a studio for a camera through `sensor` (RGB8), on `threads` threads
// (0: every core): the point-sample camera's rows, the area sensor's strips.
std::vector<uint8_t> RenderStudio(const capture::Camera& camera, const Studio& studio, const Sensor& sensor = {}, int threads = 1);

}  // namespace mmt::synth

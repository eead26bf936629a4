// A frame's cues for tracking: silhouette distance transforms, blurred colour with its gradients,
// and the surface voxels of the frame's visual hull.

#include <opencv2/imgproc.hpp>

#include <cstring>

#include "cues_internal.h"
#include "mmt/align/observation.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/timer.h"

namespace mmt::track {

capture::Camera ScaleCamera(const capture::Camera& c, double s) {
  if (s == 1.0) return c;
  capture::Camera out = c;
  out.width = std::max(1, static_cast<int>(std::lround(c.width * s)));
  out.height = std::max(1, static_cast<int>(std::lround(c.height * s)));
  const double sx = static_cast<double>(out.width) / c.width, sy = static_cast<double>(out.height) / c.height;
  out.fx = c.fx * sx;
  out.fy = c.fy * sy;
  out.skew = c.skew * sx;
  // Pixel centres at integers: the continuous coordinate u + 0.5 scales.
  out.cx = (c.cx + 0.5) * sx - 0.5;
  out.cy = (c.cy + 0.5) * sy - 0.5;
  return out;
}

namespace {

cv::Mat AsMat(const Image8& im) { return cv::Mat(im.height, im.width, im.channels == 3 ? CV_8UC3 : CV_8UC1, const_cast<uint8_t*>(im.data.data())); }

}  // namespace

std::shared_ptr<const FrameCues> PrepareCues(const std::vector<capture::Camera>& cameras, const capture::FrameImages& images, const TrackOptions& o,
                                             double* ms_prepare) {
  if (images.mask.size() != cameras.size()) {
    throw Error("track: " + std::to_string(cameras.size()) + " cameras but " + std::to_string(images.mask.size()) + " silhouettes");
  }
  const double s = std::clamp(o.image_scale, 0.05, 1.0);
  Timer timer;
  auto cues = std::make_shared<FrameCues>();
  cues->scale = s;
  const bool color = o.use_color != 0 && images.color.size() == cameras.size();
  cues->color = color;
  cues->cams.resize(cameras.size());
  ParallelFor(
      static_cast<int>(cameras.size()),
      [&](int k) {
        CameraCue& cc = cues->cams[k];
        cc.cam = ScaleCamera(cameras[k], s);
        const Image8& m = images.mask[k];
        if (m.width != cameras[k].width || m.height != cameras[k].height) {
          throw Error("track: camera " + cameras[k].name + ": silhouette is " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                      ", the rig says " + std::to_string(cameras[k].width) + "x" + std::to_string(cameras[k].height));
        }
        if (s == 1.0) {
          cc.dist = align::SilhouetteDistance(m);
        } else {
          cv::Mat small;
          cv::resize(AsMat(m), small, cv::Size(cc.cam.width, cc.cam.height), 0, 0, cv::INTER_AREA);
          cv::threshold(small, small, 127, 255, cv::THRESH_BINARY);
          Image8 sm(small.cols, small.rows, 1);
          std::memcpy(sm.data.data(), small.data, sm.data.size());
          cc.dist = align::SilhouetteDistance(sm);
        }
        if (color) {
          // Blurred so that its bilinear interpolant's gradient (the colour term's Jacobian) reaches
          // a few pixels.
          cv::Mat c8 = AsMat(images.color[k]);
          if (s != 1.0) cv::resize(c8, c8, cv::Size(cc.cam.width, cc.cam.height), 0, 0, cv::INTER_AREA);
          cc.color = Image8(c8.cols, c8.rows, 3);
          cv::Mat out(c8.rows, c8.cols, CV_8UC3, cc.color.data.data());
          cv::GaussianBlur(c8, out, cv::Size(5, 5), 1.2);
        }
      },
      o.threads);

  // The frame's visual hull at a coarse voxel: its surface voxels are where the body is.
  std::vector<const Image8*> masks;
  for (const auto& m : images.mask) masks.push_back(&m);
  hull::HullOptions ho;
  ho.volume = o.volume;
  ho.voxel_m = o.hull_voxel_m;
  ho.threads = o.threads;
  // Space no camera sees stays unconstrained here: a limb outside every image keeps hull points
  // where it may be, rather than the points of the seen volume pulling it in.
  ho.min_views = 0;
  const hull::OccupancyGrid grid = hull::CarveHull(cameras, masks, ho);
  const hull::SurfaceCloud surface = hull::ExtractSurface(grid, {}, {}, o.threads);
  const size_t n = surface.points.size();
  const size_t want = o.hull_points > 0 ? static_cast<size_t>(o.hull_points) : n;
  const double step = n > want ? static_cast<double>(n) / want : 1.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double zmin = 1e300;
  for (size_t i = 0; i < n; ++i) {
    sum += surface.points[i].cast<double>();
    zmin = std::min(zmin, static_cast<double>(surface.points[i].z()));
  }
  for (double t = 0; t < n; t += step) {
    const size_t i = static_cast<size_t>(t);
    cues->hull_points.push_back(surface.points[i]);
    cues->hull_normals.push_back(surface.normals[i]);
  }
  cues->hull_centre = n ? Eigen::Vector3d(sum / static_cast<double>(n)) : Eigen::Vector3d::Zero();
  cues->hull_min_z = n ? zmin - 0.5 * o.hull_voxel_m : 0.0;
  if (ms_prepare) *ms_prepare = timer.ElapsedMs();
  return cues;
}

}  // namespace mmt::track

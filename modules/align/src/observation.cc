#include "mmt/align/observation.h"

#include <opencv2/imgproc.hpp>

#include <cstring>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/timer.h"

namespace mmt::align {

ImageF SilhouetteDistance(const Image8& mask) {
  const cv::Mat m(mask.height, mask.width, CV_8UC1, const_cast<uint8_t*>(mask.data.data()));
  cv::Mat background;
  cv::compare(m, 0, background, cv::CMP_EQ);  // 255 outside the silhouette
  cv::Mat d;
  cv::distanceTransform(background, d, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  ImageF out(mask.width, mask.height, 1);
  std::memcpy(out.data.data(), d.ptr<float>(), out.data.size() * sizeof(float));
  return out;
}

FrameObservation Observe(const std::vector<capture::Camera>& cameras, capture::FrameImages images, const ObserveOptions& o) {
  FrameObservation f;
  f.cameras = cameras;
  f.masks = std::move(images.mask);
  f.colors = std::move(images.color);
  if (f.masks.size() != cameras.size()) {
    throw Error("observe: " + std::to_string(cameras.size()) + " cameras but " + std::to_string(f.masks.size()) + " silhouettes");
  }
  std::vector<const Image8*> masks, colors;
  for (const auto& m : f.masks) masks.push_back(&m);
  for (const auto& c : f.colors) colors.push_back(&c);
  Timer t;
  f.distance.resize(cameras.size());
  ParallelFor(
      static_cast<int>(cameras.size()), [&](int k) { f.distance[k] = SilhouetteDistance(f.masks[k]); }, o.hull.threads);
  f.ms_distance = t.ElapsedMs();
  t.Reset();
  f.hull = hull::CarveHull(cameras, masks, o.hull);
  f.ms_hull = t.ElapsedMs();
  t.Reset();
  f.surface = colors.empty() ? hull::ExtractSurface(f.hull, cameras, {}, o.hull.threads, {}, &f.depth)
                             : hull::ExtractSurface(f.hull, cameras, colors, o.hull.threads, masks, &f.depth);
  f.ms_surface = t.ElapsedMs();
  if (o.csps && !colors.empty()) {
    t.Reset();
    hull::CspOptions co = o.csp;
    co.threads = o.hull.threads;
    f.csps = hull::ComputeCsps(cameras, masks, colors, f.hull, co, nullptr, &f.depth);
    f.ms_csp = t.ElapsedMs();
  }
  return f;
}

}  // namespace mmt::align

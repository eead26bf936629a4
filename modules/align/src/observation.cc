#include "mmt/align/observation.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/timer.h"

namespace mmt::align {

// The exact Euclidean distance transform of Felzenszwalb and Huttenlocher ("Distance transforms of
// sampled functions", 2012), the algorithm of OpenCV's DIST_MASK_PRECISE, written here for one
// thread per image and no buffer beyond the output and two rows: OpenCV's splits each image over
// threads already busy with the other cameras and allocates (and the kernel zeroes) three
// full-size images a call, which had made the silhouettes' transforms a third of tracking's time
// (docs/performance.md). Both give sqrt of the exact integer squared distance, so the values are
// the same to the bit (tests/align: SilhouetteDistance.EqualsOpenCvsExactTransform).
ImageF SilhouetteDistance(const Image8& mask) {
  const int w = mask.width, h = mask.height;
  ImageF out(w, h, 1);
  float* d = out.data.data();
  const uint8_t* m = mask.data.data();
  // Pass 1, down the columns (row by row, so the inner loops run along memory): the distance to
  // the nearest silhouette pixel in the same column, or kNone.
  constexpr float kNone = 1e30f;
  for (int y = 0; y < h; ++y) {
    const uint8_t* mr = m + static_cast<size_t>(y) * w;
    float* dr = d + static_cast<size_t>(y) * w;
    const float* up = y > 0 ? dr - w : nullptr;
    for (int x = 0; x < w; ++x) dr[x] = mr[x] != 0 ? 0.0f : up ? up[x] + 1.0f : kNone;
  }
  for (int y = h - 2; y >= 0; --y) {
    float* dr = d + static_cast<size_t>(y) * w;
    const float* down = dr + w;
    for (int x = 0; x < w; ++x) dr[x] = std::min(dr[x], down[x] + 1.0f);
  }
  // Pass 2, along each row: the lower envelope of the parabolas (x - q)^2 + g(q)^2 over the columns
  // q with a silhouette pixel; every row has the same such columns, none in an empty image.
  std::vector<int> site(w);  // the envelope's parabolas, by column
  std::vector<double> from(w + 1), f(w);  // where each takes over; g(q)^2 of the row
  bool any = false;
  for (int x = 0; x < w && !any; ++x) any = d[x] < kNone;  // a column's silhouette pixel reaches every row
  if (!any) {
    // OpenCV's value where nothing is seen: the root of its infinity, 1e15.
    std::fill(out.data.begin(), out.data.end(), std::sqrt(1e15f));
    return out;
  }
  for (int y = 0; y < h; ++y) {
    float* dr = d + static_cast<size_t>(y) * w;
    int k = -1;
    for (int q = 0; q < w; ++q) {
      if (!(dr[q] < kNone)) continue;
      f[q] = static_cast<double>(dr[q]) * dr[q];
      const double fq = f[q] + static_cast<double>(q) * q;
      double s = -1e300;
      while (k >= 0) {
        const int v = site[k];
        s = (fq - (f[v] + static_cast<double>(v) * v)) / (2.0 * (q - v));
        if (s > from[k]) break;
        --k;
      }
      ++k;
      site[k] = q;
      from[k] = k == 0 ? -1e300 : s;
    }
    from[k + 1] = 1e300;
    for (int x = 0, j = 0; x < w; ++x) {
      while (from[j + 1] < x) ++j;
      const int v = site[j];
      const double dx = x - v;
      dr[x] = std::sqrt(static_cast<float>(dx * dx + f[v]));
    }
  }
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

// Kernels of the tracker's per-frame cues (mmt bench track measures the stage as a whole).

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include <cstring>

#include "mmt/align/observation.h"
#include "mmt/core/image.h"

namespace {

// A person-sized silhouette in a 640x480 image: a body, a head and two arms.
mmt::Image8 SilhouetteMask() {
  cv::Mat m(480, 640, CV_8UC1, cv::Scalar(0));
  cv::ellipse(m, cv::Point(320, 260), cv::Size(55, 150), 0, 0, 360, cv::Scalar(255), -1);
  cv::circle(m, cv::Point(320, 90), 28, cv::Scalar(255), -1);
  cv::line(m, cv::Point(280, 170), cv::Point(190, 300), cv::Scalar(255), 18);
  cv::line(m, cv::Point(360, 170), cv::Point(450, 120), cv::Scalar(255), 18);
  mmt::Image8 out(640, 480, 1);
  std::memcpy(out.data.data(), m.data, out.data.size());
  return out;
}

void BM_DistanceTransformPrecise(benchmark::State& state) {
  const mmt::Image8 mask = SilhouetteMask();
  for (auto _ : state) benchmark::DoNotOptimize(mmt::align::SilhouetteDistance(mask));
}
BENCHMARK(BM_DistanceTransformPrecise)->Unit(benchmark::kMillisecond);

void BM_DistanceTransformMask5(benchmark::State& state) {
  const mmt::Image8 mask = SilhouetteMask();
  const cv::Mat m(480, 640, CV_8UC1, const_cast<uint8_t*>(mask.data.data()));
  cv::Mat bg, d;
  for (auto _ : state) {
    cv::compare(m, 0, bg, cv::CMP_EQ);
    cv::distanceTransform(bg, d, cv::DIST_L2, cv::DIST_MASK_5, CV_32F);
    benchmark::DoNotOptimize(d.data);
  }
}
BENCHMARK(BM_DistanceTransformMask5)->Unit(benchmark::kMillisecond);

void BM_ColorBlurToFloat(benchmark::State& state) {
  cv::Mat c(480, 640, CV_8UC3);
  cv::randu(c, 0, 255);
  cv::Mat b, f;
  for (auto _ : state) {
    cv::GaussianBlur(c, b, cv::Size(5, 5), 1.2);
    b.convertTo(f, CV_32FC3);
    benchmark::DoNotOptimize(f.data);
  }
}
BENCHMARK(BM_ColorBlurToFloat)->Unit(benchmark::kMillisecond);

}  // namespace

#include "mmt/viz/video.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"

namespace mmt::viz {

struct VideoWriter::Impl {
  std::unique_ptr<AtomicOutputFile> out;
  cv::VideoWriter writer;
  int width = 0, height = 0, frames = 0;
  const char* codec = "";
  bool closed = false;
};

VideoWriter::VideoWriter(const std::filesystem::path& path, int width, int height, double fps) : impl_(std::make_unique<Impl>()) {
  impl_->out = std::make_unique<AtomicOutputFile>(path);
  impl_->width = width;
  impl_->height = height;
  for (const char* codec : {"avc1", "mp4v"}) {
    const int fourcc = cv::VideoWriter::fourcc(codec[0], codec[1], codec[2], codec[3]);
    if (impl_->writer.open(impl_->out->temp_path().string(), cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height))) {
      impl_->codec = codec;
      return;
    }
  }
  throw Error(path.string() + ": OpenCV cannot open an MP4 writer (FFmpeg backend, avc1 or mp4v)");
}

VideoWriter::~VideoWriter() {
  if (!impl_->closed) impl_->writer.release();
}

void VideoWriter::Add(const RgbImage& frame) {
  if (frame.width != impl_->width || frame.height != impl_->height) {
    throw Error(impl_->out->path().string() + ": video frame size differs from the first frame");
  }
  cv::Mat rgb(frame.height, frame.width, CV_8UC3, const_cast<uint8_t*>(frame.pixels.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  impl_->writer.write(bgr);
  ++impl_->frames;
}

void VideoWriter::Close() {
  if (impl_->closed) return;
  impl_->writer.release();
  impl_->closed = true;
  // FFmpeg reports a failed write (a full disk) only in its log, and OpenCV not at all: the file is
  // whole when it opens and its container counts every frame (the index is written last).
  const std::string& temp = impl_->out->temp_path().string();
  cv::VideoCapture check(temp, cv::CAP_FFMPEG);
  const double counted = check.isOpened() ? check.get(cv::CAP_PROP_FRAME_COUNT) : -1.0;
  check.release();
  if (counted != impl_->frames) {
    throw Error(impl_->out->path().string() + ": the video was not written whole (" + std::to_string(impl_->frames) + " frames given, " +
                (counted < 0 ? std::string("the file does not open") : std::to_string(static_cast<long long>(counted)) + " in the file") +
                "; is the disk full?)");
  }
  impl_->out->Commit();
}

const char* VideoWriter::codec() const { return impl_->codec; }
int VideoWriter::frames() const { return impl_->frames; }

}  // namespace mmt::viz

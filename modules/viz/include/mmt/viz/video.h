#pragma once
// MP4 video through OpenCV's FFmpeg backend; the file appears only when Close() succeeds.

#include <filesystem>
#include <memory>

#include "mmt/viz/offscreen.h"

namespace mmt::viz {

class VideoWriter {
 public:
  // H.264 when the FFmpeg build offers it, else MPEG-4 part 2; throws mmt::Error when neither opens.
  VideoWriter(const std::filesystem::path& path, int width, int height, double fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  void Add(const RgbImage& frame);  // must match the size given at construction
  void Close();  // finishes the file and moves it into place
  const char* codec() const;  // "avc1" or "mp4v"
  int frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mmt::viz

#pragma once
// Images in memory, without OpenCV in public headers: row-major from the top-left pixel, channels
// interleaved.

#include <cstdint>
#include <vector>

namespace mmt {

template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<T> data;  // width * height * channels

  Image() = default;
  Image(int w, int h, int c, T fill = T()) : width(w), height(h), channels(c), data(static_cast<size_t>(w) * h * c, fill) {}

  bool empty() const { return data.empty(); }
  bool Contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  T& at(int x, int y, int c = 0) { return data[(static_cast<size_t>(y) * width + x) * channels + c]; }
  const T& at(int x, int y, int c = 0) const { return data[(static_cast<size_t>(y) * width + x) * channels + c]; }
};

using Image8 = Image<uint8_t>;
using ImageF = Image<float>;

}  // namespace mmt

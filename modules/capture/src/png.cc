#include "mmt/capture/png.h"

#include <png.h>

#include <array>
#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string_view>
#include <vector>

#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::capture {
namespace {

void EncodeAndWrite(const std::filesystem::path& path, const cv::Mat& image, const PngEncoding& encoding) {
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                                   encoding.run_length ? cv::IMWRITE_PNG_STRATEGY_RLE : cv::IMWRITE_PNG_STRATEGY_DEFAULT};
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes, params)) throw Error(path.string() + ": PNG encoding failed");
  WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void CheckSize(const std::filesystem::path& path, int width, int height) {
  if (width < 1 || height < 1) throw Error(path.string() + ": cannot write a " + std::to_string(width) + "x" + std::to_string(height) + " image");
}

uint32_t BigEndian32(const unsigned char* b) { return (uint32_t{b[0]} << 24) | (uint32_t{b[1]} << 16) | (uint32_t{b[2]} << 8) | uint32_t{b[3]}; }

}  // namespace

void WritePng(const std::filesystem::path& path, int width, int height, int channels, const uint8_t* pixels, const PngEncoding& encoding) {
  CheckSize(path, width, height);
  if (channels != 1 && channels != 3) throw Error(path.string() + ": only 1- or 3-channel images are written");
  const cv::Mat m(height, width, channels == 3 ? CV_8UC3 : CV_8UC1, const_cast<uint8_t*>(pixels));
  if (channels == 1) return EncodeAndWrite(path, m, encoding);
  cv::Mat bgr;
  cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
  EncodeAndWrite(path, bgr, encoding);
}

void WritePng16(const std::filesystem::path& path, int width, int height, const uint16_t* pixels, const PngEncoding& encoding) {
  CheckSize(path, width, height);
  EncodeAndWrite(path, cv::Mat(height, width, CV_16UC1, const_cast<uint16_t*>(pixels)), encoding);
}

Image8 DecodePng(std::string_view bytes, int channels, const std::string& file) {
  if (channels != 1 && channels != 3) throw Error(file + ": only 1- or 3-channel images are read");
  png_image image;
  std::memset(&image, 0, sizeof(image));
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) {
    ThrowInputError(file, 0, "", std::string("cannot be decoded as a PNG (libpng: ") + image.message + ")");
  }
  // A header's size is allocated before the data is read: a damaged one must not ask for gigabytes.
  constexpr uint64_t kMaxPixels = uint64_t{1} << 27;  // 134 million: twice a 60-megapixel sensor
  if (image.width > static_cast<png_uint_32>(kMaxImageSide) || image.height > static_cast<png_uint_32>(kMaxImageSide) ||
      uint64_t{image.width} * image.height > kMaxPixels) {
    const std::string size = std::to_string(image.width) + "x" + std::to_string(image.height);
    png_image_free(&image);
    ThrowInputError(file, 0, "", "a PNG of " + size + " pixels: more than " + std::to_string(kMaxImageSide) + " a side or 2^27 in all");
  }
  const bool sixteen = (image.format & PNG_FORMAT_FLAG_LINEAR) != 0;
  image.format = (channels == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY) | (sixteen ? PNG_FORMAT_FLAG_LINEAR : 0);
  Image8 out(static_cast<int>(image.width), static_cast<int>(image.height), channels);
  std::vector<uint16_t> wide(sixteen ? out.data.size() : 0);
  void* buffer = sixteen ? static_cast<void*>(wide.data()) : static_cast<void*>(out.data.data());
  if (!png_image_finish_read(&image, nullptr, buffer, 0, nullptr)) {
    ThrowInputError(file, 0, "", std::string("cannot be decoded as a PNG (libpng: ") + image.message + ")");
  }
  for (size_t i = 0; i < wide.size(); ++i) out.data[i] = static_cast<uint8_t>(wide[i] >> 8);
  return out;
}

Image8 ReadPng(const std::filesystem::path& path, int channels) { return DecodePng(ReadTextFile(path), channels, path.string()); }

Image8 DecodeMaskPng(std::string_view bytes, const std::string& file) {
  Image8 m = DecodePng(bytes, 1, file);
  for (uint8_t& v : m.data) v = v > 127 ? 255 : 0;
  return m;
}

bool LooksLikePng(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 8> head{};
  return in.read(head.data(), 8) && std::memcmp(head.data(), "\x89PNG\r\n\x1a\n", 8) == 0;
}

bool PngIsComplete(const std::filesystem::path& path, int width, int height) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return false;
  std::ifstream in(path, std::ios::binary);
  static constexpr std::array<unsigned char, 8> kSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::array<unsigned char, 8> head{};
  if (!in.read(reinterpret_cast<char*>(head.data()), 8) || head != kSignature) return false;
  // Chunks: 4-byte length, 4-byte type, data, 4-byte CRC. IHDR first (13 bytes: width, height, ...).
  std::uintmax_t at = 8;
  bool first = true;
  while (at + 12 <= size) {
    std::array<unsigned char, 16> chunk{};
    if (!in.seekg(static_cast<std::streamoff>(at)) || !in.read(reinterpret_cast<char*>(chunk.data()), first ? 16 : 8)) return false;
    const uint32_t length = BigEndian32(chunk.data());
    const std::string_view type(reinterpret_cast<const char*>(chunk.data() + 4), 4);
    if (first) {
      if (type != "IHDR" || length != 13) return false;
      if (BigEndian32(chunk.data() + 8) != static_cast<uint32_t>(width) || BigEndian32(chunk.data() + 12) != static_cast<uint32_t>(height))
        return false;
      first = false;
    }
    at += 12 + std::uintmax_t{length};
    if (type == "IEND") return length == 0 && at == size;
  }
  return false;
}

}  // namespace mmt::capture

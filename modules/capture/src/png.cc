#include "mmt/capture/png.h"

#include <png.h>
#include <zlib.h>

#include <array>
#include <bit>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::capture {
namespace {

// libpng reports a failure by calling an error function that must not return: it keeps the message
// and jumps back to EncodeRows' setjmp.
struct PngSink {
  std::string bytes;
  std::string error;
};

void OnPngError(png_structp png, png_const_charp message) {
  static_cast<PngSink*>(png_get_error_ptr(png))->error = message;
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}

void OnPngBytes(png_structp png, png_bytep data, size_t n) {
  static_cast<PngSink*>(png_get_io_ptr(png))->bytes.append(reinterpret_cast<const char*>(data), n);
}

void OnPngFlush(png_structp) {}

struct Raster {
  int width, height, channels, bit_depth;
  const uint8_t* pixels;
};

int FilterFlag(PngFilter filter, const Raster& r) {
  if (filter == PngFilter::kAuto) filter = r.bit_depth == 16 ? PngFilter::kUp : r.channels == 3 ? PngFilter::kSub : PngFilter::kNone;
  switch (filter) {
    case PngFilter::kNone:
      return PNG_FILTER_NONE;
    case PngFilter::kSub:
      return PNG_FILTER_SUB;
    default:
      return PNG_FILTER_UP;
  }
}

// Encodes into sink->bytes; false with sink->error set when libpng fails. Nothing with a destructor
// lives in this frame, which libpng's longjmp leaves.
bool EncodeRows(const Raster& r, int filter_flag, PngSink* sink) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, sink, OnPngError, OnPngWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, sink, OnPngBytes, OnPngFlush);
  png_set_IHDR(png, info, r.width, r.height, r.bit_depth, r.channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, filter_flag);
  png_set_compression_level(png, Z_BEST_SPEED);
  png_set_compression_strategy(png, Z_RLE);
  png_write_info(png, info);
  if (r.bit_depth == 16 && std::endian::native == std::endian::little) png_set_swap(png);  // PNG's samples are big-endian
  const size_t stride = static_cast<size_t>(r.width) * r.channels * (r.bit_depth / 8);
  for (int y = 0; y < r.height; ++y) png_write_row(png, r.pixels + y * stride);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

void EncodeAndWrite(const std::filesystem::path& path, const Raster& r, const PngEncoding& encoding) {
  PngSink sink;
  sink.bytes.reserve(static_cast<size_t>(r.width) * r.height * r.channels * (r.bit_depth / 8) / 4 + 1024);
  if (!EncodeRows(r, FilterFlag(encoding.filter, r), &sink)) throw Error(path.string() + ": PNG encoding failed (libpng: " + sink.error + ")");
  WriteFileAtomic(path, sink.bytes);
}

void CheckSize(const std::filesystem::path& path, int width, int height) {
  if (width < 1 || height < 1) throw Error(path.string() + ": cannot write a " + std::to_string(width) + "x" + std::to_string(height) + " image");
}

uint32_t BigEndian32(const unsigned char* b) { return (uint32_t{b[0]} << 24) | (uint32_t{b[1]} << 16) | (uint32_t{b[2]} << 8) | uint32_t{b[3]}; }

}  // namespace

void WritePng(const std::filesystem::path& path, int width, int height, int channels, const uint8_t* pixels, const PngEncoding& encoding) {
  CheckSize(path, width, height);
  if (channels != 1 && channels != 3) throw Error(path.string() + ": only 1- or 3-channel images are written");
  EncodeAndWrite(path, {width, height, channels, 8, pixels}, encoding);
}

void WritePng16(const std::filesystem::path& path, int width, int height, const uint16_t* pixels, const PngEncoding& encoding) {
  CheckSize(path, width, height);
  EncodeAndWrite(path, {width, height, 1, 16, reinterpret_cast<const uint8_t*>(pixels)}, encoding);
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

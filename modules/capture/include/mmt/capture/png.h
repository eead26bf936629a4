#pragma once
// PNG files, written whole or not at all: encoded in memory by libpng and put in place by
// WriteFileAtomic (core/atomic_file.h), which checks every write and the close, so a full disk is an
// error naming the file, never a truncated image left under its final name. PngIsComplete is the
// check a resumed run makes of a PNG it keeps: the file's structure, not only its name.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "mmt/core/image.h"

namespace mmt::capture {

// The row filter every row of a file is written with. libpng's default (and OpenCV's) tries all
// five filters on each row and keeps the best: 2-5x the encoding time for files no smaller at
// zlib's fastest level, which is what these files are written at, with its run-length strategy
// (docs/performance.md, "Synthesis's writing").
enum class PngFilter {
  kAuto,  // kSub for colour, kNone for 8-bit grey (masks, labels), kUp for 16-bit (depth maps)
  kNone,  // rows as they are: runs of a few values
  kSub,  // each byte against the pixel to its left: photographs, colour or grey
  kUp,  // each byte against the row above
};

struct PngEncoding {
  PngFilter filter = PngFilter::kAuto;
};

// `pixels`: width x height x channels bytes, the top row first; 1 channel is grey, 3 are RGB.
void WritePng(const std::filesystem::path& path, int width, int height, int channels, const uint8_t* pixels, const PngEncoding& encoding = {});
// Single-channel 16-bit (depth maps in millimetres).
void WritePng16(const std::filesystem::path& path, int width, int height, const uint16_t* pixels, const PngEncoding& encoding = {});

// Reads a PNG as 8-bit grey (`channels` 1) or RGB (3) with libpng's simplified API, whose errors
// come back as text (no "libpng error" lines on the terminal): throws InputError naming the file and
// what libpng found. Colour files read as grey are converted by libpng, grey read as RGB
// replicated, alpha dropped by compositing on black; 16-bit samples keep their high byte.
Image8 ReadPng(const std::filesystem::path& path, int channels);
// The same from the file's bytes; `file` names it in errors.
Image8 DecodePng(std::string_view bytes, int channels, const std::string& file);
// A silhouette as every stage reads one (capture::ReadMaskImage): grey, values above 127 -> 255,
// the rest 0.
Image8 DecodeMaskPng(std::string_view bytes, const std::string& file);
// Whether the bytes start with PNG's signature.
bool LooksLikePng(const std::filesystem::path& path);

// Whether `path` is a whole PNG of width x height: the signature, an IHDR chunk of that size, and
// chunks whose lengths lead exactly to an IEND chunk at the end of the file. An empty file, one cut
// short by a full disk or a kill, and one of another size are not. Reads only the chunk headers.
bool PngIsComplete(const std::filesystem::path& path, int width, int height);

}  // namespace mmt::capture

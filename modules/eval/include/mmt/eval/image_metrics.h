#pragma once
// Image metrics of a rendering against the true (or a held-out real) image, over a mask: what
// bench render, bench synth, mmt render and the novel views report (docs/rendering.md).

#include <cstdint>
#include <span>

#include "mmt/core/image.h"

namespace mmt::eval {

// PSNR (dB) of two RGB images over the pixels where `mask` is set (0 when none is); the squared
// error is held at >= 1e-10, so identical images give 148.1 dB.
double MaskedPsnr(const Image8& a, const Image8& b, const Image8& mask);
// The same over RGB8 buffers and a mask of one byte a pixel (mask.size() pixels).
double MaskedPsnr(std::span<const uint8_t> a, std::span<const uint8_t> b, std::span<const uint8_t> mask);

// SSIM (Wang et al. 2004: an 11 x 11 Gaussian window of sigma 1.5, C1 = (0.01 L)^2, C2 =
// (0.03 L)^2) of two RGB images, the channels' mean, averaged over the pixels where `mask` is set
// (0 when none is).
double MaskedSsim(const Image8& a, const Image8& b, const Image8& mask);

}  // namespace mmt::eval

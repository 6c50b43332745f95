#pragma once
// Gaussian blur on the torus: every channel is convolved with a sampled, normalised Gaussian
// that wraps around the borders, so a tileable image stays tileable.
#include <vector>

#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

// The kernel is truncated at kBlurTruncation·σ: the dropped tails hold 6e-5 of the mass, and
// the kept weights are renormalised to sum to 1.
inline constexpr double kBlurTruncation = 4.0;

// Half-width r of the kernel for `sigma` (taps -r..r): ceil(kBlurTruncation·σ), 0 for σ = 0.
int gaussianRadius(float sigma);

// The 2r+1 normalised weights w[k + r] = exp(-k²/2σ²) / Σ, computed in double.
std::vector<float> gaussianKernel(float sigma);

// Separable Gaussian blur with wrap-around borders; σ in texels, ≥ 0 (0 returns a copy).
// Exact sampled Gaussian for every σ (no box approximation); cost grows linearly with σ.
// Kernels wider than the image wrap several times, as a periodic convolution should.
// Row-parallel and bit-identical for any thread count. Throws mg::Error for σ < 0 or a
// non-finite σ, Cancelled when `cancel` fires.
Image gaussianBlur(const Image& in, float sigma, const CancelToken* cancel = nullptr);

}  // namespace mg

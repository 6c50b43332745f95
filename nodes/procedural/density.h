#pragma once
// Density fields for site distribution (paper §5.1): where the grain is dense and where it is
// sparse. A density is a 1-channel image named "density" with values in [0,1]; only ratios
// matter to the site distributor (twice the density = twice as many sites per area).
#include <cstdint>

#include "graph/cancel.h"
#include "graph/image.h"
#include "nodes/procedural/perlin.h"

namespace mg {

struct PerlinDensityParams {
    int scale = 4;            // lattice periods per tile of the first octave (≥ 1)
    FractalParams fractal;    // octaves, lacunarity, gain, turbulence (default: turbulence)
    float contrast = 1.0f;    // gain around 0.5 after mapping to [0,1] (≥ 0)
    float randomness = 1.0f;  // "spottiness": 0 = uniform 0.5, 1 = full noise (0..1)
    PerlinDensityParams() { fractal.turbulence = true; }
};

// size × size density (tiles). Per texel, with f = fractalNoise and A = fractalAmplitude:
//   m = f / A               (turbulence, f ∈ [0, A])
//   m = 0.5 + 0.5 · f / A   (fBm, f ∈ [-A, A])
//   m = clamp(0.5 + contrast · (m − 0.5), 0, 1)
//   density = 0.5 + randomness · (m − 0.5)
// The mapping uses the theoretical bound A, not the image's min/max, so a density does not
// change when only its resolution changes. Row-parallel and deterministic for any thread count.
// Throws mg::Error for invalid parameters (naming them).
Image perlinDensity(int width, int height, const PerlinDensityParams& params, uint64_t seed,
                    const CancelToken* cancel = nullptr);

// Channel `channel` of `image` normalised to [0,1] by its min and max ((v − min)/(max − min),
// inverted to 1 − that when `invert`); a constant channel gives a uniform 0.5. Non-finite
// values count as 0. Throws mg::Error if the channel does not exist or the image is empty.
Image densityFromImage(const Image& image, int channel, bool invert = false,
                       const CancelToken* cancel = nullptr);

}  // namespace mg

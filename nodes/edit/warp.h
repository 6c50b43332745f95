#pragma once
// Warp: displaces an image by a vector field, or by internally generated tileable noise.
#include <cstdint>

#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

// Displacement in TILE units (1.0 = one full tile width/height), so a graph looks the same at
// any working resolution. The content moves along the field (backward mapping):
//   out(p) = in(p − amount·(dx(p)·width, dy(p)·height))  (texel coordinates, bilinear, wrapping)
// with dx, dy the field's first two channels at the output texel. A tileable field keeps a
// tileable image tileable. `field` must have ≥ 2 channels; if its size differs from `in`'s it
// is an mg::Error naming both sizes unless `resampleField` (bilinear, wrapping resample to
// in's size). Displacements within 1e-6 texel of an integer are snapped, so a constant field
// of whole texels is an exact roll.
Image warpByField(const Image& in, const Image& field, float amount, bool resampleField = false,
                  const CancelToken* cancel = nullptr);

struct NoiseWarpParams {
    int periods = 4;     // noise lattice periods per tile (integer, so the noise tiles), ≥ 1
    int octaves = 1;     // fBm octaves, 1..8 (each doubles the frequency)
    float amount = 0.05f;  // largest displacement, in tile units
    uint64_t seed = 0;
};

// The 2-channel ("dx", "dy") displacement field of the noise mode: two independent periodic
// improved-Perlin fBm fields (nodes/procedural/perlin.h) scaled to [-1, 1] by their amplitude.
Image noiseWarpField(int width, int height, const NoiseWarpParams& params,
                     const CancelToken* cancel = nullptr);

// warpByField(in, noiseWarpField(...), params.amount).
Image warpByNoise(const Image& in, const NoiseWarpParams& params,
                  const CancelToken* cancel = nullptr);

}  // namespace mg

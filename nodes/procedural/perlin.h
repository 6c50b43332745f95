#pragma once
// Improved Perlin gradient noise (Perlin 2002: quintic fade, hashed gradients, permutation
// table) on a PERIODIC lattice, and its fractal sums (fBm, turbulence). Everything tiles: the
// lattice wraps every `period` cells, so a texture built from it has no seam (paper §5.1).
#include <array>
#include <cstdint>

#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

// 2D gradient noise on a lattice that wraps every periodX × periodY cells.
//
// Contract:
// - x, y are in lattice units (one cell = 1). noise(x + periodX, y) == noise(x, y) and
//   noise(x, y + periodY) == noise(x, y) exactly whenever x + periodX (y + periodY) is exactly
//   representable (e.g. dyadic coordinates); otherwise they agree up to float rounding of the
//   argument, never through a different lattice.
// - noise is exactly 0 at lattice points (integer x and y).
// - Output range: [-1, 1]. Gradients are 16 unit vectors evenly spread on the circle; the raw
//   2D Perlin sum is bounded by sqrt(2)/2 and is scaled by sqrt(2).
// - Periods must be in [1, 4096]; values outside are clamped. Lattice values repeat every
//   1024 cells inside a period larger than 1024 (the permutation table size).
// - `salt` decorrelates layers (the fractal sum gives every octave its own salt) without
//   breaking periodicity: it offsets the wrapped lattice index inside the hash.
// - Deterministic: the permutation is a Fisher–Yates shuffle driven by splitmix64(seed); the
//   same seed gives the same noise on every platform; different seeds give different noise.
class PeriodicPerlin {
public:
    static constexpr int kTableSize = 1024;  // permutation size (power of two)

    explicit PeriodicPerlin(uint64_t seed);

    float noise(float x, float y, int periodX, int periodY, int salt = 0) const;

    // Building blocks shared with the fast image filler (same arithmetic, bit-identical).
    // Hash of the wrapped lattice point (ix, iy) in [0, periodX) × [0, periodY).
    int rowHash(int iyWrapped, int salt) const {
        return perm_[(iyWrapped + salt * 131) & (kTableSize - 1)];
    }
    int gradientIndex(int rowHashValue, int ixWrapped, int salt) const {
        return perm_[rowHashValue + ((ixWrapped + salt * 71) & (kTableSize - 1))] & 15;
    }
    static float gradX(int g) { return kGradX[g]; }
    static float gradY(int g) { return kGradY[g]; }
    static float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

    // Combines the four corner contributions into the final noise value in [-1, 1].
    // fx, fy: position inside the cell in [0,1); ux, uy: their fades; g00..g11: gradient
    // indices of the corners (x0y0, x1y0, x0y1, x1y1).
    static float cellValue(float fx, float fy, float ux, float uy, int g00, int g10, int g01,
                           int g11) {
        return cellValue(fx, fy, ux, uy, kGradX[g00], kGradY[g00], kGradX[g10], kGradY[g10],
                         kGradX[g01], kGradY[g01], kGradX[g11], kGradY[g11]);
    }
    // Same with the gradient vectors already loaded (the image filler's inner loop).
    static float cellValue(float fx, float fy, float ux, float uy, float g00x, float g00y,
                           float g10x, float g10y, float g01x, float g01y, float g11x, float g11y) {
        const float n00 = g00x * fx + g00y * fy;
        const float n10 = g10x * (fx - 1.0f) + g10y * fy;
        const float n01 = g01x * fx + g01y * (fy - 1.0f);
        const float n11 = g11x * (fx - 1.0f) + g11y * (fy - 1.0f);
        const float nx0 = n00 + ux * (n10 - n00);
        const float nx1 = n01 + ux * (n11 - n01);
        return kScale * (nx0 + uy * (nx1 - nx0));
    }

private:
    static constexpr float kScale = 1.41421356237f;  // sqrt(2): raw range ±sqrt(2)/2 → ±1
    static const std::array<float, 16> kGradX;
    static const std::array<float, 16> kGradY;
    std::array<uint16_t, 2 * kTableSize> perm_;  // doubled so perm_[a + b] needs no mask
};

struct FractalParams {
    int octaves = 5;          // number of layers, 1..16
    float lacunarity = 2.0f;  // period ratio between successive octaves (> 0)
    float gain = 0.5f;        // amplitude ratio between successive octaves (≥ 0)
    bool turbulence = false;  // true: Σ gain^o |noise|, false (fBm): Σ gain^o noise
};

// Period (lattice cells per tile) of octave `octave`: max(1, round(basePeriod·lacunarity^o)).
// Integer, so every octave tiles the unit square.
int octavePeriod(int basePeriod, float lacunarity, int octave);

// Σ_{o<octaves} gain^o: the largest possible |fractalNoise|.
float fractalAmplitude(const FractalParams& params);

// Fractal sum at tile coordinates (u, v) (one tile = [0,1)², wraps with period 1 in u and v).
// Octave o samples noise(u·P_o, v·P_o, P_o, P_o, salt = o) with P_o = octavePeriod(...).
// Range: fBm in [-A, A], turbulence in [0, A], with A = fractalAmplitude(params).
float fractalNoise(const PeriodicPerlin& perlin, float u, float v, int basePeriod,
                   const FractalParams& params);

// width × height 1-channel image named "noise": pixel (x, y) = fractalNoise at
// (u, v) = (x / width, y / height), raw range as fractalNoise. Row-parallel, bit-identical to
// calling fractalNoise per pixel and for any thread count. Throws mg::Error on a non-positive
// size, basePeriod < 1, octaves outside 1..16, lacunarity ≤ 0 or gain < 0; Cancelled if
// `cancel` fires.
Image fractalNoiseImage(int width, int height, int basePeriod, const FractalParams& params,
                        uint64_t seed, const CancelToken* cancel = nullptr);

// Throws mg::Error naming the offending field when `params`/`basePeriod` are invalid.
void validateFractalParams(int basePeriod, const FractalParams& params);

}  // namespace mg

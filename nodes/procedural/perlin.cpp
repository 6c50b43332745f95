#include "nodes/procedural/perlin.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

namespace {

uint64_t splitmix64(uint64_t& state) {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

std::array<float, 16> makeGradients(bool wantX) {
    // 16 unit vectors, rotated by half a step so that no gradient is axis-aligned (avoids
    // visible horizontal/vertical streaks in the grain).
    std::array<float, 16> g{};
    for (int k = 0; k < 16; ++k) {
        const double angle = (k + 0.5) * 2.0 * std::numbers::pi / 16.0;
        g[k] = float(wantX ? std::cos(angle) : std::sin(angle));
    }
    return g;
}

int clampPeriod(int p) {
    return std::clamp(p, 1, 4096);
}

// Lattice cell of coordinate t on a lattice wrapping every `period` cells.
struct LatticeCoord {
    int i0, i1;  // wrapped corner indices
    float f, u;  // fractional position, faded
};

LatticeCoord latticeCoord(float t, int period) {
    if (!(std::abs(t) < 1e9f)) t = 0.0f;  // NaN/huge: stay defined
    const float cell = std::floor(t);
    LatticeCoord c;
    c.f = t - cell;
    // floor(t) is exact; reduce it modulo the period in 64-bit to avoid overflow.
    c.i0 = int(((int64_t(cell) % period) + period) % period);
    c.i1 = c.i0 + 1 == period ? 0 : c.i0 + 1;
    c.u = PeriodicPerlin::fade(c.f);
    return c;
}

}  // namespace

const std::array<float, 16> PeriodicPerlin::kGradX = makeGradients(true);
const std::array<float, 16> PeriodicPerlin::kGradY = makeGradients(false);

PeriodicPerlin::PeriodicPerlin(uint64_t seed) {
    std::array<uint16_t, kTableSize> p;
    for (int i = 0; i < kTableSize; ++i) p[i] = uint16_t(i);
    uint64_t state = seed ^ 0x5DEECE66Dull;
    for (int i = kTableSize - 1; i > 0; --i) {
        const int j = int(splitmix64(state) % uint64_t(i + 1));
        std::swap(p[i], p[j]);
    }
    for (int i = 0; i < 2 * kTableSize; ++i) perm_[i] = p[i & (kTableSize - 1)];
}

float PeriodicPerlin::noise(float x, float y, int periodX, int periodY, int salt) const {
    const LatticeCoord cx = latticeCoord(x, clampPeriod(periodX));
    const LatticeCoord cy = latticeCoord(y, clampPeriod(periodY));
    const int r0 = rowHash(cy.i0, salt), r1 = rowHash(cy.i1, salt);
    return cellValue(cx.f, cy.f, cx.u, cy.u, gradientIndex(r0, cx.i0, salt),
                     gradientIndex(r0, cx.i1, salt), gradientIndex(r1, cx.i0, salt),
                     gradientIndex(r1, cx.i1, salt));
}

int octavePeriod(int basePeriod, float lacunarity, int octave) {
    const double p = double(basePeriod) * std::pow(double(lacunarity), double(octave));
    return clampPeriod(int(std::max(1.0, std::min(4096.0, std::round(p)))));
}

float fractalAmplitude(const FractalParams& params) {
    float sum = 0.0f, amp = 1.0f;
    for (int o = 0; o < params.octaves; ++o) {
        sum += amp;
        amp *= params.gain;
    }
    return sum;
}

void validateFractalParams(int basePeriod, const FractalParams& params) {
    if (basePeriod < 1)
        throw Error("fractal noise: scale (base period) must be >= 1, got " +
                    std::to_string(basePeriod));
    if (params.octaves < 1 || params.octaves > 16)
        throw Error("fractal noise: octaves must be in 1..16, got " +
                    std::to_string(params.octaves));
    if (!(params.lacunarity > 0.0f) || !std::isfinite(params.lacunarity))
        throw Error("fractal noise: lacunarity must be > 0, got " +
                    std::to_string(params.lacunarity));
    if (!(params.gain >= 0.0f) || !std::isfinite(params.gain))
        throw Error("fractal noise: gain must be >= 0, got " + std::to_string(params.gain));
}

float fractalNoise(const PeriodicPerlin& perlin, float u, float v, int basePeriod,
                   const FractalParams& params) {
    float sum = 0.0f, amp = 1.0f;
    for (int o = 0; o < params.octaves; ++o) {
        const int period = octavePeriod(basePeriod, params.lacunarity, o);
        const float n = perlin.noise(u * float(period), v * float(period), period, period, o);
        sum += amp * (params.turbulence ? std::abs(n) : n);
        amp *= params.gain;
    }
    return sum;
}

Image fractalNoiseImage(int width, int height, int basePeriod, const FractalParams& params,
                        uint64_t seed, const CancelToken* cancel) {
    if (width < 1 || height < 1)
        throw Error("fractal noise: image size must be positive, got " + std::to_string(width) +
                    "x" + std::to_string(height));
    validateFractalParams(basePeriod, params);
    const PeriodicPerlin perlin(seed);

    // Per octave, the columns split into runs that share one lattice cell; the four corner
    // gradients are then constant along a run and the inner loop is pure arithmetic.
    struct Run {
        int x0, x1, ix0, ix1;
    };
    struct Octave {
        int period;
        float amplitude;
        std::vector<float> fx, ux;  // per column
        std::vector<Run> runs;
    };
    std::vector<Octave> octaves(size_t(params.octaves));
    float amp = 1.0f;
    for (int o = 0; o < params.octaves; ++o) {
        Octave& oc = octaves[size_t(o)];
        oc.period = octavePeriod(basePeriod, params.lacunarity, o);
        oc.amplitude = amp;
        amp *= params.gain;
        oc.fx.resize(static_cast<size_t>(width));
        oc.ux.resize(static_cast<size_t>(width));
        for (int x = 0; x < width; ++x) {
            const float u = float(x) / float(width);
            const LatticeCoord c = latticeCoord(u * float(oc.period), oc.period);
            oc.fx[size_t(x)] = c.f;
            oc.ux[size_t(x)] = c.u;
            if (oc.runs.empty() || oc.runs.back().ix0 != c.i0)
                oc.runs.push_back({x, x + 1, c.i0, c.i1});
            else
                oc.runs.back().x1 = x + 1;
        }
    }

    Image image = Image::single(width, height, "noise", 0.0f);
    const bool turbulence = params.turbulence;
    parallelForRows(
        height,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float* out = image.row(0, y);
                const float v = float(y) / float(height);
                for (int o = 0; o < params.octaves; ++o) {
                    const Octave& oc = octaves[size_t(o)];
                    const LatticeCoord cy = latticeCoord(v * float(oc.period), oc.period);
                    const int r0 = perlin.rowHash(cy.i0, o), r1 = perlin.rowHash(cy.i1, o);
                    const float fy = cy.f, uy = cy.u, a = oc.amplitude;
                    const float* fxs = oc.fx.data();
                    const float* uxs = oc.ux.data();
                    for (const Run& run : oc.runs) {
                        const int g00 = perlin.gradientIndex(r0, run.ix0, o);
                        const int g10 = perlin.gradientIndex(r0, run.ix1, o);
                        const int g01 = perlin.gradientIndex(r1, run.ix0, o);
                        const int g11 = perlin.gradientIndex(r1, run.ix1, o);
                        // Gradients in locals: the compiler cannot prove `out` does not
                        // alias the gradient tables, so it would reload them per texel.
                        const float ax = PeriodicPerlin::gradX(g00),
                                    ay = PeriodicPerlin::gradY(g00);
                        const float bx = PeriodicPerlin::gradX(g10),
                                    by = PeriodicPerlin::gradY(g10);
                        const float cx = PeriodicPerlin::gradX(g01),
                                    cy2 = PeriodicPerlin::gradY(g01);
                        const float dx = PeriodicPerlin::gradX(g11),
                                    dy = PeriodicPerlin::gradY(g11);
                        if (turbulence) {
                            for (int x = run.x0; x < run.x1; ++x)
                                out[x] += a * std::abs(PeriodicPerlin::cellValue(fxs[x], fy, uxs[x],
                                                                                 uy, ax, ay, bx, by,
                                                                                 cx, cy2, dx, dy));
                        } else {
                            for (int x = run.x0; x < run.x1; ++x)
                                out[x] +=
                                    a * PeriodicPerlin::cellValue(fxs[x], fy, uxs[x], uy, ax, ay,
                                                                  bx, by, cx, cy2, dx, dy);
                        }
                    }
                }
            }
        },
        cancel);
    return image;
}

}  // namespace mg

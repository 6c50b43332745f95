#include "nodes/procedural/density.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

Image perlinDensity(int width, int height, const PerlinDensityParams& params, uint64_t seed,
                    const CancelToken* cancel) {
    if (!(params.contrast >= 0.0f) || !std::isfinite(params.contrast))
        throw Error("density: contrast must be >= 0, got " + std::to_string(params.contrast));
    if (!(params.randomness >= 0.0f && params.randomness <= 1.0f))
        throw Error("density: randomness must be in [0, 1], got " +
                    std::to_string(params.randomness));
    Image img = fractalNoiseImage(width, height, params.scale, params.fractal, seed, cancel);
    img.setChannelName(0, "density");
    const float amplitude = fractalAmplitude(params.fractal);
    const float invA = amplitude > 0.0f ? 1.0f / amplitude : 0.0f;
    // m = offset + slope · f, folded into one multiply-add per texel.
    const float slope = params.fractal.turbulence ? invA : 0.5f * invA;
    const float offset = params.fractal.turbulence ? 0.0f : 0.5f;
    const float contrast = params.contrast, randomness = params.randomness;
    parallelForRows(
        height,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float* row = img.row(0, y);
                for (int x = 0; x < width; ++x) {
                    const float m = offset + slope * row[x];
                    const float c = std::clamp(0.5f + contrast * (m - 0.5f), 0.0f, 1.0f);
                    row[x] = 0.5f + randomness * (c - 0.5f);
                }
            }
        },
        cancel, 32);
    return img;
}

Image densityFromImage(const Image& image, int channel, bool invert, const CancelToken* cancel) {
    if (image.empty()) throw Error("density: the input image is empty");
    if (channel < 0 || channel >= image.channelCount())
        throw Error("density: channel " + std::to_string(channel) +
                    " does not exist (the image has " + std::to_string(image.channelCount()) + ")");
    const int w = image.width(), h = image.height();
    const float* src = image.channel(channel);
    // Min/max are order independent, so per-row partials combined in row order stay exact.
    std::vector<float> rowMin(static_cast<size_t>(h)), rowMax(static_cast<size_t>(h));
    parallelForRows(
        h,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float lo = std::numeric_limits<float>::infinity(), hi = -lo;
                const float* r = src + size_t(y) * w;
                for (int x = 0; x < w; ++x) {
                    const float v = std::isfinite(r[x]) ? r[x] : 0.0f;
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
                rowMin[size_t(y)] = lo;
                rowMax[size_t(y)] = hi;
            }
        },
        cancel, 32);
    const float lo = *std::min_element(rowMin.begin(), rowMin.end());
    const float hi = *std::max_element(rowMax.begin(), rowMax.end());
    Image out = Image::single(w, h, "density", 0.5f);
    if (!(hi > lo)) return out;
    const float scale = 1.0f / (hi - lo);
    parallelForRows(
        h,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const float* r = src + size_t(y) * w;
                float* o = out.row(0, y);
                for (int x = 0; x < w; ++x) {
                    const float v = std::isfinite(r[x]) ? r[x] : 0.0f;
                    const float d = std::clamp((v - lo) * scale, 0.0f, 1.0f);
                    o[x] = invert ? 1.0f - d : d;
                }
            }
        },
        cancel, 32);
    return out;
}

}  // namespace mg

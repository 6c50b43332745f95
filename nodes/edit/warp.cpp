#include "warp.h"

#include <cmath>
#include <string>

#include "graph/error.h"
#include "graph/hash.h"
#include "graph/parallel.h"
#include "nodes/edit/blend.h"
#include "nodes/edit/wrap_sample.h"
#include "nodes/procedural/perlin.h"

namespace mg {
namespace {

std::string sizeText(const Image& img) {
    return std::to_string(img.width()) + "x" + std::to_string(img.height());
}

}  // namespace

Image warpByField(const Image& in, const Image& fieldIn, float amount, bool resampleField,
                  const CancelToken* cancel) {
    if (!std::isfinite(amount)) throw Error("warp: amount must be finite");
    if (fieldIn.channelCount() < 2)
        throw Error("warp: the field needs 2 channels (dx, dy), it has " +
                    std::to_string(fieldIn.channelCount()));
    const int W = in.width(), H = in.height();
    Image resized;
    const Image* field = &fieldIn;
    if (fieldIn.width() != W || fieldIn.height() != H) {
        if (!resampleField)
            throw Error("warp: the field is " + sizeText(fieldIn) + " but the image is " +
                        sizeText(in) + " (sizes must match, or turn on 'resample')");
        resized = resampleWrapped(fieldIn, W, H, cancel);
        field = &resized;
    }
    const double sx = double(amount) * W, sy = double(amount) * H;
    const int C = in.channelCount();
    Image out(W, H, in.channelNames());
    parallelForRows(
        H,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const float* dx = field->row(0, y);
                const float* dy = field->row(1, y);
                for (int x = 0; x < W; ++x) {
                    const edit_detail::WrapTap tap =
                        edit_detail::wrapTap(x - sx * dx[x], y - sy * dy[x], W, H);
                    for (int c = 0; c < C; ++c)
                        out.at(x, y, c) = edit_detail::sampleTap(in.channel(c), W, tap);
                }
            }
        },
        cancel);
    return out;
}

Image noiseWarpField(int width, int height, const NoiseWarpParams& p, const CancelToken* cancel) {
    if (p.periods < 1) throw Error("warp: noise_scale must be >= 1, got " + std::to_string(p.periods));
    if (p.octaves < 1 || p.octaves > 8)
        throw Error("warp: octaves must be in 1..8, got " + std::to_string(p.octaves));
    FractalParams fractal;
    fractal.octaves = p.octaves;
    fractal.lacunarity = 2.0f;
    fractal.gain = 0.5f;
    const float scale = 1.0f / fractalAmplitude(fractal);
    // Two decorrelated seeds derived from the one seed: one field per axis.
    const uint64_t seedX = Hasher().add("warp.dx").add(uint64_t(p.seed)).value();
    const uint64_t seedY = Hasher().add("warp.dy").add(uint64_t(p.seed)).value();
    const Image nx = fractalNoiseImage(width, height, p.periods, fractal, seedX, cancel);
    const Image ny = fractalNoiseImage(width, height, p.periods, fractal, seedY, cancel);
    Image field(width, height, {"dx", "dy"});
    const size_t n = field.pixelCount();
    for (size_t i = 0; i < n; ++i) {
        field.channel(0)[i] = nx.channel(0)[i] * scale;
        field.channel(1)[i] = ny.channel(0)[i] * scale;
    }
    return field;
}

Image warpByNoise(const Image& in, const NoiseWarpParams& params, const CancelToken* cancel) {
    const Image field = noiseWarpField(in.width(), in.height(), params, cancel);
    return warpByField(in, field, params.amount, false, cancel);
}

}  // namespace mg

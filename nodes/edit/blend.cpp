#include "blend.h"

#include <cmath>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {
namespace {

std::string sizeText(const Image& img) {
    return std::to_string(img.width()) + "x" + std::to_string(img.height());
}

template <BlendMode M>
inline float op(float a, float b) {
    if constexpr (M == BlendMode::Add) return a + b;
    if constexpr (M == BlendMode::Subtract) return a - b;
    if constexpr (M == BlendMode::Multiply) return a * b;
    if constexpr (M == BlendMode::Max) return std::fmax(a, b);
    if constexpr (M == BlendMode::Min) return std::fmin(a, b);
    if constexpr (M == BlendMode::Lerp) return b;
    if constexpr (M == BlendMode::Screen) return 1.0f - (1.0f - a) * (1.0f - b);
    if constexpr (M == BlendMode::Overlay)
        return a < 0.5f ? 2.0f * a * b : 1.0f - 2.0f * (1.0f - a) * (1.0f - b);
    return b;
}

// One row: the mode is a template argument so the inner loop has no branch on it.
template <BlendMode M>
void blendRow(float* __restrict dst, const float* __restrict a, const float* __restrict b,
              const float* __restrict mask, float opacity, int n) {
    if (mask) {
        for (int x = 0; x < n; ++x) dst[x] = a[x] + (op<M>(a[x], b[x]) - a[x]) * (opacity * mask[x]);
    } else {
        for (int x = 0; x < n; ++x) dst[x] = a[x] + (op<M>(a[x], b[x]) - a[x]) * opacity;
    }
}

using RowFn = void (*)(float*, const float*, const float*, const float*, float, int);

RowFn rowFunction(BlendMode mode) {
    switch (mode) {
        case BlendMode::Add: return blendRow<BlendMode::Add>;
        case BlendMode::Subtract: return blendRow<BlendMode::Subtract>;
        case BlendMode::Multiply: return blendRow<BlendMode::Multiply>;
        case BlendMode::Max: return blendRow<BlendMode::Max>;
        case BlendMode::Min: return blendRow<BlendMode::Min>;
        case BlendMode::Lerp: return blendRow<BlendMode::Lerp>;
        case BlendMode::Screen: return blendRow<BlendMode::Screen>;
        case BlendMode::Overlay: return blendRow<BlendMode::Overlay>;
    }
    return blendRow<BlendMode::Lerp>;
}

}  // namespace

const std::vector<std::string>& blendModeNames() {
    static const std::vector<std::string> names = {"add", "subtract", "multiply", "max",
                                                   "min", "lerp",     "screen",   "overlay"};
    return names;
}

BlendMode blendModeFromName(const std::string& name) {
    const auto& names = blendModeNames();
    for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return BlendMode(i);
    throw Error("unknown blend mode '" + name + "'");
}

float blendOp(BlendMode mode, float a, float b) {
    float out;
    rowFunction(mode)(&out, &a, &b, nullptr, 1.0f, 1);
    return out;
}

Image resampleWrapped(const Image& in, int width, int height, const CancelToken* cancel) {
    if (width == in.width() && height == in.height()) return in;
    Image out(width, height, in.channelNames());
    const double sx = double(in.width()) / width, sy = double(in.height()) / height;
    const int W = in.width(), H = in.height();
    parallelForRows(
        in.channelCount() * height,
        [&](int row0, int row1) {
            for (int row = row0; row < row1; ++row) {
                const int c = row / height, y = row % height;
                const double fy = (y + 0.5) * sy - 0.5;
                const double y0f = std::floor(fy);
                const float ty = float(fy - y0f);
                const int y0 = wrapIndex(int(y0f), H), y1 = y0 + 1 == H ? 0 : y0 + 1;
                const float* r0 = in.row(c, y0);
                const float* r1 = in.row(c, y1);
                float* dst = out.row(c, y);
                for (int x = 0; x < width; ++x) {
                    const double fx = (x + 0.5) * sx - 0.5;
                    const double x0f = std::floor(fx);
                    const float tx = float(fx - x0f);
                    const int x0 = wrapIndex(int(x0f), W), x1 = x0 + 1 == W ? 0 : x0 + 1;
                    const float top = r0[x0] + (r0[x1] - r0[x0]) * tx;
                    const float bottom = r1[x0] + (r1[x1] - r1[x0]) * tx;
                    dst[x] = top + (bottom - top) * ty;
                }
            }
        },
        cancel);
    return out;
}

Image blend(const Image& a, const Image& bIn, const Image* maskIn, const BlendOptions& options,
            const CancelToken* cancel) {
    if (!std::isfinite(options.opacity)) throw Error("blend: opacity must be finite");
    if (bIn.channelCount() != a.channelCount() && bIn.channelCount() != 1)
        throw Error("blend: input 'b' has " + std::to_string(bIn.channelCount()) +
                    " channels; it needs 1 or as many as input 'a' (" +
                    std::to_string(a.channelCount()) + ")");
    if (maskIn && maskIn->channelCount() != 1)
        throw Error("blend: the mask must have 1 channel, it has " +
                    std::to_string(maskIn->channelCount()));
    const auto checkSize = [&](const Image& img, const char* port) {
        if (options.resample || (img.width() == a.width() && img.height() == a.height())) return;
        throw Error(std::string("blend: input '") + port + "' is " + sizeText(img) +
                    " but input 'a' is " + sizeText(a) +
                    " (sizes must match, or turn on 'resample')");
    };
    checkSize(bIn, "b");
    if (maskIn) checkSize(*maskIn, "mask");
    // Resampled copies exist only when sizes differ and resampling was asked for.
    Image bResized, maskResized;
    const Image* b = &bIn;
    const Image* mask = maskIn;
    if (bIn.width() != a.width() || bIn.height() != a.height()) {
        bResized = resampleWrapped(bIn, a.width(), a.height(), cancel);
        b = &bResized;
    }
    if (mask && (mask->width() != a.width() || mask->height() != a.height())) {
        maskResized = resampleWrapped(*maskIn, a.width(), a.height(), cancel);
        mask = &maskResized;
    }

    const int W = a.width(), H = a.height();
    const RowFn rowFn = rowFunction(options.mode);
    Image out(W, H, a.channelNames());
    parallelForRows(
        a.channelCount() * H,
        [&](int row0, int row1) {
            for (int row = row0; row < row1; ++row) {
                const int c = row / H, y = row % H;
                const int cb = b->channelCount() == 1 ? 0 : c;
                rowFn(out.row(c, y), a.row(c, y), b->row(cb, y), mask ? mask->row(0, y) : nullptr,
                      options.opacity, W);
            }
        },
        cancel);
    return out;
}

}  // namespace mg

#include "normalize.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

Image normalizeRange(const Image& in, float low, float high, const CancelToken* cancel) {
    if (!std::isfinite(low) || !std::isfinite(high))
        throw Error("normalize: low and high must be finite");
    const int W = in.width(), H = in.height(), C = in.channelCount();

    // Per-row ranges first, then a serial reduction: min/max are exact, so the result does not
    // depend on how rows were shared between threads.
    std::vector<float> rowMin(static_cast<size_t>(C) * H), rowMax(static_cast<size_t>(C) * H);
    parallelForRows(
        C * H,
        [&](int row0, int row1) {
            for (int row = row0; row < row1; ++row) {
                const float* src = in.channel(0) + size_t(row) * W;
                float lo = std::numeric_limits<float>::infinity(), hi = -lo;
                for (int x = 0; x < W; ++x) {
                    const float v = src[x];
                    if (!std::isfinite(v)) continue;
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
                rowMin[size_t(row)] = lo;
                rowMax[size_t(row)] = hi;
            }
        },
        cancel);

    std::vector<double> rangeMin(static_cast<size_t>(C)), rangeWidth(static_cast<size_t>(C));
    for (int c = 0; c < C; ++c) {
        const auto first = size_t(c) * H, last = first + H;
        const float lo = *std::min_element(rowMin.begin() + first, rowMin.begin() + last);
        const float hi = *std::max_element(rowMax.begin() + first, rowMax.begin() + last);
        const bool flat = !(hi > lo);  // also true when no value was finite
        rangeMin[size_t(c)] = flat ? 0.0 : lo;
        rangeWidth[size_t(c)] = flat ? 0.0 : double(hi) - lo;
    }

    Image out(W, H, in.channelNames());
    parallelForRows(
        C * H,
        [&](int row0, int row1) {
            for (int row = row0; row < row1; ++row) {
                const int c = row / H;
                const double lo = rangeMin[size_t(c)], width = rangeWidth[size_t(c)];
                const double span = double(high) - low;
                const float* __restrict src = in.channel(0) + size_t(row) * W;
                float* __restrict dst = out.channel(0) + size_t(row) * W;
                for (int x = 0; x < W; ++x) {
                    const float v = src[x];
                    // In double, and dividing per texel, so min → low and max → high exactly.
                    if (!std::isfinite(v)) dst[x] = v;
                    else if (width == 0.0) dst[x] = low;
                    else dst[x] = float(low + (double(v) - lo) * span / width);
                }
            }
        },
        cancel);
    return out;
}

}  // namespace mg

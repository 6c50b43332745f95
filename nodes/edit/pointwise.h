#pragma once
// Shared loop of the per-texel edits (levels, invert, ...): applies f to every value of every
// channel, row-parallel, keeping the channel names. Internal to nodes/edit.
#include "graph/image.h"
#include "graph/parallel.h"

namespace mg::edit_detail {

template <typename F>
Image mapValues(const Image& in, const CancelToken* cancel, F f) {
    Image out(in.width(), in.height(), in.channelNames());
    const int W = in.width(), H = in.height();
    parallelForRows(
        in.channelCount() * H,
        [&](int row0, int row1) {
            const float* __restrict src = in.channel(0) + size_t(row0) * W;
            float* __restrict dst = out.channel(0) + size_t(row0) * W;
            const size_t n = size_t(row1 - row0) * W;
            for (size_t i = 0; i < n; ++i) dst[i] = f(src[i]);
        },
        cancel, 16);
    return out;
}

}  // namespace mg::edit_detail

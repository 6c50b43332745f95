#include "nodes/synthesis/synthesized_btf.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "graph/error.h"
#include "graph/hash.h"

namespace mg {

SynthesizedBtf::SynthesizedBtf(CoordMapPtr coords, BtfPtr source)
    : coords_(std::move(coords)), source_(std::move(source)) {
    if (!coords_ || !source_) throw Error("synthesized BTF: missing coordinates or source");
    if (coords_->sourceWidth() != source_->width() ||
        coords_->sourceHeight() != source_->height())
        throw Error("synthesized BTF: the coordinate map indexes a " +
                    std::to_string(coords_->sourceWidth()) + "x" +
                    std::to_string(coords_->sourceHeight()) + " source but the BTF is " +
                    std::to_string(source_->width()) + "x" + std::to_string(source_->height()));
    width_ = coords_->width();
    height_ = coords_->height();
    const size_t n = size_t(width_) * height_;
    sourceX_.resize(n);
    sourceY_.resize(n);
    for (size_t i = 0; i < n; ++i) {
        sourceX_[i] = wrapIndex(int(std::lround(coords_->uPlane()[i])), source_->width());
        sourceY_[i] = wrapIndex(int(std::lround(coords_->vPlane()[i])), source_->height());
    }
}

void SynthesizedBtf::blend(const int* x, const int* y, int n, const DirectionBlend& b,
                           glm::vec3* out) const {
    constexpr int kChunk = 256;
    int sx[kChunk], sy[kChunk];
    for (int i0 = 0; i0 < n; i0 += kChunk) {
        const int m = std::min(kChunk, n - i0);
        for (int j = 0; j < m; ++j) {
            const size_t t = texelIndex(x[i0 + j], y[i0 + j]);
            sx[j] = sourceX_[t];
            sy[j] = sourceY_[t];
        }
        source_->blend(sx, sy, m, b, out + i0);
    }
}

size_t SynthesizedBtf::memoryBytes() const {
    // The source is shared with (and counted by) the node that produced it.
    return sizeof(*this) + coords_->memoryBytes() + 2 * sourceX_.size() * sizeof(int32_t);
}

uint64_t SynthesizedBtf::contentHash() const {
    return Hasher()
        .add("SynthesizedBtf")
        .add(coords_->contentHash())
        .add(source_->contentHash())
        .value();
}

}  // namespace mg

#pragma once
// A synthesized BTF as a view (DESIGN §1): coordinate map + source BTF, no copy of the data.
// value(x, y, l, v) = source.value(u(x, y), v(x, y), l, v), with (x, y) wrapping on the target
// torus. The angular sampling is the source's.
#include <cstdint>
#include <vector>

#include "graph/btf.h"
#include "graph/coord_map.h"
#include "graph/image.h"  // wrapIndex

namespace mg {

class SynthesizedBtf final : public Btf {
public:
    // Throws mg::Error when the map does not index a source of the BTF's size.
    SynthesizedBtf(CoordMapPtr coords, BtfPtr source);

    int width() const override { return width_; }
    int height() const override { return height_; }
    const AngularSampling& lights() const override { return source_->lights(); }
    const AngularSampling& views() const override { return source_->views(); }
    glm::vec3 value(int x, int y, int light, int view) const override {
        const size_t i = texelIndex(x, y);
        return source_->value(sourceX_[i], sourceY_[i], light, view);
    }
    // The source's blend at the mapped texels, one call into the source per chunk of texels.
    void blend(const int* x, const int* y, int n, const DirectionBlend& b,
               glm::vec3* out) const override;
    size_t memoryBytes() const override;
    uint64_t contentHash() const override;

    const CoordMap& coords() const { return *coords_; }
    const Btf& source() const { return *source_; }

private:
    // Index of target texel (x, y), wrapped on the torus (a division only outside it).
    size_t texelIndex(int x, int y) const {
        if (x >= 0 && x < width_ && y >= 0 && y < height_) return size_t(y) * width_ + x;
        return size_t(wrapIndex(y, height_)) * width_ + size_t(wrapIndex(x, width_));
    }
    CoordMapPtr coords_;
    BtfPtr source_;
    int width_, height_;
    std::vector<int32_t> sourceX_, sourceY_;  // rounded, wrapped source texels
};

}  // namespace mg

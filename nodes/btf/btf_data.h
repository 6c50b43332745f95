#pragma once
// In-memory BTF with half-float RGB storage, and helpers every Btf implementation shares:
// angular interpolation (sample), slices (one light/view pair as an image), nearest directions.
//
// Layout (also the .mgbtf payload layout): texel-major, then view, then light, then RGB:
//   offset(x, y, l, v) = (((y * W + x) * nViews + v) * nLights + l) * 3
// so one texel's whole ABRDF (all lights × views) is contiguous, with the light index fastest
// (the same row order as UBO2014's U matrix, v * nLights + l).
#include <Imath/half.h>
#include <glm/vec3.hpp>
#include <memory>
#include <vector>

#include "graph/btf.h"
#include "graph/cancel.h"
#include "graph/image.h"
#include "nodes/btf/angular_sampling.h"

namespace mg {

inline size_t abrdfValueCount(size_t lights, size_t views) { return lights * views * 3; }

class BtfData final : public Btf {
public:
    BtfData(int width, int height, AngularSampling lights, AngularSampling views);

    int width() const override { return width_; }
    int height() const override { return height_; }
    const AngularSampling& lights() const override { return lights_; }
    const AngularSampling& views() const override { return views_; }
    glm::vec3 value(int x, int y, int light, int view) const override;
    void blend(const int* x, const int* y, int n, const DirectionBlend& b,
               glm::vec3* out) const override;
    size_t memoryBytes() const override;
    uint64_t contentHash() const override;

    void set(int x, int y, int light, int view, const glm::vec3& rgb);
    // One texel's ABRDF: nViews × nLights × RGB halves (light fastest).
    half* abrdf(int x, int y) { return values_.data() + texelOffset(x, y); }
    const half* abrdf(int x, int y) const { return values_.data() + texelOffset(x, y); }
    const std::vector<half>& values() const { return values_; }
    std::vector<half>& values() { return values_; }

private:
    // Offset of (light, view)'s RGB within a texel's ABRDF.
    size_t pairOffset(int light, int view) const {
        return (size_t(view) * lights_.directions.size() + light) * 3;
    }
    size_t texelOffset(int x, int y) const {
        return (size_t(y) * width_ + x) * abrdfValueCount(lights_.directions.size(),
                                                          views_.directions.size());
    }
    int width_, height_;
    AngularSampling lights_, views_;
    std::vector<half> values_;
};

// Angular interpolation for any Btf: 3 light weights × 3 view weights = 9 sampled values.
// Holds the triangulations (built once) and a reference to the Btf, which must outlive it.
class BtfInterpolator {
public:
    explicit BtfInterpolator(const Btf& btf);
    // Texel (x, y) wraps; wi (towards the light) and wo (towards the viewer) are unit vectors in
    // the tangent frame; below-horizon directions are clamped to the horizon.
    glm::vec3 sample(int x, int y, const glm::vec3& wi, const glm::vec3& wo) const;
    const HemisphereTriangulation& lightTriangulation() const { return lightTri_; }
    const HemisphereTriangulation& viewTriangulation() const { return *viewTri_; }

private:
    const Btf& btf_;
    HemisphereTriangulation lightTri_;
    std::unique_ptr<HemisphereTriangulation> ownViewTri_;
    const HemisphereTriangulation* viewTri_;
};

// The spatial image (channels R, G, B) for one light/view direction pair, interpolated.
Image btfSlice(const Btf& btf, const glm::vec3& wi, const glm::vec3& wo);
// The image for the sampled directions closest to frontal light and frontal view (no
// interpolation): the preview every BTF source shows.
Image btfFrontalImage(const Btf& btf);
// The blend of direction pairs at every texel × `scale`, as an RGB image (Btf::blend a row at a
// time, in parallel).
Image blendedBtfImage(const Btf& btf, const DirectionBlend& blend, float scale,
                      const CancelToken* cancel = nullptr);
// Index of the sampled direction closest to `dir`.
int nearestDirection(const AngularSampling& sampling, const glm::vec3& dir);
// Content hash of any Btf from its sizes, directions and values (slow for large BTFs).
uint64_t hashBtfContent(const Btf& btf);

}  // namespace mg

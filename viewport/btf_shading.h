#pragma once
// BTF shading for the viewport, written once in C++ (here: the CPU renderer and the reference
// for tests) and once in GLSL (btf_material.cpp), step by step the same. No GL in this file.
//
// Per shaded point (uv already tiled, frame T/B/N orthonormal, light L and eye in world space):
//   1. light and view into the tangent frame: wi = (L·T, L·B, L·N), wo likewise (the BTF's
//      local frame: x along +u, y along +v, z the surface normal);
//   2. barycentric direction weights from a lookup table over the projected disk
//      (DirectionLookup): 3 light indices + weights, 3 view indices + weights;
//   3. spatial: uv → the four target texels around it (bilinear, wrapped) → through the
//      coordinate map (synthesized views) to source texels;
//   4. the ABRDF values of the 3 × 3 direction pairs, reconstructed from the model (raw half
//      values for small BTFs, else a per-material PCA built on load), blended;
//   5. radiance = E_light · horizon(N·L) · value + hemisphereAmbient(N) · ambient(wo), where
//      ambient(wo) = Σ_l Ω_l value(l, wo) is the ABRDF integrated over the light hemisphere
//      (Ω_l = ∫ w_l(ω) dω, the solid angle each sampled light stands for under the same
//      barycentric interpolation): the reflection of a uniform sky of radiance 1. It is stored
//      as one extra light column per view, so it costs 3 lookups, not L.
// Values are the BTF's (radiance under unit irradiance, cosine included: acquire.h), so a
// light of irradiance E at normal incidence multiplies them by E.
//
// The comparison reference ("average BRDF + normal mapping", the paper's Fig. 6): the mean
// ABRDF over all texels of the (target) BTF, evaluated in the frame of the heightfield's
// normal: wi and wo are rotated by the minimal rotation that takes the tangent-space normal
// n = normalize(−k ∂h/∂x, −k ∂h/∂y, 1) to +z, then looked up as above.
#include <Imath/half.h>

#include <array>
#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <vector>

#include "graph/btf.h"
#include "graph/cancel.h"
#include "nodes/btf/angular_sampling.h"
#include "viewport/shading.h"

namespace mg {

// Width of the "flat" GPU textures: element i of a long array lives at texel
// (i mod 4096, i / 4096). The CPU uses the same arrays unpadded.
inline constexpr int kFlatTextureWidth = 4096;

// Projection of a tangent-frame direction to the unit disk, r = θ / 90°, in float: the
// GLSL btfProjectToDisk() line by line (projectToDisk() of angular_sampling.h in double).
glm::vec2 projectToDiskFloat(const glm::vec3& dir);

// Barycentric weights of the sampled directions through a size × size table over [-1,1]² of
// the projected disk. Each cell names an element — a Delaunay triangle of the sampling, or for
// cells outside the samples' convex hull the hull edge nearest the cell centre — and the
// element stores affine maps p ↦ (w1, w2) (w0 = 1 − w1 − w2), so the weights are exact
// barycentric coordinates of the query itself, not of the cell centre: exact (weight 1) at
// sampled directions and continuous across triangles. Negative weights (a query in a cell
// whose centre lies in the neighbouring triangle) are clamped to 0 and the rest renormalised.
class DirectionLookup {
public:
    static constexpr int kDefaultSize = 256;
    DirectionLookup() = default;
    explicit DirectionLookup(const AngularSampling& sampling, int size = kDefaultSize);

    int size() const { return size_; }
    int directionCount() const { return directionCount_; }
    int elementCount() const { return int(elements_.size() / 12); }
    DirectionWeights weights(const glm::vec3& dir) const;
    // size² element ids, row-major, row index from the projected y.
    const std::vector<int32_t>& cells() const { return cells_; }
    // 12 floats per element: (i0, i1, i2, 0), (a1, b1, c1, 0), (a2, b2, c2, 0) with
    // w_k = a_k p.x + b_k p.y + c_k.
    const std::vector<float>& elements() const { return elements_; }
    // Ω_l: the solid angle (steradians) of the upper hemisphere each direction stands for
    // under these weights (sums to 2π).
    const std::vector<float>& solidAngles() const { return solidAngles_; }

private:
    int size_ = 0, directionCount_ = 0;
    std::vector<int32_t> cells_;
    std::vector<float> elements_;
    std::vector<float> solidAngles_;
};

struct BtfModelOptions {
    // At most this many (texel, view, light column) RGB triples are kept as raw halves;
    // larger BTFs get the PCA model.
    size_t rawValueBudget = size_t(32) << 20;  // 256 MiB of RGBA16F texels on the GPU
    bool forcePca = false;
    int components = 32;        // PCA: the mean + (components − 1) eigen-ABRDFs; multiple of 4
    int pcaSampleTexels = 768;  // texels (evenly strided) the PCA basis and mean come from
    int lookupSize = DirectionLookup::kDefaultSize;
};

// What the renderers upload/evaluate for one BTF. Column index of a direction pair (view v,
// light column l, l = lightCount meaning the ambient column): pair = v · (lightCount + 1) + l.
struct BtfShadingModel {
    enum class Storage { Raw, Pca };
    Storage storage = Storage::Raw;
    int width = 0, height = 0;              // texel grid the uv addresses (a view's target)
    int sourceWidth = 0, sourceHeight = 0;  // texels the data is stored for
    int lightCount = 0, viewCount = 0;
    AngularSampling lightSampling, viewSampling;
    DirectionLookup lights, views;

    // Raw: (source texel · pairs + pair) · 3 + rgb.
    std::vector<half> raw;
    // Pca: components C (multiple of 4); component 0 is the mean with weight fixed at 1.
    int components = 0;
    std::vector<float> basis;    // (pair · 3 + rgb) · C + k
    std::vector<float> weights;  // source texel · C + k
    double pcaRelativeRmse = 0;  // ‖model − data‖ / ‖data‖ over the PCA's sample texels

    // Synthesized views: per target texel (row-major) the source texel index y · sW + x.
    // Empty: the identity (target = source).
    std::vector<int32_t> sourceTexel;
    // The comparison's mean ABRDF over the target texels: pair · 3 + rgb.
    std::vector<float> average;

    int lightColumns() const { return lightCount + 1; }
    int pairCount() const { return viewCount * lightColumns(); }
    size_t gpuBytes() const;
    std::string describe() const;  // "raw 16x16, 13x13 directions" / "pca C=16 ..."
};

// Builds the model of any Btf: a SynthesizedBtf (nodes/synthesis) becomes its coordinate map
// over the model of its source; any other Btf (file, in-memory, database blend) is read
// through Btf::value(). Throws mg::Error for an empty BTF or bad options; Cancelled.
// Deterministic for any thread count.
std::shared_ptr<const BtfShadingModel> buildBtfShadingModel(const Btf& btf,
                                                            const BtfModelOptions& options = {},
                                                            const CancelToken* cancel = nullptr);

// A model made directly from PCA tables (for benchmarks and tests that need a BTF of a size
// too large to acquire): weights and basis are filled with a smooth deterministic pattern.
std::shared_ptr<const BtfShadingModel> makeSyntheticPcaModel(int width, int height,
                                                             const AngularSampling& lights,
                                                             const AngularSampling& views,
                                                             int components);

// The comparison reference's normal map: a heightfield texture (shading.h) and its strength.
struct BtfReference {
    HeightfieldTexture height = makeHeightfieldTexture(nullptr);
    float bumpStrength = 1.0f;
};

// Model evaluation (what the GLSL does): the RGB of a pair, blended over the 4 bilinear
// texels around `uv` (tiled uv; wraps).
struct BtfTexelBlend {
    std::array<int32_t, 4> sourceTexel;
    std::array<float, 4> weight;
};
BtfTexelBlend btfTexelBlend(const BtfShadingModel& model, glm::vec2 uv);
// Σ over the 3 × 3 weighted pairs of the blend (plus, in `ambient`, the 3 ambient columns).
glm::vec3 evaluateBtfModel(const BtfShadingModel& model, const BtfTexelBlend& blend,
                           const DirectionWeights& light, const DirectionWeights& view,
                           glm::vec3* ambient);

// Scene-linear radiance towards `eye` (steps 1–5 above). `reference` selects the comparison's
// "average BRDF + normal mapping" (then `ref` must be given).
glm::vec3 shadeBtf(const BtfShadingModel& model, const BtfReference* ref, bool reference,
                   const LightSettings& light, const SurfacePoint& point, const glm::vec3& eye);

// The horizon fade both shading paths apply to direct light: clamp(8 z + 0.5, 0, 1).
inline float horizonFade(float cosine) {
    const float f = cosine * 8.0f + 0.5f;
    return f < 0.0f ? 0.0f : (f > 1.0f ? 1.0f : f);
}

}  // namespace mg

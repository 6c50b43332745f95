#pragma once
// Baselines for the constraint synthesis (issue 5; paper §4.5, Fig. 6), in the same code base so
// that the transfer experiment compares like with like:
//   (a) height-only constraint synthesis: the same pipeline (appearance-space PCA, k-coherence,
//       LH05 synthesis) with the 1-channel feature image "height" instead of the 29 channels;
//   (b) average BRDF + normal mapping: the source's spatially averaged ABRDF, evaluated per
//       target texel in the tangent frame tilted by the target's normal (NormalMappedBtf);
//   (c) unconstrained synthesis: the same pipeline with guidance 0 (coherence only; the target
//       only gives the size).
// Every result is a Btf *view*: (a), (c) a SynthesizedBtf (coordinate map + source), (b) a
// normal map + one averaged ABRDF. Nothing copies the source's data.
#include <memory>
#include <vector>

#include "graph/btf.h"
#include "graph/cancel.h"
#include "graph/image.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/synthesis/synthesis_pipeline.h"
#include "nodes/synthesis/synthesized_btf.h"

namespace mg {

// A synthesis result and its BTF view.
struct SynthesizedBaseline {
    ConstraintSynthesisOutput synthesis;  // coords, guidance error, target appearance
    std::shared_ptr<const SynthesizedBtf> btf;
};

// The full method (29-channel features computed from the heights with options.features), for
// symmetry with the baselines.
SynthesizedBaseline fullFeatureSynthesis(const BtfPtr& source, const Image& sourceHeight,
                                         const Image& targetHeight,
                                         const ConstraintSynthesisOptions& options,
                                         const CancelToken* cancel = nullptr);

// (a) Features = the height alone (channel 0 of each heightfield, named "height"); weights,
// window, dims, precompute and synthesis parameters from `options`.
SynthesizedBaseline heightOnlySynthesis(const BtfPtr& source, const Image& sourceHeight,
                                        const Image& targetHeight,
                                        const ConstraintSynthesisOptions& options,
                                        const CancelToken* cancel = nullptr);

// (c) options.synthesis.guidance forced to 0. The guidance error is still measured against
// the target's (full-feature) appearance, so it is comparable with fullFeatureSynthesis's.
SynthesizedBaseline unconstrainedSynthesis(const BtfPtr& source, const Image& sourceHeight,
                                           const Image& targetHeight,
                                           const ConstraintSynthesisOptions& options,
                                           const CancelToken* cancel = nullptr);

// The spatial mean of a BTF's ABRDF: for every sampled (light, view) pair the mean RGB over
// all texels (accumulated in double, deterministic). values[(v * nLights + l) * 3 + c].
struct AverageAbrdf {
    AngularSampling lights, views;
    std::vector<float> values;
    glm::vec3 value(int light, int view) const {
        const size_t i = (size_t(view) * lights.directions.size() + size_t(light)) * 3;
        return {values[i], values[i + 1], values[i + 2]};
    }
};

AverageAbrdf averageAbrdf(const Btf& btf, const CancelToken* cancel = nullptr);

// Unit normals of a heightfield scaled by `scale` (texels of height per unit), by central
// differences on the torus — the convention of btf.acquire and features.mesostructure:
// n ∝ (−(h(x+1)−h(x−1))/2, −(h(y+1)−h(y−1))/2, 1) · with h = height × scale.
// A 3-channel image "normal.x", "normal.y", "normal.z".
Image heightfieldNormals(const Image& height, float scale);

// The minimal-rotation tangent frame of unit normal n (n.z > 0): the rotation R about the axis
// z × n that takes z to n; t = R·x, b = R·y. Exactly (x, y, z) for n = z.
struct TiltedFrame {
    glm::vec3 t, b, n;
    explicit TiltedFrame(const glm::vec3& n);
    glm::vec3 toLocal(const glm::vec3& w) const;  // (t·w, b·w, n·w)
};

// (b) Average BRDF + normal mapping (paper Fig. 6). value(x, y, l, v): with n the target normal
// at (x, y) and (wi, wo) the sampled light/view directions l, v (in the flat tangent frame),
//   wi' = R⁻¹ wi, wo' = R⁻¹ wo   (R: the minimal rotation z → n, TiltedFrame)
//   value = 0                                  if wi'.z ≤ 0 (light behind the tilted facet)
//   value = Σ_{i,j} α_i(wi') β_j(wo') A(l_i, v_j)  otherwise,
// with A the average ABRDF and α, β the barycentric weights of the light and view Delaunay
// triangulations (HemisphereTriangulation: 3 × 3 samples, as BtfInterpolator; a view below the
// tilted horizon, or beyond the outermost sampled ring, takes the nearest point of the hull).
// The stored ABRDF includes the light's cosine relative to the flat mean surface; evaluated at
// wi' that cosine becomes n·wi, the facet's own: normal mapping's shading, no shadows, no
// masking, no parallax. Angular sampling: the average's (the source's).
class NormalMappedBtf final : public Btf {
public:
    // Throws mg::Error when `normals` lacks 3 channels or the average is empty.
    NormalMappedBtf(std::shared_ptr<const AverageAbrdf> average, Image normals);

    int width() const override { return normals_.width(); }
    int height() const override { return normals_.height(); }
    const AngularSampling& lights() const override { return average_->lights; }
    const AngularSampling& views() const override { return average_->views; }
    glm::vec3 value(int x, int y, int light, int view) const override;
    size_t memoryBytes() const override;
    uint64_t contentHash() const override;

    // The same evaluation for arbitrary directions (flat tangent frame).
    glm::vec3 evaluate(int x, int y, const glm::vec3& wi, const glm::vec3& wo) const;
    const AverageAbrdf& average() const { return *average_; }

private:
    std::shared_ptr<const AverageAbrdf> average_;
    Image normals_;
    HemisphereTriangulation lightTri_, viewTri_;
};

// (b) from a source BTF and a target heightfield (normals of height × scale).
std::shared_ptr<const NormalMappedBtf> normalMappedBtf(const Btf& source, const Image& targetHeight,
                                                       float scale,
                                                       const CancelToken* cancel = nullptr);

}  // namespace mg

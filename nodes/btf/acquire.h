#pragma once
// Synthetic BTF acquisition: renders a tiling heightfield + albedo + BRDF (Lambert or
// Lambert + GGX microfacet) under every sampled (light, view) pair, the way a gonioreflectometer
// photographs a material sample.
//
// Radiometric convention (also what measured Bonn/UTIA image sets hold): the stored value is the
// radiance leaving towards the viewer when a distant light delivers unit irradiance to a plane
// facing it, i.e. value = f_r(wi, wo) · max(0, n·wi) · shadow, the cosine INCLUDED. A flat
// Lambertian sample of albedo ρ under a frontal light therefore stores ρ/π for every view.
//
// Geometry: the heightfield is in texels of height, scaled by `depth`; texel (x, y) is the point
// where the view ray crosses the mean-height plane above (x, y). The ray is marched through the
// (wrapped) heightfield to the visible point (parallax and masking: one "looks into holes"),
// which is shaded with the bilinearly interpolated normal and albedo there and marched towards
// the light for self-shadowing. One optional bounce of diffuse inter-reflection.
#include <glm/vec3.hpp>

#include "graph/btf.h"
#include "graph/cancel.h"
#include "graph/image.h"
#include "nodes/btf/btf_data.h"

namespace mg {

enum class BrdfModel { Lambert, Ggx };

struct BrdfParams {
    BrdfModel model = BrdfModel::Ggx;
    float roughness = 0.4f;  // perceptual; GGX α = roughness²
    float specular = 0.04f;  // Fresnel reflectance at normal incidence (F0), scaled by tint
    glm::vec3 tint{1.0f};    // colour of the specular lobe
};

// f_r(wi, wo) for surface normal n (all unit vectors, same frame), without the cosine:
// Lambert albedo/π, plus for GGX the microfacet term D·G·F / (4 (n·wi)(n·wo)) with the GGX
// distribution, height-correlated Smith masking-shadowing and Schlick's Fresnel.
// Zero when wi or wo lies below the surface (n·w ≤ 0).
glm::vec3 evaluateBrdf(const BrdfParams& brdf, const glm::vec3& albedo, const glm::vec3& n,
                       const glm::vec3& wi, const glm::vec3& wo);

struct AcquireParams {
    BrdfParams brdf;
    float depth = 1.0f;               // height scale: heightfield values × depth = texels
    glm::vec3 albedo{0.8f};           // used when no albedo image is given
    bool shadows = true;              // march towards the light
    bool interreflection = false;     // one bounce of diffuse light (16 gather rays per texel)
};

// Height: a 1-channel image (channel 0 is used). Albedo: null, or an image of the same size
// with 3 channels (RGB) or 1 (grey). Throws mg::Error for bad inputs, Cancelled when cancelled.
// Deterministic for any thread count.
BtfData acquireBtf(const Image& height, const Image* albedo, const AcquireParams& params,
                   const AngularSampling& lights, const AngularSampling& views,
                   const CancelToken* cancel = nullptr, const ProgressFn& progress = {});

}  // namespace mg

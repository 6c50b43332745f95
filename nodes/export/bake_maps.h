#pragma once
// Baking a BTF into the maps renderers without BTF support understand: height, normal,
// average albedo and a roughness estimate (docs/export.md, "Baked maps").
//
// Height and normal: meso-structure reconstruction (nodes/btf/reconstruct.h: photometric
// stereo at the frontal view, Frankot–Chellappa integration).
//
// Roughness, per texel, from the width of the ABRDF's specular lobe. On the luminance
// Y(l, v) over the direction pairs with θ_light, θ_view ≤ 65° (grazing pairs are dominated
// by masking, shadowing and Fresnel), fit Y ≈ a · cosθ_l / π + s · m_r(l, v) with
// a, s ≥ 0 by linear least squares for each candidate perceptual roughness r on a grid
// (0.05, 0.10, ..., 1.0; 20 values), where m_r = D(h·z) G2(wi, wo) F(wi·h) / (4 cos θ_v) is
// the shape of a GGX microfacet lobe once the BTF's cosine is included (α = r², height-
// correlated Smith G2, Schlick F with F0 = 0.04; the scale s absorbs the real F0).
// The r with the smallest residual is the estimate; a texel whose fitted lobe carries less
// than 2 % of the fitted reflectance (s Σ m_r < 0.02 (a Σ cos/π + s Σ m_r)) is matte: 1.
//
// Albedo, per texel and RGB channel: the Lambert fit per view — ρ_v = π Σ_l (value − s_c m_r)
// cosθ_l / Σ_l cos²θ_l over the kept lights, with the lobe of the chosen r refitted per
// channel and removed — averaged over the kept views, clamped to [0, 1].
#include "graph/btf.h"
#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

struct BakeParams {
    int size = 0;                   // output size (N × N, wrap-bilinear resampling); 0: the BTF's
    float maxThetaDegrees = 65.0f;  // direction pairs used by the roughness and albedo fits
};

struct BakedMaps {
    Image height;     // "height", texels (mean zero)
    Image normal;     // "normal.x", "normal.y", "normal.z": unit, tangent frame, z up, +y = +v
    Image albedo;     // "R", "G", "B": linear
    Image roughness;  // "roughness": perceptual, GGX α = roughness²
};

// Throws mg::Error for an empty BTF or bad parameters; Cancelled. Deterministic.
BakedMaps bakeBtfMaps(const Btf& btf, const BakeParams& params = {},
                      const CancelToken* cancel = nullptr, const ProgressFn& progress = {});

// Per-texel roughness and albedo alone (no reconstruction), at the BTF's size.
void estimateRoughnessAndAlbedo(const Btf& btf, float maxThetaDegrees, Image& roughness,
                                Image& albedo, const CancelToken* cancel = nullptr);

// Maps of a plain heightfield (heights in texels): height and normals from wrapped central
// differences scaled by `bumpStrength` (the viewport's heightfield preview convention).
BakedMaps bakeHeightfieldMaps(const Image& height, float bumpStrength, int size = 0);

// Wrap-bilinear resampling of every channel to size × size (the image if it already is).
Image resampleWrapped(const Image& image, int size);

}  // namespace mg

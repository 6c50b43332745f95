#pragma once
// Meso-structure reconstruction from a BTF (paper §4.1): photometric stereo over the lights
// at the frontal view, then Frankot–Chellappa integration of the normals on the torus.
//
// Photometric stereo. A BTF value is radiance under unit irradiance, cosine included
// (acquire.h), so a Lambertian texel stores I_l = (ρ/π) · max(0, n·L_l). Per texel, on the
// luminance Y = 0.2126 R + 0.7152 G + 0.0722 B, b = (ρ/π) n is the least-squares solution of
// I_l = b·L_l over the kept lights. Which lights are kept (robustness):
//   1. trimmed start: the lowest `rejectLow` fraction of the texel's values (cast and attached
//      shadows) and the highest `rejectHigh` fraction (specular highlights) are discarded, and
//      so is every value below `rejectDark` × the brightest kept one (a shadowed sample only
//      says b·L ≤ 0 and would pull the fit towards it) unless fewer than 3 would remain;
//   2. `refineIterations` re-selections from the current estimate b: keep every light with
//      n̂·L_l ≥ 0.05 (not in attached shadow) whose value lies within [0.5, 1.5] × b·L_l (not
//      in a cast shadow, not on a highlight); a selection with fewer than 3 lights keeps the
//      previous one.
// n = b/|b|; albedo per RGB channel ρ_c = π Σ I_c (n·L) / Σ (n·L)² over the kept lights.
//
// Integration. Gradients p = ∂z/∂x = −n_x/n_z, q = ∂z/∂y = −n_y/n_z (n_z clamped to ≥ 0.1,
// slopes ≤ 10); Frankot–Chellappa projects them on the integrable periodic surfaces:
//   Z(ω) = −i (ω_x P + ω_y Q) / (ω_x² + ω_y²),  Z(0) = 0  (mean zero),
// with the spectral (continuous) frequencies ω = 2πk/N and no derivative at the Nyquist
// frequency (a sampled Nyquist cosine has none). Heights are in texels.
#include "graph/btf.h"
#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

enum class HeightNormalisation {
    None,       // texels × heightScale, mean zero
    UnitRange,  // affinely mapped to [0, 1] (a flat result is 0 everywhere)
};

struct ReconstructParams {
    float rejectLow = 0.2f;    // fraction of each texel's lowest values discarded, [0, 0.9)
    float rejectHigh = 0.1f;   // fraction of each texel's highest values discarded, [0, 0.9)
    float rejectDark = 0.03f;  // values below this × the brightest kept one are shadows, [0, 1)
    int refineIterations = 2;  // shadow/highlight-aware re-selections after the trimmed start
    float heightScale = 1.0f;  // multiplies the integrated height (texels)
    HeightNormalisation normalisation = HeightNormalisation::None;
};

struct MesostructureReconstruction {
    Image height;   // 1 channel "height"
    Image normals;  // "normal.x", "normal.y", "normal.z" (unit, z up, the BTF's tangent frame)
    Image albedo;   // "R", "G", "B": Lambertian albedo ρ
    int view = 0;   // index of the view used (the one closest to frontal)
};

// Throws mg::Error (naming the parameter) for bad parameters or a BTF with fewer than 3 lights
// above the horizon; Cancelled when cancelled. Deterministic for any thread count.
MesostructureReconstruction reconstructMesostructure(const Btf& btf, const ReconstructParams& p,
                                                     const CancelToken* cancel = nullptr,
                                                     const ProgressFn& progress = {});

// Frankot–Chellappa: the periodic, mean-zero z (w × h, row-major) whose gradient is closest
// in L² to (p, q) = (∂z/∂x, ∂z/∂y), both row-major w × h. FFTW, single precision.
std::vector<float> integrateGradientsFrankotChellappa(const std::vector<float>& p,
                                                      const std::vector<float>& q, int w, int h);

// Integrates a unit-normal image (channels 0..2 = x, y, z) as described above.
Image integrateNormals(const Image& normals);

}  // namespace mg

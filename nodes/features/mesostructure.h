#pragma once
// Meso-structure features of a heightfield (paper §4.2): 29 channels per texel —
//   "height"                       the input height (unscaled)
//   "normal.x", "normal.y", "normal.z"   unit normal of the scaled heightfield (central
//                                  differences, z up, tangent frame as the BTF's)
//   "occ.sh00" ... "occ.sh24"      view-dependent visibility V(ω) (1 where the sky is seen in
//                                  direction ω, 0 where the heightfield blocks it or ω is
//                                  below the horizon) projected on real spherical harmonics
//                                  l = 0..4: coefficient j = l(l+1)+m, c_j = ∫_S² V Y_j dω.
// Visibility comes from horizon angles over N azimuths found by line sweeps with a convex-hull
// stack (Timonen & Westerholm 2010) on the torus; the projection of the horizon-bounded
// visibility separates into analytic azimuth integrals and tabulated polar integrals.
// A flat field sees the whole upper hemisphere: c00 = √π, c10 = √(3π)/2, c30 = −√(7π)/8, all
// other coefficients 0.
#include <array>
#include <string>
#include <vector>

#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

inline constexpr int kShCoefficients = 25;  // l = 0..4
inline constexpr int kMesostructureChannels = 4 + kShCoefficients;

// Real SH without the Condon–Shortley phase: Y_l^m = √2 K_l^m P_l^m(cosθ) cos(mφ) (m > 0),
// √2 K_l^|m| P_l^|m|(cosθ) sin(|m|φ) (m < 0), K_l^0 P_l(cosθ) (m = 0),
// K_l^m = √((2l+1)/(4π) (l−m)!/(l+m)!). So Y_1^{-1} ∝ y, Y_1^0 ∝ z, Y_1^1 ∝ x.
std::array<float, kShCoefficients> evalRealSh(float x, float y, float z);

struct MesostructureParams {
    int azimuths = 32;   // horizon directions (sectors of 360°/N)
    float scale = 1.0f;  // height × scale = texels of height (for normals and occlusion)
};

std::vector<std::string> mesostructureChannelNames();

// Horizon elevation slopes tan(α) ≥ 0 of the scaled heightfield for azimuth φ_k = 2πk/N:
// result[k * W * H + y * W + x]. Exposed for tests.
std::vector<float> computeHorizonSlopes(const Image& height, const MesostructureParams& params,
                                        const CancelToken* cancel = nullptr);

// The 29-channel feature image (channel 0 of `height` is used). Deterministic for any thread
// count; throws mg::Error for bad parameters, Cancelled when cancelled.
Image computeMesostructureFeatures(const Image& height, const MesostructureParams& params,
                                   const CancelToken* cancel = nullptr,
                                   const ProgressFn& progress = {});

}  // namespace mg

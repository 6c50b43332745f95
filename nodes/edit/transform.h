#pragma once
// Transform: scale, rotate and offset an image about the tile centre, sampling with wrap-around
// (bilinear).
#include <glm/mat2x2.hpp>
#include <glm/vec2.hpp>

#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

struct TransformParams {
    glm::dvec2 scale{1.0, 1.0};  // content zoom per axis (0.5 = half size, the tile repeats)
    double rotationDegrees = 0.0;  // x axis towards +y: clockwise as displayed (y down)
    glm::dvec2 offset{0.0, 0.0};   // content moves by offset·(width, height)
    // A linear map keeps an image tileable only if, in tile units, it is an integer matrix
    // (it maps the torus onto itself: whole repeat counts, 90° turns, shears by whole tiles).
    // true: the map is snapped to the nearest such matrix, so the output always tiles;
    // false: the parameters are used exactly and seams appear when the map is not one of those.
    bool keepTiling = true;
};

// The inverse linear map actually used, in texel space: a content point at texel offset d
// from the centre lands at M⁻¹·d; output texel p samples the input at c + M·(p − c − offset).
// With keepTiling, M = N·round(N⁻¹·M₀·N)·N⁻¹ (N = diag(width, height)); a row that rounds to
// zero gets ±1 at its largest entry; a still singular result (zooming in cannot tile) falls
// back to the identity. Multiples of 90° use exact sines and cosines.
glm::dmat2 transformInverseMatrix(const TransformParams& params, int width, int height);

// out(p) = in(c + M·(p − c − offset·N)) in continuous texel coordinates (texel i covers
// [i, i+1), c = N/2), bilinear with wrap. Integer texel offsets, and 90° turns of square
// images, reproduce the input exactly (a roll / an index permutation). Shrinking does not
// prefilter (blur first against aliasing). Throws mg::Error for a zero or non-finite scale.
Image transformImage(const Image& in, const TransformParams& params,
                     const CancelToken* cancel = nullptr);

}  // namespace mg

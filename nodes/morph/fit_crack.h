#pragma once
// Fitting a crack pattern to a heightfield (paper §5.1.3, Fig. 9): cracks are low, so the cells
// are the basins of the negated, smoothed height (watershed.h); per cell the medial axis — the
// ridge of the distance to the cell border, taken as the cheapest path between the two most
// distant points of the cell's core {D ≥ coreFraction·max D} under a cost that keeps to high D —
// becomes a polyline, simplified with Ramer–Douglas–Peucker, unwrapped across the tile border.
// The result is a SiteSet whose Voronoi cracks (crack.voronoi) reproduce the measured ones.
#include "graph/cancel.h"
#include "graph/image.h"
#include "graph/site_set.h"

namespace mg {

struct FitCrackParams {
    float smoothing = 1.0f;     // σ of the Gaussian pre-blur, texels
    float minDepth = 0.15f;     // basin dynamic to keep a cell, × the smoothed height range
    float coreFraction = 0.75f;  // medial-axis core: texels with D ≥ this × the cell's max D
    float tolerance = 1.0f;     // RDP tolerance, texels
};

struct FitCrackResult {
    SiteSet sites;  // one site per cell, ids 1..count = the cell labels, depth 1
    Image cells;    // "cell_id": the label per texel, 0 on the one-texel watershed lines
};

// Channel 0 of `height` is used. Cells must be smaller than half the tile (unwrapping).
// Throws mg::Error for an empty image or a parameter out of range.
FitCrackResult fitCrackSites(const Image& height, const FitCrackParams& params,
                             const CancelToken* cancel = nullptr);

// Ramer–Douglas–Peucker: the vertices of `line` kept so that no dropped vertex lies farther
// than `tolerance` from the simplified polyline; the endpoints are always kept.
std::vector<glm::dvec2> simplifyPolyline(const std::vector<glm::dvec2>& line, double tolerance);

}  // namespace mg

namespace mg {

// Agreement of two crack masks of equal size (texels > 0.5 are crack): each is dilated by
// `radius` texels (Euclidean distance on the torus ≤ radius) and the result is
// |A ∩ B| / |A ∪ B| (1 when both are empty). Throws mg::Error for different sizes.
double dilatedMaskIoU(const Image& a, const Image& b, float radius);

}  // namespace mg

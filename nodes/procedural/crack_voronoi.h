#pragma once
// Voronoi crack pattern of polyline sites on the torus (paper §5.1, §5.1.1, Fig. 7): the
// generalized Voronoi diagram of the polylines, the distance of every texel to its border
// (the crack), and a heightfield with depth-dependent Gaussian crack profiles whose depth
// follows the distance between the centres of the two sites a crack separates.
// The formulas are written out in docs/procedural.md ("Voronoi cracks").
//
// Units: all lengths of the maps are in texels of the output (resolution × resolution);
// crack_width is a fraction of the mean site spacing s = resolution / sqrt(site count), and
// depth and bulge are multiples of the base crack half-width h0 = crack_width · s / 2, so a
// pattern looks the same at any resolution.
#include "graph/cancel.h"
#include "graph/image.h"
#include "graph/site_set.h"

namespace mg {

struct CrackParams {
    int resolution = 512;
    float crackWidth = 0.12f;      // full width of the crack mask at depth factor 1, × spacing
    float depth = 2.0f;            // crack depth at depth factor 1, × h0
    float depthVariation = 0.6f;   // 0: all cracks alike; 1: depth ∝ (centre distance)²
    float sharpness = 0.5f;        // profile exponent κ = 4^sharpness (0.5: Gaussian)
    float bulge = 1.0f;            // height of the cell domes, × h0
    bool pointSites = false;       // every site becomes its centroid: classic Worley cells
};

struct CrackMaps {
    Image height;         // "height": 0 = flat cell level, cracks below, domes above (texels)
    Image cellId;         // "cell_id": the id of the nearest site (−1 without sites)
    Image crackDistance;  // "distance": texels to the nearest Voronoi border (resolution if none)
    Image crackMask;      // "mask": 1 inside the crack, anti-aliased 1-texel edge
    Image occlusion;      // "occlusion": analytic ambient occlusion in [0,1]
};

// Throws mg::Error for a resolution below 8 or a site without (finite) vertices.
CrackMaps computeVoronoiCracks(const SiteSet& sites, const CrackParams& params,
                               const CancelToken* cancel = nullptr);

// The depth factor F of a crack between sites whose centres lie `centreDistance` apart
// (same unit as `meanSpacing`), each with its own depth attribute (Site::depth):
//   F = min(depthA, depthB) · ((1 − v) + v · min(centreDistance / meanSpacing, 2)²).
// The crack is depth · F · h0 deep and h0 · sqrt(F) half-wide.
float crackDepthFactor(float centreDistance, float meanSpacing, float depthVariation,
                       float siteDepthA, float siteDepthB);

}  // namespace mg

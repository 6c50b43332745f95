#pragma once
// Watershed segmentation on the torus by immersion (Roerdink & Meijster 2000, "The watershed
// transform: definitions, algorithms and parallelization strategies", §4 flooding; the
// union-find formulation of their §4.4 / Meijster & Roerdink 1998): texels are flooded in
// increasing order of the relief; a texel joins the basin of its processed 4-neighbours, and
// where two basins meet they stay apart only if both lie deeper than `minDynamic` below the
// meeting level (otherwise the shallower is merged into the deeper: the
// markers are the regional minima whose dynamic exceeds minDynamic, which suppresses
// over-segmentation by noise).
#include <cstdint>
#include <vector>

#include "graph/cancel.h"

namespace mg {

struct WatershedLabels {
    std::vector<int32_t> label;  // per texel, 1..count; basins numbered in scan order
    int count = 0;
};

// `relief` is width×height, row-major; NaNs count as +∞. Ties in the flooding order go by texel
// index, so the result is deterministic. Throws mg::Error on an empty grid.
WatershedLabels watershedTorus(int width, int height, const float* relief, float minDynamic,
                               const CancelToken* cancel = nullptr);

// Texels whose right or lower neighbour (wrapping) has another label: a one-texel-wide line
// between every pair of adjacent basins.
std::vector<uint8_t> watershedLines(int width, int height, const std::vector<int32_t>& label);

}  // namespace mg

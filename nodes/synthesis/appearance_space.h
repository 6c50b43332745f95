#pragma once
// Appearance space (Lefebvre & Hoppe 2006; paper §4.3): the neighbourhood of every texel of a
// multi-channel feature image (e.g. 5×5 texels × 29 channels = 725 numbers) is projected by PCA
// onto its D leading principal axes (default 8). The source defines the projection; a target
// feature image is projected with the same matrix so both live in one space.
//
// The same machinery projects neighbourhoods of an appearance image again (the compact runtime
// neighbourhoods of the synthesis), so it works on any planar Image and list of sample offsets.
// Nothing here knows what the channels mean.
//
// Exactness and determinism: neighbourhoods wrap on the torus, so the covariance of the
// neighbourhood vectors is block-Toeplitz, Cov[(o1,c1),(o2,c2)] = R_c1c2(o2 − o1), with R the
// wrapped cross-correlation of the centred channels. It is computed exactly from all texels as
// (lag, channel pair) dot products accumulated in double in a fixed order, then decomposed with
// Eigen's self-adjoint solver. Each eigenvector's sign is fixed so that its component of largest
// magnitude (first such index on ties) is positive.
#include <vector>

#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

struct Offset {
    int dx = 0, dy = 0;
    bool operator==(const Offset&) const = default;
};

// Offsets of a w×w window in raster order (dy outer, dx inner), centred: w = 3 → −1..1.
std::vector<Offset> windowOffsets(int window);

// A PCA projection of neighbourhood vectors x = [ weight_c · f_c(p + offset_o) ]_{o, c}
// (index o·C + c) onto `dims` axes: y_d = Σ_i basis[d·inputSize + i] (x_i − mean_i).
struct NeighbourhoodPca {
    int channels = 0;                   // C
    std::vector<Offset> offsets;        // in texels at spacing 1 (see projectNeighbourhoods)
    std::vector<float> channelWeights;  // C, applied before centring
    std::vector<float> channelMean;     // C, mean of the weighted channel (same for every offset)
    int dims = 0;                       // D
    std::vector<float> basis;           // D × inputSize, row-major
    std::vector<float> eigenvalues;     // D, variance along each axis, descending
    double totalVariance = 0;           // trace of the covariance

    int inputSize() const { return int(offsets.size()) * channels; }
    // Fraction of the variance the D axes keep.
    double keptVariance() const;
};

// Exact PCA of all (wrapped) neighbourhoods of `image`. `weights` is empty (all 1) or has one
// entry per channel. Offsets are multiplied by `spacing` (for Gaussian/box stacks). `dims` is
// clamped to the input size. Throws mg::Error for bad arguments, Cancelled when cancelled.
NeighbourhoodPca computeNeighbourhoodPca(const Image& image, const std::vector<Offset>& offsets,
                                         int dims, const std::vector<float>& weights = {},
                                         int spacing = 1, const CancelToken* cancel = nullptr);

// Projects every (wrapped) neighbourhood of `image` (same channel count as the PCA; offsets
// × spacing): a D-channel planar image named "app0", "app1", ... Row-parallel, deterministic.
Image projectNeighbourhoods(const NeighbourhoodPca& pca, const Image& image, int spacing = 1,
                            const CancelToken* cancel = nullptr);

// The feature-level appearance space of the paper: PCA of window×window neighbourhoods.
struct AppearanceSpaceParams {
    int window = 5;              // 3 or 5 (any odd size ≥ 1 works)
    int dims = 8;                // D
    std::vector<float> weights;  // per input channel; empty = all 1
};

NeighbourhoodPca computeAppearanceSpace(const Image& sourceFeatures,
                                        const AppearanceSpaceParams& params,
                                        const CancelToken* cancel = nullptr);

// Per-channel weights that give every channel group the same total variance in `source`
// (so that e.g. 1 height channel, 3 normal channels and 25 occlusion coefficients contribute
// alike), times the group's weight: w_c = groupWeight[g] / sqrt(Σ_{c ∈ g} var_c).
// group[c] is the group of channel c (−1: weight 0). A group without variance gets weight 0.
std::vector<float> groupBalancedWeights(const Image& source, const std::vector<int>& group,
                                        const std::vector<float>& groupWeight);

}  // namespace mg

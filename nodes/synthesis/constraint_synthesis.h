#pragma once
// Meso-structure constraint synthesis (paper §4.4): a coordinate map target texel → source texel
// such that the source's appearance-space texture, read through the map, matches the target's
// projected features (guidance) and is locally coherent.
//
// Algorithm: parallel multi-resolution synthesis after Lefebvre & Hoppe 2005/2006 with k-coherence
// candidates (Tong et al. 2002):
//   - source: a box stack E_l of the appearance image (level l has spacing h = 2^l and E_l(u) is
//     the mean of E over the h×h block at u), per-level k-coherence sets and (compact mode) the
//     projected runtime neighbourhoods; target: a box pyramid T_l of its appearance image (block
//     means over h×h), matched to the stack by construction.
//   - per level, coarse to fine: coordinate upsampling S_l(2p + δ) = S_{l+1}(p) + h·δ, jitter
//     S += round(h · jitter · ζ(seed, level, p)), then correction passes. Each pass is split into
//     s×s interleaved sub-lattices (s = 2 for radius-1 neighbourhoods, 3 for 5×5); every texel of
//     a sub-pass reads the state as it was before the sub-pass (writes go to a staging buffer when
//     the lattice does not divide the torus), so the result is the same for any thread count.
//   - candidates of texel p: for each neighbour offset o (compact: centre + 4 diagonals; windows:
//     the 3×3 ring), the shifted coordinate S(p+o) − h·o and its k-coherence set, plus a few
//     "guidance candidates" looked up by the target's leading appearance components in a per-level
//     bin grid of the source (so guidance can pull texels from anywhere, not only from coherent
//     neighbours).
//   - cost of candidate u: ‖q(p) − N_E(u)‖² × (1 + coherence if u is not a shifted neighbour),
//     with q = (1 − guidance)·N_S(p) + guidance·N_T(p): the blend of the synthesized neighbourhood
//     N_S (E_l read through S) and the target's neighbourhood N_T, which is the same minimiser as
//     (1−g)‖N_S − N_E‖² + g‖N_T − N_E‖². Compact mode compares R-dimensional PCA projections of the
//     5-sample neighbourhoods (LH06 runtime neighbourhoods); window modes compare the full
//     w×w×D vectors (5×5 of 8-D = 200-D, the paper's configuration) with exact early termination,
//     after a lower bound from the runtime projections has ruled most candidates out (the
//     result is the same as evaluating every candidate).
// Everything wraps on both tori, so the coordinate map tiles.
#include <cstdint>
#include <memory>
#include <vector>

#include "graph/cancel.h"
#include "graph/coord_map.h"
#include "graph/image.h"
#include "nodes/synthesis/appearance_space.h"

namespace mg {

enum class SynthesisNeighbourhood {
    Compact,  // LH06 runtime neighbourhood: centre + 4 diagonals, PCA-projected to runtimeDims
    Window3,  // full 3×3 × D
    Window5,  // full 5×5 × D (the paper's dimension 200 for D = 8)
};

// What the source-side precomputation depends on.
struct SynthesisPrecomputeParams {
    SynthesisNeighbourhood neighbourhood = SynthesisNeighbourhood::Compact;
    int k = 4;             // k-coherence set size, the texel itself included
    // PCA dimensions of the runtime neighbourhoods: the k-NN metric and the compact kernel's
    // distance. Window modes store twice as many axes (at most 16) for their lower bound (a
    // third of the full 200-D evaluations that 8 leave).
    int runtimeDims = 8;
    int maxLevels = 0;     // stack levels; 0: coarsest spacing ≤ min(W, H) / 4
    int guidanceBins = 16;     // bins per leading appearance dimension (3 dimensions)
    int guidanceEntries = 2;   // source texels per bin
};

// One level of the source stack. Vectors are texel-interleaved and padded with zeros to
// `paddedDims` / `runtimePaddedDims` floats (8 or 16) for fixed-size SIMD loops.
struct SynthesisLevel {
    int spacing = 1;
    std::vector<float> appearance;    // E_l: N × paddedDims
    NeighbourhoodPca runtimePca;      // of E_l's neighbourhoods (offsets at spacing 1 × h)
    std::vector<float> runtime;       // projected neighbourhoods: N × runtimePaddedDims
    // `runtime` × runtimeHalfScale (a power of two that brings the largest component near
    // 2^14) as IEEE half floats, what the compact kernel's candidate distances and the window
    // kernels' lower bounds read: half the bytes at the scattered reads the kernels wait for.
    // Derived, not cached.
    std::vector<uint16_t> runtimeHalf;
    float runtimeHalfScale = 1;
    float maxRuntimeNorm = 0;  // largest |R_l(u)|: bounds the half copy's rounding
    // A bound on |R_l(u) − runtimeHalf(u) / runtimeHalfScale| for every texel u: the window
    // kernels widen their lower bounds' slack by it.
    float runtimeHalfError() const;
    std::vector<int32_t> kCoherence;  // N × k source texel indices v·W + u, the texel's own first
    // Guidance bins over the first guidanceDims appearance components of E_l.
    int guidanceDims = 0;
    float binLow[3] = {}, binScale[3] = {};
    std::vector<int32_t> guidanceTable;  // bins^guidanceDims × guidanceEntries texel indices
    float maxTexelNorm = 0;  // largest |E_l(u)|: scales the window kernels' rounding slack
};

struct SynthesisPrecompute {
    int width = 0, height = 0;  // source size
    int dims = 0;               // D of the appearance space
    int paddedDims = 0;
    int runtimePaddedDims = 0;
    SynthesisPrecomputeParams params;
    std::vector<SynthesisLevel> levels;  // levels[l].spacing = 2^l

    size_t memoryBytes() const;
};

// The neighbourhood offsets of a mode (at spacing 1).
std::vector<Offset> synthesisNeighbourhoodOffsets(SynthesisNeighbourhood mode);

// Builds the stack, runtime PCAs, k-coherence sets and guidance bins of a source appearance image
// (D ≤ 16 channels; sides ≤ 65535, at most 2^31 − 1 texels). Throws mg::Error, Cancelled.
// Deterministic.
SynthesisPrecompute precomputeSynthesis(const Image& sourceAppearance,
                                        const SynthesisPrecomputeParams& params,
                                        const CancelToken* cancel = nullptr,
                                        const ProgressFn& progress = {});

// Recomputes what precomputeSynthesis derives cheaply (the box stack, the guidance bins, the
// largest texel norm and, where `runtime` is filled, the half-float runtime vectors) into levels
// whose runtimePca, runtime and kCoherence are already filled (after a disk-cache load).
void rebuildDerivedLevelData(SynthesisPrecompute& pre, const Image& sourceAppearance,
                             const CancelToken* cancel = nullptr);

struct SynthesisParams {
    float guidance = 0.8f;   // 0: unconstrained (coherence only) … 1: target only
    float coherence = 0.2f;  // cost factor (1 + coherence) for non-coherent candidates
    float jitter = 0.3f;     // jitter amplitude in units of the level spacing
    uint64_t seed = 0;
    int correctionPasses = 2;  // per level
    int levels = 0;            // 0: all the source stack allows and the target size supports
    // The reference kernels: window modes evaluate every candidate in full instead of ruling
    // candidates out by their lower bound first, and every mode runs its generic baseline
    // kernel (k read at run time, no AVX2) instead of the one compiled for its default k and
    // the processor, and no mode skips a base that two neighbours suggest. Same result,
    // slower: what the tests compare against.
    bool exhaustive = false;
};

struct SynthesisResult {
    CoordMap coords;     // target size, into the source
    Image guidanceError; // "error": ‖T(p) − E(S(p))‖ in the appearance space
    int levelsUsed = 0;
};

// Synthesizes a coordinate map for a target appearance image (same D as the source).
// Throws mg::Error for bad input, Cancelled when cancelled. Bit-identical for any thread count.
SynthesisResult synthesize(const SynthesisPrecompute& pre, const Image& targetAppearance,
                           const SynthesisParams& params, const CancelToken* cancel = nullptr,
                           const ProgressFn& progress = {});

// Channel c of `source` read through `coords` (nearest texel): the synthesized heightfield etc.
Image lookupThroughCoords(const Image& source, const CoordMap& coords);

}  // namespace mg

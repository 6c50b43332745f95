#pragma once
// k-coherence similarity sets (Tong et al. 2002): for every texel of a W×H source, the k texels
// whose vectors (e.g. the compact appearance-space neighbourhoods) are most similar.
// Entry 0 of a set is the texel itself (the "coherent" candidate); entries 1..k−1 are its k−1
// nearest texels in squared Euclidean distance among those farther than `exclusionRadius` on the
// torus (Chebyshev distance), so that the set offers other places of the exemplar, ordered by
// (distance, texel index). Only texels on the lattice x ≡ y ≡ 0 (mod candidateStride) are
// candidates: coarse levels of a box stack are smooth, so neighbouring texels are near-copies
// and a sparser candidate lattice loses nothing while keeping the search (and the exclusion
// zone a kd-tree has to wade through) small. Exact: a kd-tree with strict pruning returns exactly what a brute-
// force scan computes with the same distance function (squaredDistance below).
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "graph/cancel.h"

namespace mg {

// Σ_d (a_d − b_d)² summed in dimension order (the one distance every k-NN path uses).
inline float squaredDistance(const float* a, const float* b, int dims) {
    float s = 0;
    for (int d = 0; d < dims; ++d) {
        const float t = a[d] - b[d];
        s += t * t;
    }
    return s;
}

// Vectors are interleaved: texel i = y·W + x has vectors[i·dims .. i·dims + dims).
// Result: k texel indices per texel (result[i·k + j]). When fewer than k−1 texels lie outside
// the exclusion zone, the remaining entries repeat the texel itself. Row-parallel, deterministic.
std::vector<int32_t> computeKCoherence(const float* vectors, int dims, int width, int height,
                                       int k, int exclusionRadius, int candidateStride = 1,
                                       const CancelToken* cancel = nullptr);

// True when texels a and b (indices into a W×H torus) are within `radius` of each other.
inline bool withinTorusRadius(int32_t a, int32_t b, int width, int height, int radius) {
    int dx = std::abs(a % width - b % width), dy = std::abs(a / width - b / width);
    dx = std::min(dx, width - dx);
    dy = std::min(dy, height - dy);
    return dx <= radius && dy <= radius;
}

}  // namespace mg

#pragma once
// Morphing two crack patterns (paper §5.1.2): a correspondence between the polyline sites of A
// and B that minimises Σ λ·|cog(a) − cog(b)| + (1 − λ)·d_s(a, b) (toroidal centre distance,
// Sederberg–Greenwood shape distance; exact rectangular assignment), then per t ∈ [0, 1] the
// sites with interpolated centres and shapes. Sites without a partner are spawned (B larger)
// or retired (A larger); docs/morph-fit.md explains how, and why they split off a neighbour.
#include <cstdint>
#include <utility>
#include <vector>

#include "graph/cancel.h"
#include "graph/site_set.h"
#include "nodes/morph/shape_blend.h"

namespace mg {

struct MorphParams {
    double lambda = 0.9;   // weight of the centre distance against the shape distance
    double stagger = 0.0;  // 0..0.9: spread of the spawn/retire windows over t (0: all over [0,1])
    uint64_t seed = 0;     // draws the staggered windows
    ShapeBlendParams shape;
};

// The t-independent part: who goes where.
struct MorphTrack {
    enum Kind { Matched, Spawned, Retired } kind = Matched;
    int a = -1, b = -1;  // site indices in A and B (−1 where absent)
    // Matched: vertex pairs (A index, B index) of the SG correspondence.
    std::vector<std::pair<int, int>> pairs;
    // Spawned / retired: the matched track it splits from / merges into (−1 if none), the
    // window [start, end] of t over which it fades, and the point on the parent where it is born
    // or dies (unwrapped coordinates near the site's own centre).
    int parent = -1;
    double start = 0.0, end = 1.0;
    glm::dvec2 anchor{0.0};
};

struct MorphPlan {
    std::vector<MorphTrack> tracks;  // matched (A order), then spawned (B order), retired (A order)
    double cost = 0.0;               // the minimised morphing distance
};

// Throws mg::Error when the dense cost matrix would be too large (|A|·|B| > 4·10⁷) or a site has
// no vertices.
MorphPlan planMorph(const SiteSet& a, const SiteSet& b, const MorphParams& params,
                    const CancelToken* cancel = nullptr);

// The sites at t (clamped to [0, 1]). t = 0 returns A and t = 1 returns B exactly (== holds).
// In between, ids: for t < 0.5 matched and retired sites keep A's ids and spawned ones get ids
// above A's largest; for t ≥ 0.5 matched and spawned sites carry B's ids and retired ones ids
// above B's largest.
SiteSet morphSites(const SiteSet& a, const SiteSet& b, const MorphPlan& plan, double t);

// The cost λ·|cog(a) − cog(b)|_torus + (1 − λ)·d_s(a, b) of one pair.
double morphPairCost(const Site& a, const Site& b, double lambda, const ShapeBlendParams& shape);

// Length-weighted centre of gravity without wrapping (in the frame of the stored vertices).
glm::dvec2 unwrappedCentroid(const std::vector<glm::vec2>& vertices);

}  // namespace mg

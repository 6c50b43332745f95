#pragma once
// Weighted sample elimination (Yuksel 2015) on the unit torus with a radius per candidate:
// the blue-noise core of sites.polyline (sites.h), separate so it can be tested against a
// brute-force elimination on small inputs.
#include <glm/vec2.hpp>
#include <span>
#include <vector>

#include "graph/cancel.h"

namespace mg {

// Removes candidates, always the one with the largest total pair weight (ties: the larger
// index), until `keep` remain; returns the indices kept, ascending. Pair weights:
// w_ij = (1 − d̂/2r)^8 for toroidal distance d < 2r with r = min(r_i, r_j), and Yuksel's
// limiting d̂ = max(d, 2r·0.65·(1 − (keep/M)^1.5)) for M candidates. Points lie in [0,1)²,
// radii in (0, 0.25]. Deterministic and independent of the thread count.
std::vector<int> eliminateSamples(std::span<const glm::vec2> points, std::span<const float> radii,
                                  int keep, const CancelToken* cancel = nullptr);

// The weight limiting factor above: d̂ ≥ 2r · weightLimitFactor(keep, M).
float weightLimitFactor(int keep, int candidates);

}  // namespace mg

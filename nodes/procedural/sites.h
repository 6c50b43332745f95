#pragma once
// Polyline Voronoi sites on the unit torus (paper §5.1): blue-noise centres that follow a
// density, each grown into a short polyline with a controlled length, orientation and
// straightness. The centres come from weighted sample elimination (Yuksel 2015) with toroidal
// distances and density-dependent radii; see docs/procedural.md for why.
#include <cstdint>
#include <glm/vec2.hpp>
#include <vector>

#include "graph/cancel.h"
#include "graph/image.h"
#include "graph/site_set.h"

namespace mg {

// Candidates generated per kept sample before elimination (Yuksel recommends 4–8).
inline constexpr int kSiteCandidateFactor = 5;

// Nearest-neighbour distance of `count` points in the hexagonal packing of the unit torus,
// sqrt(2 / (sqrt(3)·count)): the largest possible minimum spacing (= 2 r_max in Yuksel's
// notation). With a non-uniform density the local spacing is this times sqrt(mean / d(x)).
float hexagonalSpacing(int count);

// Exactly `count` points in [0,1)² with blue-noise spacing on the torus whose local number per
// area is proportional to `density` (nearest texel, wrapping; values ≤ 0 or non-finite count as
// 0). `density` may be null (uniform); an all-zero density is treated as uniform. Deterministic
// for a seed, independent of the thread count; the order is that of generation.
// Throws mg::Error for count < 0 or an empty density image.
std::vector<glm::vec2> blueNoiseSamples(int count, const Image* density, uint64_t seed,
                                        const CancelToken* cancel = nullptr);

struct PolylineSiteParams {
    int count = 400;                     // exact number of sites (0..200000)
    float length = 0.03f;                // mean polyline length in tile units (0 = point sites)
    float lengthVariation = 0.3f;        // 0..1: length uniform in [L(1−v), L(1+v)]
    float orientationDeg = 0.0f;         // preferred direction, degrees from +u towards +v
    float orientationSpreadDeg = 90.0f;  // 0..90: direction uniform in θ ± spread; 90 = isotropic
    float regularity = 0.5f;             // 0 = jittered/curvy, 1 = straight, evenly spaced vertices
    int vertices = 4;                    // ≥ 1; 1 = point site
};

// The site set: ids 1..count in generation order (stable for a seed), vertices unwrapped around
// the site's blue-noise centre, which is the polyline's length-weighted centroid (in [0,1)²).
// Throws mg::Error naming the parameter when one is out of range.
SiteSet generatePolylineSites(const PolylineSiteParams& params, const Image* density, uint64_t seed,
                              const CancelToken* cancel = nullptr);

}  // namespace mg

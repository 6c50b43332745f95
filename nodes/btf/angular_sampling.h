#pragma once
// Angular sampling of a BTF: preset direction sets (Bonn 81, a small 13-direction set for
// tests, arbitrary lists from JSON) and barycentric interpolation between sampled directions on
// a Delaunay triangulation of the projected hemisphere.
#include <array>
#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "graph/btf.h"

namespace mg {

// Unit vector in the tangent frame (z up) from polar angle θ and azimuth φ in degrees.
glm::vec3 directionFromDegrees(double thetaDeg, double phiDeg);
// θ in [0, 180], φ in [0, 360) degrees of a (not necessarily unit) direction.
glm::dvec2 directionToDegrees(const glm::vec3& dir);

// Bonn 81: θ rings 0/15/30/45/60/75° with 1/6/12/18/20/24 azimuths, evenly spaced from φ = 0.
AngularSampling bonn81Sampling();
// 13 directions: θ = 0, θ = 30° × 6 azimuths, θ = 60° × 6 azimuths (φ = 0, 60, ..., 300).
AngularSampling smallSampling();
// A JSON file holding [[θ, φ], ...] in degrees, or {"directions": [[θ, φ], ...]}.
// Throws mg::Error naming the file and the offending entry.
AngularSampling samplingFromJsonFile(const std::filesystem::path& path);
// "bonn81", "small", or a path to a JSON file as above.
AngularSampling samplingByName(const std::string& nameOrFile);
// Throws mg::Error (prefixed with `what`) if a direction is not unit length, lies below the
// horizon, or appears twice.
void validateSampling(const AngularSampling& sampling, const std::string& what);

// Three sampled directions and their barycentric weights (summing to 1). Unused slots have
// weight 0 and repeat a valid index.
struct DirectionWeights {
    std::array<int, 3> index{0, 0, 0};
    std::array<float, 3> weight{1.0f, 0.0f, 0.0f};
};

// Projects a hemisphere direction to the unit disk with the azimuthal equidistant map
// r = θ / 90°, (x, y) = r (cos φ, sin φ). Chosen over the orthographic sinθ projection because
// measured samplings are uniform in θ: equidistant radii keep the Delaunay triangles of the
// outer rings well shaped (sinθ crowds the 60° and 75° rings together) and interpolation is
// linear in angle. Directions below the horizon are clamped onto it (r = 1).
glm::dvec2 projectToDisk(const glm::vec3& dir);

// Delaunay triangulation (Bowyer–Watson, O(n²), computed once per sampling) of the projected
// sampled directions, and point location for queries.
class HemisphereTriangulation {
public:
    explicit HemisphereTriangulation(const AngularSampling& sampling);

    // Weights of the (at most) three sampled directions around `dir`. Exact at sampled
    // directions (weight 1 on that index). A query outside the convex hull of the samples
    // (e.g. θ beyond the outermost ring) takes the nearest point of the hull.
    DirectionWeights weights(const glm::vec3& dir) const;

    const std::vector<std::array<int, 3>>& triangles() const { return triangles_; }
    const std::vector<glm::dvec2>& points() const { return points_; }

private:
    DirectionWeights locate(const glm::dvec2& p) const;
    std::vector<glm::dvec2> points_;
    std::vector<std::array<int, 3>> triangles_;
};

}  // namespace mg

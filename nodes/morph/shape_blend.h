#pragma once
// Shape distance and vertex correspondence of two polylines after Sederberg & Greenwood 1992,
// "A physically based approach to 2-D shape blending": the shapes are wires; turning one into
// the other costs stretching work per pair of corresponding segments and bending work per pair
// of corresponding vertices. A correspondence is a monotone path through the (m+1)×(n+1) grid of
// vertex pairs from (0, 0) to (m, n) with steps (1,1) (segment ↔ segment), (1,0) and (0,1)
// (a segment ↔ a vertex: it shrinks to a point); dynamic programming finds the cheapest in O(mn).
// The formulas are written out in docs/morph-fit.md.
#include <glm/vec2.hpp>
#include <utility>
#include <vector>

namespace mg {

struct ShapeBlendParams {
    double stretchStiffness = 1.0;  // k_s
    double stretchMix = 0.5;        // c_s: the stretch denominator (1−c)·min + c·max of lengths
    double bendStiffness = 1.0;     // k_b, × the mean segment length of the two shapes
};

// SG92 works of one pair (shared by the DP and its tests).
// Stretching a segment of length l0 into one of length l1: k_s (l1−l0)² / ((1−c_s) min + c_s max)
// (0 when both are 0). Bending a vertex of turning angle a0 into one of turning angle a1:
// k_b · scale · Δ², Δ = a1 − a0 wrapped into (−π, π].
double stretchWork(double l0, double l1, const ShapeBlendParams& p = {});
double bendWork(double a0, double a1, double scale, const ShapeBlendParams& p = {});

struct ShapeCorrespondence {
    double cost = 0.0;  // d_s: the total work, in the unit of the vertex coordinates
    // Vertex pairs along the path: (index into P, index into Q as given). Open: from (0, 0) to
    // (m, n), or to (m, 0) from (0, n) when `reversed`. Closed: one lap, first pair not repeated.
    std::vector<std::pair<int, int>> pairs;
    bool reversed = false;  // open shapes: Q was traversed backwards
    int anchor = 0;         // closed shapes: the vertex of Q paired with P's vertex 0
};

// Open polylines: the endpoints anchor the path; both orientations of Q are tried and the
// cheaper one is returned. Each needs at least one vertex. Throws mg::Error on an empty input.
ShapeCorrespondence openShapeCorrespondence(const std::vector<glm::vec2>& p,
                                            const std::vector<glm::vec2>& q,
                                            const ShapeBlendParams& params = {});
// Only one orientation (the DP for one anchor pair), for tests and for callers that choose.
ShapeCorrespondence openShapeCorrespondenceOriented(const std::vector<glm::vec2>& p,
                                                    const std::vector<glm::vec2>& q,
                                                    bool reverseQ,
                                                    const ShapeBlendParams& params = {});

// Closed polygons (last vertex joins the first; do not repeat it): every vertex of Q is tried
// as the anchor of P's vertex 0, O(m·n²). Orientation is kept (give both counter-clockwise).
ShapeCorrespondence closedShapeCorrespondence(const std::vector<glm::vec2>& p,
                                              const std::vector<glm::vec2>& q,
                                              const ShapeBlendParams& params = {});

// The cost of one explicit path (pairs from (0,0) to (m,n) for open shapes), for brute-force
// checks of the DP. Same terms as the DP.
double openPathCost(const std::vector<glm::vec2>& p, const std::vector<glm::vec2>& q,
                    const std::vector<std::pair<int, int>>& pairs,
                    const ShapeBlendParams& params = {});

}  // namespace mg

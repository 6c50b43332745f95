#include "shape_blend.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "graph/error.h"

namespace mg {
namespace {

// A shape as the DP sees it: m segment lengths and m+1 turning angles (vertex k of the chain).
struct Chain {
    std::vector<double> segment;
    std::vector<double> turn;
    double length = 0.0;
};

double turningAngle(glm::dvec2 in, glm::dvec2 out) {
    if ((in.x == 0.0 && in.y == 0.0) || (out.x == 0.0 && out.y == 0.0)) return 0.0;
    return std::atan2(in.x * out.y - in.y * out.x, in.x * out.x + in.y * out.y);
}

Chain openChain(const std::vector<glm::vec2>& v, bool reverse) {
    const int count = int(v.size());
    auto at = [&](int k) { return glm::dvec2(v[reverse ? count - 1 - k : k]); };
    Chain c;
    c.turn.assign(count, 0.0);
    for (int k = 0; k + 1 < count; ++k) {
        const glm::dvec2 d = at(k + 1) - at(k);
        c.segment.push_back(std::hypot(d.x, d.y));
        c.length += c.segment.back();
    }
    for (int k = 1; k + 1 < count; ++k) c.turn[k] = turningAngle(at(k) - at(k - 1), at(k + 1) - at(k));
    return c;
}

// Polygon of n vertices starting at `anchor`, closed: n segments, n+1 chain vertices.
Chain closedChain(const std::vector<glm::vec2>& v, int anchor) {
    const int n = int(v.size());
    auto at = [&](int k) { return glm::dvec2(v[((k + anchor) % n + n) % n]); };
    Chain c;
    for (int k = 0; k < n; ++k) {
        const glm::dvec2 d = at(k + 1) - at(k);
        c.segment.push_back(std::hypot(d.x, d.y));
        c.length += c.segment.back();
    }
    for (int k = 0; k <= n; ++k) c.turn.push_back(turningAngle(at(k) - at(k - 1), at(k + 1) - at(k)));
    return c;
}

double bendScale(const Chain& p, const Chain& q) {
    const size_t segments = p.segment.size() + q.segment.size();
    return segments > 0 ? (p.length + q.length) / double(segments) : 0.0;
}

// Cheapest monotone path (0,0) → (m,n). `closed`: the last node is the first again, so its
// bending is not counted twice.
double cheapestPath(const Chain& p, const Chain& q, const ShapeBlendParams& params, bool closed,
                    std::vector<std::pair<int, int>>* pairs) {
    const int m = int(p.segment.size()), n = int(q.segment.size());
    const int stride = n + 1;
    const double scale = bendScale(p, q);
    std::vector<double> cost(size_t(m + 1) * stride);
    std::vector<unsigned char> move(cost.size(), 0);  // 1 diagonal, 2 from (i−1,j), 3 from (i,j−1)
    for (int i = 0; i <= m; ++i) {
        for (int j = 0; j <= n; ++j) {
            const bool lastOfLoop = closed && i == m && j == n;
            const double node = lastOfLoop ? 0.0 : bendWork(p.turn[i], q.turn[j], scale, params);
            if (i == 0 && j == 0) {
                cost[0] = node;
                continue;
            }
            double best = std::numeric_limits<double>::infinity();
            unsigned char from = 0;
            if (i > 0 && j > 0) {
                best = cost[size_t(i - 1) * stride + j - 1] +
                       stretchWork(p.segment[i - 1], q.segment[j - 1], params);
                from = 1;
            }
            if (i > 0) {
                const double c = cost[size_t(i - 1) * stride + j] +
                                 stretchWork(p.segment[i - 1], 0.0, params);
                if (c < best) best = c, from = 2;
            }
            if (j > 0) {
                const double c = cost[size_t(i) * stride + j - 1] +
                                 stretchWork(0.0, q.segment[j - 1], params);
                if (c < best) best = c, from = 3;
            }
            cost[size_t(i) * stride + j] = best + node;
            move[size_t(i) * stride + j] = from;
        }
    }
    if (pairs) {
        pairs->clear();
        for (int i = m, j = n;;) {
            pairs->push_back({i, j});
            const unsigned char from = move[size_t(i) * stride + j];
            if (from == 0) break;
            if (from != 3) --i;
            if (from != 2) --j;
        }
        std::reverse(pairs->begin(), pairs->end());
    }
    return cost[size_t(m) * stride + n];
}

void requireVertices(const std::vector<glm::vec2>& p, const std::vector<glm::vec2>& q) {
    if (p.empty() || q.empty()) throw Error("shape correspondence: a shape has no vertices");
}

}  // namespace

double stretchWork(double l0, double l1, const ShapeBlendParams& p) {
    const double denominator =
        (1.0 - p.stretchMix) * std::min(l0, l1) + p.stretchMix * std::max(l0, l1);
    if (denominator <= 0.0) return 0.0;
    return p.stretchStiffness * (l1 - l0) * (l1 - l0) / denominator;
}

double bendWork(double a0, double a1, double scale, const ShapeBlendParams& p) {
    double delta = std::remainder(a1 - a0, 2.0 * std::numbers::pi);
    return p.bendStiffness * scale * delta * delta;
}

ShapeCorrespondence openShapeCorrespondenceOriented(const std::vector<glm::vec2>& p,
                                                    const std::vector<glm::vec2>& q,
                                                    bool reverseQ, const ShapeBlendParams& params) {
    requireVertices(p, q);
    ShapeCorrespondence result;
    result.reversed = reverseQ;
    result.cost = cheapestPath(openChain(p, false), openChain(q, reverseQ), params, false,
                               &result.pairs);
    if (reverseQ)
        for (auto& pair : result.pairs) pair.second = int(q.size()) - 1 - pair.second;
    return result;
}

ShapeCorrespondence openShapeCorrespondence(const std::vector<glm::vec2>& p,
                                            const std::vector<glm::vec2>& q,
                                            const ShapeBlendParams& params) {
    ShapeCorrespondence forward = openShapeCorrespondenceOriented(p, q, false, params);
    if (q.size() < 2) return forward;
    ShapeCorrespondence backward = openShapeCorrespondenceOriented(p, q, true, params);
    return backward.cost < forward.cost ? backward : forward;
}

ShapeCorrespondence closedShapeCorrespondence(const std::vector<glm::vec2>& p,
                                              const std::vector<glm::vec2>& q,
                                              const ShapeBlendParams& params) {
    requireVertices(p, q);
    const Chain chainP = closedChain(p, 0);
    const int n = int(q.size());
    ShapeCorrespondence best;
    best.cost = std::numeric_limits<double>::infinity();
    std::vector<std::pair<int, int>> pairs;
    for (int anchor = 0; anchor < n; ++anchor) {
        const double cost = cheapestPath(chainP, closedChain(q, anchor), params, true, &pairs);
        if (cost < best.cost) {
            best.cost = cost;
            best.anchor = anchor;
            best.pairs.clear();
            for (size_t k = 0; k + 1 < pairs.size(); ++k)  // the last pair closes the loop
                best.pairs.push_back({pairs[k].first % int(p.size()), (pairs[k].second + anchor) % n});
        }
    }
    return best;
}

double openPathCost(const std::vector<glm::vec2>& p, const std::vector<glm::vec2>& q,
                    const std::vector<std::pair<int, int>>& pairs, const ShapeBlendParams& params) {
    requireVertices(p, q);
    const Chain cp = openChain(p, false), cq = openChain(q, false);
    const double scale = bendScale(cp, cq);
    const int m = int(p.size()) - 1, n = int(q.size()) - 1;
    if (pairs.empty() || pairs.front() != std::pair{0, 0} || pairs.back() != std::pair{m, n})
        throw Error("openPathCost: the path must run from (0,0) to (m,n)");
    double cost = 0.0;
    for (size_t k = 0; k < pairs.size(); ++k) {
        const auto [i, j] = pairs[k];
        cost += bendWork(cp.turn[i], cq.turn[j], scale, params);
        if (k == 0) continue;
        const auto [pi, pj] = pairs[k - 1];
        const int di = i - pi, dj = j - pj;
        if (di < 0 || dj < 0 || di > 1 || dj > 1 || di + dj == 0)
            throw Error("openPathCost: a step is not (1,1), (1,0) or (0,1)");
        cost += stretchWork(di ? cp.segment[pi] : 0.0, dj ? cq.segment[pj] : 0.0, params);
    }
    return cost;
}

}  // namespace mg

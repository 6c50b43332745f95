#include "morph_crack.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/morph/assignment.h"

namespace mg {
namespace {

constexpr double kMaxCostEntries = 4e7;

glm::dvec2 torusDelta(glm::dvec2 d) { return d - glm::dvec2(std::round(d.x), std::round(d.y)); }

uint64_t splitMix(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}
double unitRandom(uint64_t seed, uint64_t index) {
    return double(splitMix(splitMix(seed) ^ (index * 0xD1B54A32D192ED03ull)) >> 11) * 0x1.0p-53;
}

template <typename Vec>
glm::dvec2 centroidOf(const std::vector<Vec>& vertices) {
    if (vertices.empty()) return glm::dvec2(0.0);
    glm::dvec2 sum(0.0);
    double total = 0.0;
    for (size_t i = 0; i + 1 < vertices.size(); ++i) {
        const glm::dvec2 a(vertices[i]), b(vertices[i + 1]);
        const double len = std::hypot(b.x - a.x, b.y - a.y);
        sum += 0.5 * (a + b) * len;
        total += len;
    }
    return total > 0.0 ? sum / total : glm::dvec2(vertices[0]);
}

// Mean distance the centred vertices travel along a correspondence.
double travel(const Site& a, const Site& b, const std::vector<std::pair<int, int>>& pairs) {
    const glm::dvec2 ca = unwrappedCentroid(a.vertices), cb = unwrappedCentroid(b.vertices);
    double sum = 0.0;
    for (auto [i, j] : pairs) {
        const glm::dvec2 d = (glm::dvec2(b.vertices[j]) - cb) - (glm::dvec2(a.vertices[i]) - ca);
        sum += std::hypot(d.x, d.y);
    }
    return pairs.empty() ? 0.0 : sum / double(pairs.size());
}

// A matched pair at t, unwrapped in A's frame: centre moves along the shortest toroidal
// displacement, the centred shapes blend vertex by vertex along the correspondence.
std::vector<glm::dvec2> blendMatched(const Site& a, const Site& b, const MorphTrack& track,
                                     double t, glm::dvec2* centreOut) {
    const glm::dvec2 ca = unwrappedCentroid(a.vertices), cb = unwrappedCentroid(b.vertices);
    const glm::dvec2 centre = ca + t * torusDelta(cb - ca);
    std::vector<glm::dvec2> out;
    out.reserve(track.pairs.size());
    for (auto [i, j] : track.pairs)
        out.push_back((1.0 - t) * (glm::dvec2(a.vertices[i]) - ca) +
                      t * (glm::dvec2(b.vertices[j]) - cb));
    const glm::dvec2 shapeCentre = centroidOf(out);
    for (auto& v : out) v += centre - shapeCentre;
    if (centreOut) *centreOut = centre;
    return out;
}

// The point of a polyline nearest to `target` (all in one unwrapped frame).
glm::dvec2 nearestPointOnPolyline(const std::vector<glm::dvec2>& line, glm::dvec2 target) {
    glm::dvec2 best = line.front();
    double bestD2 = std::numeric_limits<double>::infinity();
    auto consider = [&](glm::dvec2 p) {
        const glm::dvec2 d = p - target;
        const double d2 = d.x * d.x + d.y * d.y;
        if (d2 < bestD2) bestD2 = d2, best = p;
    };
    consider(line.front());
    for (size_t k = 0; k + 1 < line.size(); ++k) {
        const glm::dvec2 e = line[k + 1] - line[k];
        const double len2 = e.x * e.x + e.y * e.y;
        double s = len2 > 0.0 ? ((target - line[k]).x * e.x + (target - line[k]).y * e.y) / len2 : 0.0;
        consider(line[k] + std::clamp(s, 0.0, 1.0) * e);
    }
    return best;
}

Site makeSite(int id, const std::vector<glm::dvec2>& vertices, glm::dvec2 centre, double depth) {
    // Shift by whole tiles so the centre lies in [0,1)²: same pattern, small coordinates.
    const glm::dvec2 shift(-std::floor(centre.x), -std::floor(centre.y));
    Site s;
    s.id = id;
    s.depth = float(depth);
    s.vertices.reserve(vertices.size());
    for (const auto& v : vertices) s.vertices.emplace_back(glm::vec2(v + shift));
    return s;
}

int largestId(const SiteSet& set) {
    int m = 0;
    for (const Site& s : set.sites()) m = std::max(m, s.id);
    return m;
}

}  // namespace

glm::dvec2 unwrappedCentroid(const std::vector<glm::vec2>& vertices) {
    return centroidOf(vertices);
}

double morphPairCost(const Site& a, const Site& b, double lambda, const ShapeBlendParams& shape) {
    const glm::dvec2 d = torusDelta(unwrappedCentroid(b.vertices) - unwrappedCentroid(a.vertices));
    const double centreDistance = std::hypot(d.x, d.y);
    const double shapeDistance =
        lambda < 1.0 ? openShapeCorrespondence(a.vertices, b.vertices, shape).cost : 0.0;
    return lambda * centreDistance + (1.0 - lambda) * shapeDistance;
}

MorphPlan planMorph(const SiteSet& setA, const SiteSet& setB, const MorphParams& params,
                    const CancelToken* cancel) {
    const auto& A = setA.sites();
    const auto& B = setB.sites();
    const int m = int(A.size()), n = int(B.size());
    if (double(m) * double(n) > kMaxCostEntries)
        throw Error("morph: " + std::to_string(m) + " × " + std::to_string(n) +
                    " sites need a cost matrix above 4·10⁷ entries; use fewer sites");
    for (const SiteSet* set : {&setA, &setB})
        for (const Site& s : set->sites())
            if (s.vertices.empty())
                throw Error("morph: site " + std::to_string(s.id) + " has no vertices");
    if (!(params.lambda >= 0.0 && params.lambda <= 1.0))
        throw Error("morph: lambda must lie in [0, 1]");
    const double stagger = std::clamp(params.stagger, 0.0, 0.9);

    // 1. Dense cost matrix and its exact assignment.
    std::vector<double> cost(size_t(m) * n);
    parallelFor(
        0, m, 4,
        [&](int64_t r0, int64_t r1) {
            for (int64_t i = r0; i < r1; ++i)
                for (int j = 0; j < n; ++j)
                    cost[size_t(i) * n + j] =
                        morphPairCost(A[i], B[j], params.lambda, params.shape);
        },
        cancel);
    const Assignment assignment = solveAssignment(cost, m, n);

    MorphPlan plan;
    plan.cost = assignment.cost;
    std::vector<char> bMatched(n, 0);
    // 2. Matched tracks with the SG correspondence of the orientation that moves vertices least
    //    for its work (sites are unoriented, and d_s alone cannot tell a straight segment from
    //    its reverse).
    for (int i = 0; i < m; ++i) {
        const int j = assignment.columnOfRow[i];
        if (j < 0) continue;
        bMatched[j] = 1;
        MorphTrack track;
        track.kind = MorphTrack::Matched;
        track.a = i;
        track.b = j;
        ShapeCorrespondence forward =
            openShapeCorrespondenceOriented(A[i].vertices, B[j].vertices, false, params.shape);
        ShapeCorrespondence chosen = forward;
        if (B[j].vertices.size() > 1) {
            ShapeCorrespondence backward =
                openShapeCorrespondenceOriented(A[i].vertices, B[j].vertices, true, params.shape);
            if (backward.cost + travel(A[i], B[j], backward.pairs) <
                forward.cost + travel(A[i], B[j], forward.pairs))
                chosen = backward;
        }
        track.pairs = std::move(chosen.pairs);
        plan.tracks.push_back(std::move(track));
    }
    const int matchedCount = int(plan.tracks.size());

    // 3. Unmatched sites split off (or merge into) the matched site nearest to them at the time
    //    they are born (die): born as a point on its polyline, their Voronoi cell grows from a
    //    sliver instead of appearing at full size.
    auto attach = [&](MorphTrack& track, glm::dvec2 siteCentre, double when) {
        double bestD2 = std::numeric_limits<double>::infinity();
        std::vector<glm::dvec2> bestLine;
        glm::dvec2 bestCentre(0.0);
        for (int k = 0; k < matchedCount; ++k) {
            glm::dvec2 centre;
            auto line = blendMatched(A[plan.tracks[k].a], B[plan.tracks[k].b], plan.tracks[k],
                                     when, &centre);
            const glm::dvec2 d = torusDelta(siteCentre - centre);
            const double d2 = d.x * d.x + d.y * d.y;
            if (d2 < bestD2) {
                bestD2 = d2;
                track.parent = k;
                bestLine = std::move(line);
                bestCentre = centre;
            }
        }
        if (track.parent < 0) {
            track.anchor = siteCentre;  // nothing to split from: grow in place
            return;
        }
        const glm::dvec2 target = bestCentre + torusDelta(siteCentre - bestCentre);
        const glm::dvec2 onParent = nearestPointOnPolyline(bestLine, target);
        track.anchor = siteCentre + torusDelta(onParent - siteCentre);  // in the site's frame
    };
    for (int j = 0; j < n; ++j) {
        if (bMatched[j]) continue;
        MorphTrack track;
        track.kind = MorphTrack::Spawned;
        track.b = j;
        track.start = stagger * unitRandom(params.seed, uint64_t(j));
        track.end = track.start + (1.0 - stagger);
        attach(track, unwrappedCentroid(B[j].vertices), track.start);
        plan.tracks.push_back(std::move(track));
    }
    for (int i = 0; i < m; ++i) {
        if (assignment.columnOfRow[i] >= 0) continue;
        MorphTrack track;
        track.kind = MorphTrack::Retired;
        track.a = i;
        track.start = stagger * unitRandom(params.seed ^ 0x5A5A5A5Aull, uint64_t(i));
        track.end = track.start + (1.0 - stagger);
        attach(track, unwrappedCentroid(A[i].vertices), track.end);
        plan.tracks.push_back(std::move(track));
    }
    return plan;
}

SiteSet morphSites(const SiteSet& setA, const SiteSet& setB, const MorphPlan& plan, double t) {
    if (!(t > 0.0)) return setA;  // also NaN
    if (t >= 1.0) return setB;
    const auto& A = setA.sites();
    const auto& B = setB.sites();
    const bool firstHalf = t < 0.5;
    int nextId = (firstHalf ? largestId(setA) : largestId(setB)) + 1;
    std::vector<Site> out;
    out.reserve(plan.tracks.size());
    for (const MorphTrack& track : plan.tracks) {
        if (track.kind == MorphTrack::Matched) {
            glm::dvec2 centre;
            auto vertices = blendMatched(A[track.a], B[track.b], track, t, &centre);
            const double depth = (1.0 - t) * A[track.a].depth + t * B[track.b].depth;
            out.push_back(makeSite(firstHalf ? A[track.a].id : B[track.b].id, vertices, centre,
                                   depth));
            continue;
        }
        const double tau = std::clamp((t - track.start) / (track.end - track.start), 0.0, 1.0);
        const bool spawned = track.kind == MorphTrack::Spawned;
        if (spawned ? !(t > track.start) : !(t < track.end)) continue;
        const Site& site = spawned ? B[track.b] : A[track.a];
        const double grown = spawned ? tau : 1.0 - tau;  // size and depth relative to the site's
        const glm::dvec2 own = unwrappedCentroid(site.vertices);
        // Centre between the birth/death point on the parent and the site's own centre.
        const glm::dvec2 centre = track.anchor + grown * (own - track.anchor);
        std::vector<glm::dvec2> vertices;
        vertices.reserve(site.vertices.size());
        for (const auto& v : site.vertices) vertices.push_back(centre + grown * (glm::dvec2(v) - own));
        const bool keepsOwnId = spawned ? !firstHalf : firstHalf;
        out.push_back(makeSite(keepsOwnId ? site.id : nextId++, vertices, centre,
                               grown * site.depth));
    }
    return SiteSet(std::move(out));
}

}  // namespace mg

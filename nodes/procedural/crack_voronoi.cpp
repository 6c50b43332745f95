#include "crack_voronoi.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "distance_transform.h"
#include "graph/error.h"
#include "graph/lanes8.h"
#include "graph/parallel.h"

namespace mg {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Site polylines in texel units as segments centre ± half, so that the periodic image of a
// segment nearest to a texel is found by wrapping one offset.
struct Segment {
    float mx, my;       // midpoint (texels, unwrapped)
    float hx, hy;       // half the segment vector
    float invHalfLen2;  // 1 / |half|², 0 for a point
    float lx, ly;       // midpoint relative to its site's bounding-box centre
};

// Eight segments of one site side by side (lanes), relative to the site's box centre: one
// distance evaluation covers a whole polyline of up to eight segments. A site's last lane
// group repeats its last segment, which leaves the minimum unchanged.
struct SegmentLanes {
    float lx[8], ly[8];  // midpoint relative to the box centre
    float hx[8], hy[8];  // half the segment vector
    float invHalfLen2[8];
};

// Per site: bounding-box centre (unwrapped, like the segments) and half extent plus a texel:
// one wrap of the query point relative to the centre serves every segment. With the site's
// lane groups, so that a distance evaluation reads one record.
struct SiteBox {
    float x, y, reachX, reachY;
    int32_t firstLanes, endLanes;  // into SiteGeometry::lanes
};

struct SiteGeometry {
    int size = 0;  // texels per side of the torus
    float invSize = 0.0f;
    std::vector<Segment> segments;
    std::vector<int> firstSegment;  // per site, plus one end marker
    std::vector<SegmentLanes> lanes;
    std::vector<float> cogX, cogY;  // centres of gravity (texels, in [0, size))
    std::vector<SiteBox> box;
    std::vector<float> depth;       // Site::depth
    // Presence p = clamp(depth, 0, 1) (morphing fades sites in and out through their depth) and
    // the multiplicative weight w = p / max p of the weighted Voronoi diagram: a site's cell is
    // where d_s / w_s is least. Sites of weight 1 are "full", the others "weak".
    std::vector<float> presence, weight;
    std::vector<int> siteIndex;  // index into the SiteSet (sites of presence 0 are left out)
    int weakCount = 0;
};

// d − size·round(d / size) for |d| < 8·size; truncation instead of floor() because the
// baseline x86-64 target has no rounding instruction and this is the innermost loop.
inline float wrapDelta(float d, float size, float invSize) {
    return d - size * float(int(d * invSize + 8.5f) - 8);
}

inline float segmentDistance2(const Segment& seg, float vx, float vy) {
    const float t = std::clamp(-(vx * seg.hx + vy * seg.hy) * seg.invHalfLen2, -1.0f, 1.0f);
    const float ex = vx + t * seg.hx, ey = vy + t * seg.hy;
    return ex * ex + ey * ey;
}

// The least segmentDistance2 over lane groups at (cx, cy) relative to the site's box centre:
// the same arithmetic lane by lane, so the minimum is bit-identical to the scalar loop's.
inline float distance2ToLanes(const SegmentLanes* first, const SegmentLanes* end, float cx,
                              float cy) {
    Floats8 best = Floats8{} + kInf;
    for (const SegmentLanes* group = first; group != end; ++group) {
        Floats8 lx, ly, hx, hy, inv;
        loadLanes(lx, group->lx);
        loadLanes(ly, group->ly);
        loadLanes(hx, group->hx);
        loadLanes(hy, group->hy);
        loadLanes(inv, group->invHalfLen2);
        const Floats8 vx = cx + lx, vy = cy + ly;
        Floats8 t = -(vx * hx + vy * hy) * inv;
        t = t < -1.0f ? -1.0f : t;
        t = t > 1.0f ? 1.0f : t;
        const Floats8 ex = vx + t * hx, ey = vy + t * hy;
        const Floats8 e2 = ex * ex + ey * ey;
        best = e2 < best ? e2 : best;
    }
    float m = best[0];
    for (int i = 1; i < 8; ++i) m = std::min(m, best[i]);
    return m;
}

// Exact squared distance on the torus from (px, py) to site s: each segment's nearest periodic
// image (exact for segments shorter than half the tile, which any sane site is). When the
// site's whole box lies within half a tile of the query point, the image nearest its centre is
// the nearest for every segment, so the point is wrapped once (and the lane groups serve)
// instead of once per segment.
inline float distance2ToSite(const SiteGeometry& g, int s, float px, float py) {
    float best = kInf;
    const float size = float(g.size), half = 0.5f * size;
    const SiteBox& box = g.box[s];
    const float cx = wrapDelta(box.x - px, size, g.invSize);
    const float cy = wrapDelta(box.y - py, size, g.invSize);
    if (std::abs(cx) + box.reachX < half && std::abs(cy) + box.reachY < half)
        return distance2ToLanes(g.lanes.data() + box.firstLanes, g.lanes.data() + box.endLanes,
                                cx, cy);
    const int first = g.firstSegment[s], end = g.firstSegment[s + 1];
    for (int k = first; k < end; ++k) {
        const Segment& seg = g.segments[k];
        best = std::min(best, segmentDistance2(seg, wrapDelta(seg.mx - px, size, g.invSize),
                                               wrapDelta(seg.my - py, size, g.invSize)));
    }
    return best;
}

SiteGeometry buildGeometry(const SiteSet& sites, int size, bool pointSites) {
    SiteGeometry g;
    g.size = size;
    g.invSize = 1.0f / float(size);
    const float scale = float(size);
    g.firstSegment.reserve(sites.size() + 1);
    float maxPresence = 0.0f;
    for (const Site& site : sites.sites()) maxPresence = std::max(maxPresence, site.depth);
    maxPresence = std::min(maxPresence, 1.0f);
    for (size_t index = 0; index < sites.size(); ++index) {
        const Site& site = sites.sites()[index];
        if (site.vertices.empty())
            throw Error("site " + std::to_string(site.id) + " has no vertices");
        for (const glm::vec2& v : site.vertices)
            if (!std::isfinite(v.x) || !std::isfinite(v.y))
                throw Error("site " + std::to_string(site.id) + " has a non-finite vertex");
        // A site of depth 0 leaves the pattern exactly as if it were absent (also NaN).
        const float presence = std::min(site.depth, 1.0f);
        if (!(presence > 0.0f)) continue;
        g.presence.push_back(presence);
        g.weight.push_back(presence == maxPresence ? 1.0f : presence / maxPresence);
        g.weakCount += presence == maxPresence ? 0 : 1;
        g.siteIndex.push_back(int(index));
        // Shift the site so its first vertex lies in the tile: offsets then stay small.
        const glm::vec2 shift(-std::floor(site.vertices[0].x), -std::floor(site.vertices[0].y));
        const glm::vec2 cog = site.centroid();
        g.firstSegment.push_back(int(g.segments.size()));
        g.cogX.push_back(cog.x * scale);
        g.cogY.push_back(cog.y * scale);
        g.depth.push_back(site.depth);
        auto addPoint = [&](glm::vec2 p) {
            g.segments.push_back({p.x * scale, p.y * scale, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f});
        };
        if (pointSites || site.vertices.size() == 1) {
            addPoint(pointSites ? cog : site.vertices[0] + shift);
            continue;
        }
        for (size_t i = 0; i + 1 < site.vertices.size(); ++i) {
            const glm::vec2 a = (site.vertices[i] + shift) * scale;
            const glm::vec2 b = (site.vertices[i + 1] + shift) * scale;
            const glm::vec2 m = 0.5f * (a + b), h = 0.5f * (b - a);
            const float len2 = h.x * h.x + h.y * h.y;
            g.segments.push_back({m.x, m.y, h.x, h.y, len2 > 1e-12f ? 1.0f / len2 : 0.0f, 0.0f, 0.0f});
        }
    }
    g.firstSegment.push_back(int(g.segments.size()));
    const int siteCount = int(g.firstSegment.size()) - 1;
    for (int s = 0; s < siteCount; ++s) {
        float x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
        for (int k = g.firstSegment[s]; k < g.firstSegment[s + 1]; ++k) {
            const Segment& seg = g.segments[k];
            x0 = std::min(x0, seg.mx - std::abs(seg.hx));
            x1 = std::max(x1, seg.mx + std::abs(seg.hx));
            y0 = std::min(y0, seg.my - std::abs(seg.hy));
            y1 = std::max(y1, seg.my + std::abs(seg.hy));
        }
        const float cx = 0.5f * (x0 + x1), cy = 0.5f * (y0 + y1);
        // Slack for rounding: a texel more than the half extent.
        g.box.push_back({cx, cy, 0.5f * (x1 - x0) + 1.0f, 0.5f * (y1 - y0) + 1.0f, 0, 0});
        for (int k = g.firstSegment[s]; k < g.firstSegment[s + 1]; ++k) {
            g.segments[k].lx = g.segments[k].mx - cx;
            g.segments[k].ly = g.segments[k].my - cy;
        }
    }
    for (int s = 0; s < siteCount; ++s) {
        g.box[s].firstLanes = int32_t(g.lanes.size());
        const int first = g.firstSegment[s], count = g.firstSegment[s + 1] - first;
        for (int k0 = 0; k0 < count; k0 += 8) {
            SegmentLanes group;
            for (int i = 0; i < 8; ++i) {
                const Segment& seg = g.segments[size_t(first + std::min(k0 + i, count - 1))];
                group.lx[i] = seg.lx;
                group.ly[i] = seg.ly;
                group.hx[i] = seg.hx;
                group.hy[i] = seg.hy;
                group.invHalfLen2[i] = seg.invHalfLen2;
            }
            g.lanes.push_back(group);
        }
        g.box[s].endLanes = int32_t(g.lanes.size());
    }
    return g;
}

// Nearest (weighted) site per texel centre, exactly, by blocks of 8×8 texels. Every distance
// function is 1-Lipschitz, so over a block of centre c and radius ρ (centre to its farthest
// texel centre) d_s / w_s lies within ρ / w_s of d_s(c) / w_s: only sites with
// (d_s(c) − ρ) / w_s ≤ U = min_t (d_t(c) + ρ) / w_t can win a texel of the block. Those are
// found through a grid of buckets (sites by box centre) searched ring by ring until no
// farther site can pass, and the block's texels are decided among them a row of eight at a
// time. Keys are d² / w², ties go to the smaller site index (tests compare with brute force,
// plain and weighted, up to 192²).
constexpr int kBlock = 8;
constexpr float kBlockRadius = 3.5f * 1.41421356f + 0.01f;  // + slack for rounding

// Per texel: the key (d² / w²) of its site and the second-nearest candidate with its key
// (findCrossings reuses them for the border function at texel centres; −1 / ∞ when the block
// had one candidate).
struct NearestTwo {
    std::vector<float> key, secondKey;
    std::vector<int32_t> second;
};

// Sites by the bucket of their box centre, `count`² buckets of `size` texels.
struct SiteBuckets {
    int count = 1;
    float size = 1.0f;
    float maxReach = 0.0f;        // the largest box half extent (+1) over the sites
    std::vector<int32_t> first;  // per bucket, plus one end marker: into `sites`
    std::vector<int32_t> sites;
};

SiteBuckets bucketSites(const SiteGeometry& g) {
    SiteBuckets b;
    const int n = g.size, siteCount = int(g.firstSegment.size()) - 1;
    // About one site per bucket, at least 8 texels a side.
    b.count = std::clamp(int(std::sqrt(float(siteCount))), 1, std::max(1, n / 8));
    b.size = float(n) / float(b.count);
    std::vector<int32_t> bucketOf(static_cast<size_t>(siteCount));
    b.first.assign(size_t(b.count) * b.count + 1, 0);
    for (int s = 0; s < siteCount; ++s) {
        const int bx = wrapIndex(int(std::floor(g.box[s].x / b.size)), b.count);
        const int by = wrapIndex(int(std::floor(g.box[s].y / b.size)), b.count);
        bucketOf[size_t(s)] = by * b.count + bx;
        ++b.first[size_t(bucketOf[size_t(s)]) + 1];
        b.maxReach = std::max({b.maxReach, g.box[s].reachX, g.box[s].reachY});
    }
    for (size_t i = 1; i < b.first.size(); ++i) b.first[i] += b.first[i - 1];
    b.sites.resize(size_t(siteCount));
    std::vector<int32_t> fill(b.first.begin(), b.first.end() - 1);
    for (int s = 0; s < siteCount; ++s) b.sites[size_t(fill[size_t(bucketOf[size_t(s)])]++)] = s;
    return b;
}

// The candidates of the block centred at (cx, cy), ascending; `found` is scratch.
__attribute__((target_clones("avx2", "default"))) void blockCandidates(
    const SiteGeometry& g, const SiteBuckets& b, float cx, float cy,
    std::vector<std::pair<int, float>>& found, std::vector<int>& candidates) {
    const float size = float(g.size);
    float upper = kInf;  // U
    found.clear();
    auto consider = [&](int s) {
        const float invW = 1.0f / g.weight[s];
        // A lower bound from the site's box first: most sites of the search end there.
        const SiteBox& box = g.box[s];
        const float bx = std::max(0.0f, std::abs(wrapDelta(box.x - cx, size, g.invSize)) -
                                            (box.reachX - 1.0f));
        const float by = std::max(0.0f, std::abs(wrapDelta(box.y - cy, size, g.invSize)) -
                                            (box.reachY - 1.0f));
        if ((std::sqrt(bx * bx + by * by) - kBlockRadius) * invW > upper) return;
        const float d = std::sqrt(distance2ToSite(g, s, cx, cy));
        upper = std::min(upper, (d + kBlockRadius) * invW);
        found.push_back({s, (d - kBlockRadius) * invW});
    };
    const int bcx = wrapIndex(int(std::floor(cx / b.size)), b.count);
    const int bcy = wrapIndex(int(std::floor(cy / b.size)), b.count);
    const int maxRing = (b.count - 1) / 2;  // rings up to here meet no bucket twice
    bool closed = false;
    for (int ring = 0; ring <= maxRing; ++ring) {
        // Sites of this ring lie at least (ring − 1)·size − maxReach from the centre, and
        // weights ≤ 1 only make them farther.
        closed = float(ring - 1) * b.size - b.maxReach - kBlockRadius > upper;
        if (closed) break;
        for (int dy = -ring; dy <= ring; ++dy)
            for (int dx = -ring; dx <= ring; ++dx) {
                if (std::max(std::abs(dx), std::abs(dy)) != ring) continue;
                const int bucket = wrapIndex(bcy + dy, b.count) * b.count + wrapIndex(bcx + dx, b.count);
                for (int i = b.first[size_t(bucket)]; i < b.first[size_t(bucket) + 1]; ++i)
                    consider(b.sites[size_t(i)]);
            }
    }
    if (!closed && 2 * maxRing + 1 < b.count) {
        // An even bucket count leaves a last row and column the rings did not reach, and the
        // bound is still open (few sites on the tile): consider every site instead.
        found.clear();
        upper = kInf;
        for (int s = 0; s < int(g.firstSegment.size()) - 1; ++s) consider(s);
    }
    candidates.clear();
    for (const auto& [s, lower] : found)
        if (lower <= upper) candidates.push_back(s);
    std::sort(candidates.begin(), candidates.end());
}

// The block's texels (x0.., y0..; w×h of them) against candidates in ascending order.
__attribute__((target_clones("avx2", "default"))) void decideBlock(
    const SiteGeometry& g, int x0, int y0, int w, int h, const int* candidates, int count,
    int32_t* label, NearestTwo& two) {
    const int n = g.size;
    const float size = float(n), half = 0.5f * size;
    const float blockX = float(x0) + 0.5f * float(kBlock), blockY = float(y0) + 0.5f * float(kBlock);
    Floats8 laneX;
    for (int i = 0; i < 8; ++i) laneX[i] = float(x0 + i) + 0.5f;
    Floats8 best[kBlock], second[kBlock];
    Ints8 site[kBlock], secondSite[kBlock];
    for (int r = 0; r < kBlock; ++r) {
        best[r] = second[r] = Floats8{} + kInf;
        site[r] = secondSite[r] = Ints8{} - 1;
    }
    for (int c = 0; c < count; ++c) {
        const int s = candidates[c];
        const float invW2 = 1.0f / (g.weight[s] * g.weight[s]);  // 1 for full sites: key = d²
        // One periodic image of the site serves the whole block when the block lies within half
        // a tile of it (always, but for a handful of sites per tile); else texel by texel.
        const SiteBox& box = g.box[s];
        const float cx = wrapDelta(box.x - blockX, size, g.invSize);
        const float cy = wrapDelta(box.y - blockY, size, g.invSize);
        const float margin = 0.5f * float(kBlock) + 1.0f;
        const bool oneImage = std::abs(cx) + box.reachX + margin < half &&
                              std::abs(cy) + box.reachY + margin < half;
        const float originX = blockX + cx, originY = blockY + cy;  // the box centre's image
        Floats8 d2[kBlock];
        for (int r = 0; r < h; ++r) d2[r] = Floats8{} + kInf;
        if (oneImage) {
            // Segment by segment, then row by row: the lanes' x terms are the same for every
            // row, so only the y terms are per row (the minimum does not depend on the order).
            const Floats8 vx0 = originX - laneX;
            for (int k = g.firstSegment[s], e = g.firstSegment[s + 1]; k < e; ++k) {
                const Segment& seg = g.segments[k];
                const Floats8 vx = vx0 + seg.lx;
                const Floats8 along = vx * seg.hx;
                for (int r = 0; r < h; ++r) {
                    const float vy = (originY - (float(y0 + r) + 0.5f)) + seg.ly;
                    Floats8 t = -(along + vy * seg.hy) * seg.invHalfLen2;
                    t = t < -1.0f ? -1.0f : t;
                    t = t > 1.0f ? 1.0f : t;
                    const Floats8 ex = vx + t * seg.hx, ey = vy + t * seg.hy;
                    const Floats8 e2 = ex * ex + ey * ey;
                    d2[r] = e2 < d2[r] ? e2 : d2[r];
                }
            }
        } else {
            for (int r = 0; r < h; ++r)
                for (int i = 0; i < w; ++i)
                    d2[r][i] = distance2ToSite(g, s, laneX[i], float(y0 + r) + 0.5f);
        }
        for (int r = 0; r < h; ++r) {
            const Floats8 key = d2[r] * invW2;
            const Ints8 closer = key < best[r], closerThanSecond = key < second[r];
            second[r] = closer ? best[r] : (closerThanSecond ? key : second[r]);
            secondSite[r] = closer ? site[r] : (closerThanSecond ? Ints8{} + s : secondSite[r]);
            best[r] = closer ? key : best[r];
            site[r] = closer ? Ints8{} + s : site[r];
        }
    }
    for (int r = 0; r < h; ++r) {
        const size_t at = size_t(y0 + r) * n + x0;
        if (w == kBlock) {  // whole rows of lanes (all but a partial last block)
            storeLanes(label + at, site[r]);
            storeLanes(two.key.data() + at, best[r]);
            storeLanes(two.second.data() + at, secondSite[r]);
            storeLanes(two.secondKey.data() + at, second[r]);
            continue;
        }
        for (int i = 0; i < w; ++i) {
            label[at + i] = site[r][i];
            two.key[at + i] = best[r][i];
            two.second[at + i] = secondSite[r][i];
            two.secondKey[at + i] = second[r][i];
        }
    }
}

void nearestSites(const SiteGeometry& g, std::vector<int32_t>& label, NearestTwo& two,
                  const CancelToken* cancel) {
    const int n = g.size;
    const size_t count = size_t(n) * n;
    label.resize(count);  // every texel is written below
    two.key.resize(count);
    two.secondKey.resize(count);
    two.second.resize(count);
    const SiteBuckets buckets = bucketSites(g);
    const int blocks = (n + kBlock - 1) / kBlock;
    parallelFor(
        0, blocks, 1,
        [&](int64_t b0, int64_t b1) {
            std::vector<std::pair<int, float>> found;
            std::vector<int> candidates;
            for (int64_t by = b0; by < b1; ++by) {
                const int y0 = int(by) * kBlock, h = std::min(kBlock, n - y0);
                for (int x0 = 0; x0 < n; x0 += kBlock) {
                    const int w = std::min(kBlock, n - x0);
                    blockCandidates(g, buckets, float(x0) + 0.5f * float(kBlock),
                                    float(y0) + 0.5f * float(kBlock), found, candidates);
                    decideBlock(g, x0, y0, w, h, candidates.data(), int(candidates.size()),
                                label.data(), two);
                }
            }
        },
        cancel);
}

// A sample of the Voronoi border on a texel edge where the label changes, stored in the texel
// the edge starts from (right and down edges).
struct Crossing {
    float rx, ry;  // position relative to the owning texel's centre
    float depthFactor;
    float strength;  // min(weight) of the two sites: 1 for a "full" crack
    int32_t x;       // the owning texel's column (its row is the list's)
    bool down;       // on the texel's down edge (else its right edge)
};
// Within this distance (texels) the distance is taken to the border polyline through the
// samples; beyond it the nearest sample is as good (error below gap² / 8d ≈ 0.1 texel).
constexpr float kPolylineRefineDistance = 3.0f;

// The border inside one square of four texel centres (marching squares): the segment between
// its two samples, or with three or four samples (a junction) the segments from each sample
// to their mean. Full segments (strength 1) are kept per sample: those of the two squares
// that share its edge, relative to each square's top-left texel centre, ready for the
// point–segment distance; weak ones per square row in absolute texel coordinates for
// weakCracks.
struct BorderSegment {
    float ax, ay, ex, ey;  // start and start → end
    float invLength2;      // 1 / |e|², 0 for a point
    float depthFactor;
};
struct WeakSegment {
    float ax, ay, bx, by;  // texel-centre coordinates
    float depthFactor, strength;
};
// One sample (crossing) with what the distance pass needs of it, found from the texel that
// owns it through one per-texel index.
struct SampleRecord {
    const BorderSegment* segments;  // of its first square, then of its second
    int32_t x, y;                   // the owning texel
    float depthFactor;
    uint8_t firstCount, secondCount;  // 0..4 full segments each
};
struct SampleBorders {
    std::vector<std::vector<BorderSegment>> rows;  // per texel row of the samples
    std::vector<SampleRecord> records;             // every crossing, rows concatenated
    std::vector<int32_t> rowStart;                 // per row, plus one end marker
    // Per texel: the record of its full crossing on the right / down edge (written only
    // where there is one: the transforms' owners).
    std::vector<int32_t> rightSample, downSample;
};
using WeakBorder = std::vector<std::vector<WeakSegment>>;  // per square row

struct CrossingTable {
    std::vector<std::vector<Crossing>> rows;  // per texel row
    std::vector<int32_t> right, down;         // per texel: index into its row's list, or −1
    std::vector<float> rightOffset, downOffset;  // per texel: edge parameter in [0,1], or NaN
};

// f = d_A / w_A − d_B / w_B: negative on A's side of their border.
inline float borderFunction(const SiteGeometry& g, int a, int b, float px, float py) {
    return std::sqrt(distance2ToSite(g, a, px, py)) / g.weight[a] -
           std::sqrt(distance2ToSite(g, b, px, py)) / g.weight[b];
}

}  // namespace

float crackDepthFactor(float centreDistance, float meanSpacing, float depthVariation,
                       float siteDepthA, float siteDepthB) {
    const float r = std::min(centreDistance / std::max(meanSpacing, 1e-12f), 2.0f);
    const float v = std::clamp(depthVariation, 0.0f, 1.0f);
    return std::max(0.0f, std::min(siteDepthA, siteDepthB)) * ((1.0f - v) + v * r * r);
}

namespace {

// f0, f1: the border function at p and p + e.
__attribute__((target_clones("avx2", "default"))) Crossing makeCrossing(
    const SiteGeometry& g, int a, int b, float px, float py, float ex, float ey, float f0,
    float f1, float meanSpacing, float depthVariation) {
    // Regula falsi on f = d_A − d_B along the edge p → p + e (f(p) ≤ 0 ≤ f(p + e)).
    float lo = 0.0f, hi = 1.0f;
    float flo = std::min(0.0f, f0);
    float fhi = std::max(0.0f, f1);
    float t = 0.5f;
    for (int iteration = 0; iteration < 2; ++iteration) {
        t = (fhi - flo) > 1e-12f ? lo + (hi - lo) * (-flo) / (fhi - flo) : 0.5f * (lo + hi);
        if (iteration == 1) break;
        const float ft = borderFunction(g, a, b, px + t * ex, py + t * ey);
        if (ft < 0.0f) lo = t, flo = ft;
        else hi = t, fhi = ft;
    }
    Crossing c;
    c.rx = t * ex;
    c.ry = t * ey;
    const float size = float(g.size);
    const float dx = wrapDelta(g.cogX[b] - g.cogX[a], size, g.invSize);
    const float dy = wrapDelta(g.cogY[b] - g.cogY[a], size, g.invSize);
    c.depthFactor = crackDepthFactor(std::sqrt(dx * dx + dy * dy), meanSpacing, depthVariation,
                                     g.depth[a], g.depth[b]);
    c.strength = std::min(g.weight[a], g.weight[b]);
    return c;
}

void findCrossings(const SiteGeometry& g, const std::vector<int32_t>& label,
                   const NearestTwo& two, float meanSpacing, float depthVariation,
                   CrossingTable& table, const CancelToken* cancel) {
    const int n = g.size;
    // d_s / w_s at texel (x, y): from nearestSites when s is the texel's nearest or
    // second-nearest candidate (the keys are d² / w²), else evaluated.
    auto weightedDistance = [&](int s, int x, int y) {
        const size_t texel = size_t(y) * n + x;
        if (label[texel] == s) return std::sqrt(two.key[texel]);
        if (two.second[texel] == s) return std::sqrt(two.secondKey[texel]);
        return std::sqrt(distance2ToSite(g, s, float(x) + 0.5f, float(y) + 0.5f)) / g.weight[s];
    };
    const size_t count = size_t(n) * n;
    const float none = std::numeric_limits<float>::quiet_NaN();
    table.rows.resize(n);
    table.right.resize(count);  // every texel is written below
    table.down.resize(count);
    table.rightOffset.resize(count);
    table.downOffset.resize(count);
    parallelForRows(
        n,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const int32_t* row = label.data() + size_t(y) * n;
                const int32_t* below = label.data() + size_t(wrapNear(y + 1, n)) * n;
                // Filled as a local vector (keeping the row's capacity): the vector objects
                // of neighbouring rows share cache lines, and growing them in place from two
                // threads turns appends into cache-line transfers.
                std::vector<Crossing> list = std::move(table.rows[y]);
                list.clear();
                for (int x = 0; x < n; ++x) {
                    const int a = row[x];
                    const int right = row[x + 1 < n ? x + 1 : 0], down = below[x];
                    const size_t texel = size_t(y) * n + x;
                    table.right[texel] = table.down[texel] = -1;
                    table.rightOffset[texel] = table.downOffset[texel] = none;
                    if (right == a && down == a) continue;
                    const float px = float(x) + 0.5f, py = float(y) + 0.5f;
                    const float own = weightedDistance(a, x, y);
                    if (right != a) {
                        const int x1 = x + 1 < n ? x + 1 : 0;
                        const float f0 = own - weightedDistance(right, x, y);
                        const float f1 = weightedDistance(a, x1, y) - weightedDistance(right, x1, y);
                        table.right[texel] = int32_t(list.size());
                        list.push_back(makeCrossing(g, a, right, px, py, 1.0f, 0.0f, f0, f1,
                                                    meanSpacing, depthVariation));
                        list.back().x = x;
                        list.back().down = false;
                        if (list.back().strength == 1.0f) table.rightOffset[texel] = list.back().rx;
                    }
                    if (down != a) {
                        const int y1 = wrapNear(y + 1, n);
                        const float f0 = own - weightedDistance(down, x, y);
                        const float f1 = weightedDistance(a, x, y1) - weightedDistance(down, x, y1);
                        table.down[texel] = int32_t(list.size());
                        list.push_back(makeCrossing(g, a, down, px, py, 0.0f, 1.0f, f0, f1,
                                                    meanSpacing, depthVariation));
                        list.back().x = x;
                        list.back().down = true;
                        if (list.back().strength == 1.0f) table.downOffset[texel] = list.back().ry;
                    }
                }
                table.rows[y] = std::move(list);
            }
        },
        cancel);
}

// The segments of square (x, y) (top-left texel centre (x, y)) as
// emit(ax, ay, bx, by, depth factor, strength), relative to that centre.
template <typename Emit>
inline void squareSegments(int n, const CrossingTable& table, int x, int y, Emit&& emit) {
    const int x2 = x + 1 < n ? x + 1 : 0, y2 = wrapNear(y + 1, n);
    const size_t tl = size_t(y) * n + x, tr = size_t(y) * n + x2;
    const size_t bl = size_t(y2) * n + x;
    float px[4], py[4], pf[4], ps[4];
    int k = 0;
    auto add = [&](const std::vector<Crossing>& row, int32_t index, float ox, float oy) {
        if (index < 0) return;
        const Crossing& c = row[index];
        px[k] = ox + c.rx;
        py[k] = oy + c.ry;
        ps[k] = c.strength;
        pf[k++] = c.depthFactor;
    };
    add(table.rows[y], table.right[tl], 0.0f, 0.0f);   // top edge
    add(table.rows[y], table.down[tr], 1.0f, 0.0f);    // right edge
    add(table.rows[y2], table.right[bl], 0.0f, 1.0f);  // bottom edge
    add(table.rows[y], table.down[tl], 0.0f, 0.0f);    // left edge
    if (k == 2) {
        emit(px[0], py[0], px[1], py[1], 0.5f * (pf[0] + pf[1]), std::min(ps[0], ps[1]));
    } else if (k > 2) {
        float jx = 0.0f, jy = 0.0f;
        for (int i = 0; i < k; ++i) jx += px[i], jy += py[i];
        jx /= float(k);
        jy /= float(k);
        for (int i = 0; i < k; ++i) emit(px[i], py[i], jx, jy, pf[i], ps[i]);
    }
}

// The squares that share a sample's edge: a right edge is the top of square (0, 0) and the
// bottom of (0, −1), a down edge the left of (0, 0) and the right of (−1, 0).
inline void sampleSquare(bool down, int side, int& i, int& j) {
    i = down ? -side : 0;
    j = down ? 0 : -side;
}

void buildSampleBorders(int n, const CrossingTable& table, SampleBorders& borders,
                        const CancelToken* cancel) {
    borders.rows.resize(n);
    borders.rowStart.resize(size_t(n) + 1);
    borders.rowStart[0] = 0;
    for (int y = 0; y < n; ++y)
        borders.rowStart[y + 1] = borders.rowStart[y] + int32_t(table.rows[y].size());
    borders.records.resize(size_t(borders.rowStart[n]));
    borders.rightSample.resize(size_t(n) * n);
    borders.downSample.resize(size_t(n) * n);
    parallelForRows(
        n,
        [&](int y0, int y1) {
            std::vector<uint32_t> first;  // per record of the row: its first segment
            for (int y = y0; y < y1; ++y) {
                std::vector<BorderSegment> list = std::move(borders.rows[y]);  // as above
                list.clear();
                first.clear();
                SampleRecord* records = borders.records.data() + borders.rowStart[y];
                for (size_t k = 0; k < table.rows[y].size(); ++k) {
                    const Crossing& c = table.rows[y][k];
                    SampleRecord& r = records[k];
                    r.x = c.x;
                    r.y = y;
                    r.depthFactor = c.depthFactor;
                    r.firstCount = r.secondCount = 0;
                    first.push_back(uint32_t(list.size()));  // the list may still grow
                    if (c.strength != 1.0f) continue;
                    (c.down ? borders.downSample : borders.rightSample)[size_t(y) * n + c.x] =
                        borders.rowStart[y] + int32_t(k);
                    for (int side = 0; side < 2; ++side) {
                        int i, j;
                        sampleSquare(c.down, side, i, j);
                        uint8_t& count = side == 0 ? r.firstCount : r.secondCount;
                        squareSegments(n, table, wrapNear(c.x + i, n), wrapNear(y + j, n),
                                       [&](float ax, float ay, float bx, float by, float factor,
                                           float strength) {
                            if (strength != 1.0f) return;
                            const float ex = bx - ax, ey = by - ay;
                            const float length2 = ex * ex + ey * ey;
                            list.push_back({ax, ay, ex, ey,
                                            length2 > 0.0f ? 1.0f / length2 : 0.0f, factor});
                            ++count;
                        });
                    }
                }
                for (size_t k = 0; k < table.rows[y].size(); ++k)
                    records[k].segments = list.data() + first[k];
                borders.rows[y] = std::move(list);  // moving keeps the data where it is
            }
        },
        cancel);
}

// The weak crossings' segments (absolute texel-centre coordinates), per square row.
void buildWeakBorder(int n, const CrossingTable& table, WeakBorder& weak,
                     const CancelToken* cancel) {
    weak.resize(n);
    parallelForRows(
        n,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                std::vector<WeakSegment>& list = weak[y];
                list.clear();
                for (int x = 0; x < n; ++x) {
                    const float cx = float(x) + 0.5f, cy = float(y) + 0.5f;
                    squareSegments(n, table, x, y,
                                   [&](float ax, float ay, float bx, float by, float factor,
                                       float strength) {
                        if (strength != 1.0f)
                            list.push_back({cx + ax, cy + ay, cx + bx, cy + by, factor,
                                            strength});
                    });
                }
            }
        },
        cancel);
}

// Distance to the border and the depth factor of the nearest crack, per texel: two exact
// transforms find the nearest sample (samples on right edges lie on row lines, those on down
// edges on column lines); near the border the distance is refined to the border polyline in
// the two squares that share that sample's edge.
struct BorderScratch {
    std::vector<float> d2Right, d2Down;
    std::vector<int32_t> ownerRight, ownerDown;
    LineTransformScratch transform;
    SampleBorders samples;
};

void borderDistance(int n, const CrossingTable& table, std::vector<float>& distance,
                    std::vector<float>& depthFactor, BorderScratch& scratch,
                    const CancelToken* cancel) {
    auto& [d2Right, d2Down, ownerRight, ownerDown, transform, samples] = scratch;
    periodicNearestLinePoint(n, n, LineAxis::Rows, table.rightOffset.data(), d2Right, ownerRight,
                             cancel, &transform);
    buildSampleBorders(n, table, samples, cancel);
    distance.resize(size_t(n) * n);
    depthFactor.resize(size_t(n) * n);
    // Rows are combined as soon as the column transform has finished them (still in cache).
    const auto combineRows = [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            for (int x = 0; x < n; ++x) {
                const size_t texel = size_t(y) * n + x;
                const float right = d2Right[texel], down = d2Down[texel];
                const bool useRight = right <= down;
                const int32_t s = useRight ? ownerRight[texel] : ownerDown[texel];
                if (s < 0) {
                    distance[texel] = float(n);
                    depthFactor[texel] = 1.0f;
                    continue;
                }
                const float nearest = std::min(right, down);
                float best = nearest;
                const SampleRecord& sample =
                    samples.records[size_t(useRight ? samples.rightSample[s]
                                                    : samples.downSample[s])];
                float bestFactor = sample.depthFactor;
                if (nearest < kPolylineRefineDistance * kPolylineRefineDistance) {
                    best = kInf;
                    const int ox = wrapOffsetNear(x, sample.x, n);
                    const int oy = wrapOffsetNear(y, sample.y, n);
                    // The segments of the two squares that share the sample's edge: the
                    // nearest point of the border lies on one of them to within the
                    // tests' noise.
                    const BorderSegment* seg = sample.segments;
                    for (int side = 0; side < 2; ++side) {
                        int i, j;
                        sampleSquare(!useRight, side, i, j);
                        // Texel centre relative to the square's origin.
                        const float px = -float(ox + i), py = -float(oy + j);
                        const int count = side == 0 ? sample.firstCount : sample.secondCount;
                        for (int k = 0; k < count; ++k, ++seg) {
                            const float wx = px - seg->ax, wy = py - seg->ay;
                            const float t = std::min(
                                std::max((wx * seg->ex + wy * seg->ey) * seg->invLength2,
                                         0.0f),
                                1.0f);
                            const float qx = wx - t * seg->ex, qz = wy - t * seg->ey;
                            const float d2 = qx * qx + qz * qz;
                            const bool closer = d2 < best;
                            best = closer ? d2 : best;
                            bestFactor = closer ? seg->depthFactor : bestFactor;
                        }
                    }
                    best = std::min(best, nearest);
                }
                distance[texel] = std::sqrt(best);
                depthFactor[texel] = bestFactor;
            }
        }
    };
    periodicNearestLinePoint(n, n, LineAxis::Columns, table.downOffset.data(), d2Down, ownerDown,
                             cancel, &transform, combineRows);
}

// The cracks of weak sites (strength σ < 1, morphing fades them in) are not part of the
// transform above: a faint crack must not hide a full one behind it. Their contribution is
// accumulated per texel near them, exactly, and combined with the full cracks' by the profile
// pass: dome min(dome(d), dome(d_w) + (1 − σ)(1 − dome(d_w))), crack depth the deepest.
struct WeakTexel {
    float dome = 1.0f, crack = 0.0f, distance = kInf, mask = 0.0f, occlusion = 1.0f;
};
struct ProfileShape {
    float halfWidth, depth, bulge, domeRadius, kappa;
    float dome(float d) const {
        const float t = std::min(d / domeRadius, 1.0f);
        return 1.0f - (1.0f - t) * (1.0f - t);
    }
    float profile(float u) const {
        constexpr float ln2 = 0.69314718f;
        return kappa == 2.0f ? std::exp(-ln2 * u * u) : std::exp(-ln2 * std::pow(u, kappa));
    }
    float bottom(float f) const {  // sky seen from the groove bottom, see the profile pass
        const float aspect = depth * std::sqrt(f);
        return 1.0f / std::sqrt(1.0f + aspect * aspect);
    }
};

void weakCracks(int n, const WeakBorder& border, const ProfileShape& shape,
                std::vector<WeakTexel>& weak, const CancelToken* cancel) {
    struct Weak {
        float ax, ay, bx, by;            // absolute texel-centre coordinates
        float factor, strength, h, bottom;
        float reach, profileReach;       // texels: dome radius or profile tail, profile tail
    };
    const float tail = std::pow(30.0f / 0.69314718f, 1.0f / shape.kappa);  // P < e^−30 beyond
    std::vector<Weak> segments;
    for (const std::vector<WeakSegment>& row : border)
        for (const WeakSegment& b : row) {
            const float f = std::max(0.0f, b.depthFactor);
            const float h = std::max(1e-3f, shape.halfWidth * std::sqrt(f));
            segments.push_back({b.ax, b.ay, b.bx, b.by, f, b.strength, h, shape.bottom(f),
                                std::min(std::max(shape.domeRadius, h * tail), 0.5f * n),
                                h * tail});
        }
    weak.assign(size_t(n) * n, WeakTexel{});
    if (segments.empty()) return;
    // Segments per band of kBand rows they reach (wrapped), so a row chunk visits only its own.
    constexpr int kBand = 16;
    const int bands = (n + kBand - 1) / kBand;
    std::vector<std::vector<int>> byBand(static_cast<size_t>(bands));
    for (int i = 0; i < int(segments.size()); ++i) {
        const Weak& w = segments[size_t(i)];
        const int lo = int(std::floor(std::min(w.ay, w.by) - w.reach));
        const int hi = std::min(lo + n - 1, int(std::ceil(std::max(w.ay, w.by) + w.reach)));
        const int first = int(std::floor(float(lo) / kBand));
        const int last = int(std::floor(float(hi) / kBand));
        for (int band = first; band <= last && band < first + bands; ++band)
            byBand[size_t(wrapIndex(band, bands))].push_back(i);
    }
    parallelForRows(
        n,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                WeakTexel* row = weak.data() + size_t(y) * n;
                for (const int i : byBand[size_t(y / kBand)]) {
                    const Weak& w = segments[size_t(i)];
                    // The row's unwrapped position nearest the segment, then the circle's span.
                    const float ymin = std::min(w.ay, w.by), ymax = std::max(w.ay, w.by);
                    float yc = float(y) + 0.5f;
                    yc += float(n) * std::round((0.5f * (ymin + ymax) - yc) / float(n));
                    const float gap = std::max({0.0f, ymin - yc, yc - ymax});
                    if (gap > w.reach) continue;
                    const float span = std::sqrt(w.reach * w.reach - gap * gap);
                    const int xlo = int(std::floor(std::min(w.ax, w.bx) - span - 0.5f));
                    const int xhi =
                        std::min(xlo + n - 1, int(std::ceil(std::max(w.ax, w.bx) + span)));
                    const float ex = w.bx - w.ax, ey = w.by - w.ay;
                    const float len2 = ex * ex + ey * ey;
                    const float wy = yc - w.ay;
                    for (int xx = xlo; xx <= xhi; ++xx) {
                        const float wx = float(xx) + 0.5f - w.ax;
                        const float t =
                            len2 > 0.0f ? std::clamp((wx * ex + wy * ey) / len2, 0.0f, 1.0f) : 0.0f;
                        const float dx = wx - t * ex, dy = wy - t * ey;
                        const float d = std::sqrt(dx * dx + dy * dy);
                        if (d > w.reach) continue;
                        WeakTexel& o = row[wrapIndex(xx, n)];
                        const float dome = shape.dome(d);
                        o.dome = std::min(o.dome, dome + (1.0f - w.strength) * (1.0f - dome));
                        o.distance = std::min(o.distance, d);
                        if (d > w.profileReach) continue;
                        const float profile = shape.profile(d / w.h);
                        o.crack = std::max(o.crack, w.factor * profile);
                        if (w.factor > 0.0f)
                            o.mask = std::max(o.mask, std::clamp(w.h - d + 0.5f, 0.0f, 1.0f));
                        o.occlusion = std::min(o.occlusion, 1.0f - (1.0f - w.bottom) * profile);
                    }
                }
            }
        },
        cancel, kBand);
}

// Separable box blur with wrap-around, radius r, in place (makes the per-crack depth factor
// continuous where the nearest crack changes).
void boxBlurWrapped(int n, int r, std::vector<float>& data, std::vector<float>& tmp,
                    const CancelToken* cancel) {
    if (r <= 0) return;
    r = std::min(r, (n - 1) / 2);
    if (r <= 0) return;
    const float norm = 1.0f / float(2 * r + 1);
    tmp.resize(data.size());
    parallelForRows(
        n,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const float* in = data.data() + size_t(y) * n;
                float* out = tmp.data() + size_t(y) * n;
                float sum = 0.0f;
                for (int d = -r; d <= r; ++d) sum += in[wrapNear(d, n)];
                // The same running sum in three stretches: wrapped on both ends, none inside.
                const int inner0 = std::min(r, n), inner1 = std::max(inner0, n - r - 1);
                int x = 0;
                for (; x < inner0; ++x) {
                    out[x] = sum * norm;
                    sum += in[wrapNear(x + r + 1, n)] - in[wrapNear(x - r, n)];
                }
                for (; x < inner1; ++x) {
                    out[x] = sum * norm;
                    sum += in[x + r + 1] - in[x - r];
                }
                for (; x < n; ++x) {
                    out[x] = sum * norm;
                    sum += in[wrapNear(x + r + 1, n)] - in[wrapNear(x - r, n)];
                }
            }
        },
        cancel);
    constexpr int kStrip = 64;
    parallelFor(
        0, (n + kStrip - 1) / kStrip, 1,
        [&](int64_t s0, int64_t s1) {
            float sum[kStrip];
            for (int64_t s = s0; s < s1; ++s) {
                const int x0 = int(s) * kStrip, w = std::min(kStrip, n - x0);
                std::fill(sum, sum + w, 0.0f);
                for (int d = -r; d <= r; ++d) {
                    const float* in = tmp.data() + size_t(wrapNear(d, n)) * n + x0;
                    for (int i = 0; i < w; ++i) sum[i] += in[i];
                }
                for (int y = 0; y < n; ++y) {
                    float* out = data.data() + size_t(y) * n + x0;
                    const float* add = tmp.data() + size_t(wrapNear(y + r + 1, n)) * n + x0;
                    const float* sub = tmp.data() + size_t(wrapNear(y - r, n)) * n + x0;
                    for (int i = 0; i < w; ++i) {
                        out[i] = sum[i] * norm;
                        sum[i] += add[i] - sub[i];
                    }
                }
            }
        },
        cancel);
}

// The crack profile (docs/procedural.md, "Parameters and formulas") and where it goes.
struct CrackProfile {
    float halfWidth, depth, bulge, domeRadius, kappa;
    bool gaussian;
    float ln2, tail;  // beyond u = tail the profile is below e⁻³⁰: 0
};
struct CrackOutputs {
    float *height, *distance, *cellId, *mask, *occlusion;
};

// The Gaussian crack profile exp(−ln 2 · u²) = 2^(−u²), 0 from u = tail on, for a float or
// eight lanes with the same arithmetic: 2^(−w) = 2^(−n) · 2^f, n the integer nearest w,
// f = n − w in [−½, ½], 2^f by Cephes' exp2f polynomial (relative error ≈ 2·10⁻⁷, no
// branches, no library call).
template <typename V, typename I>
inline void gaussianProfileLanes(const V& u, float tail, V& profile) {
    const V w = u * u;
    const V wc = w < tail * tail ? w : V{} + tail * tail;  // keeps 2^(−n) a normal float
    I n;
    if constexpr (std::is_same_v<V, float>) n = int32_t(wc + 0.5f);
    else n = __builtin_convertvector(wc + 0.5f, I);
    V nf;
    if constexpr (std::is_same_v<V, float>) nf = float(n);
    else nf = __builtin_convertvector(n, V);
    const V f = nf - wc;
    V p = 1.535336188319500e-4f * f + 1.339887440266574e-3f;
    p = p * f + 9.618437357674640e-3f;
    p = p * f + 5.550332471162809e-2f;
    p = p * f + 2.402264791363012e-1f;
    p = p * f + 6.931472028550421e-1f;
    const I bits = (127 - n) << 23;
    V scale;
    std::memcpy(&scale, &bits, sizeof scale);
    const V value = (1.0f + f * p) * scale;
    profile = u >= tail ? V{} : value;
}
inline void gaussianProfile(const float& u, float tail, float& profile) {
    gaussianProfileLanes<float, int32_t>(u, tail, profile);
}
inline void gaussianProfile(const Floats8& u, float tail, Floats8& profile) {
    gaussianProfileLanes<Floats8, Ints8>(u, tail, profile);
}

// Dome, mask, occlusion and height of texels (float or eight lanes): the same arithmetic
// either way.
template <typename V>
inline void plateau(const V& d, const V& h, const V& f, const V& bottom, const V& profile,
                    float domeRadius, float depth, float bulge, float halfWidth, V& dome, V& mask,
                    V& occlusion, V& height) {
    const V zero = V{}, one = V{} + 1.0f;
    const V r = d / domeRadius;
    const V t = one < r ? one : r;  // std::min(r, 1)
    const V edge = h - d + 0.5f;
    const V clamped = edge < zero ? zero : (one < edge ? one : edge);
    const V domeValue = 1.0f - (1.0f - t) * (1.0f - t);
    mask = clamped * (f > zero ? one : zero);
    occlusion = 1.0f - (1.0f - bottom) * profile;
    height = bulge * halfWidth * domeValue - depth * halfWidth * f * profile;
    dome = domeValue;
}

// Texels i0 … i1 − 1 of the five outputs from the distance and depth factor (and the weak
// cracks' contribution, when there are weak sites). In chunks of eight-lane arithmetic; the
// Gaussian profile by gaussianProfile, other sharpnesses by exp() where the profile is not 0.
__attribute__((target_clones("avx2", "default"))) void crackProfiles(
    const CrackProfile& c, size_t i0, size_t i1, const float* distance, const float* factor,
    const int32_t* label, const float* siteIdValue, const WeakTexel* weak,
    const CrackOutputs& out) {
    constexpr size_t kChunk = 256;
    float f[kChunk], h[kChunk], u[kChunk], profile[kChunk], bottom[kChunk], dome[kChunk];
    // Locals, not loads through `c` (the outputs might alias it for all the compiler knows).
    // The plateau loop is written in explicit lanes: GCC did not vectorise it.
    const float halfWidth = c.halfWidth, depth = c.depth, bulge = c.bulge;
    const float domeRadius = c.domeRadius;
    float* const height = out.height;
    float* const crackDistance = out.distance;
    float* const cellId = out.cellId;
    float* const crackMask = out.mask;
    float* const occlusionOut = out.occlusion;
    for (size_t c0 = i0; c0 < i1; c0 += kChunk) {
        const size_t m = std::min(kChunk, i1 - c0);
        const float* d = distance + c0;
        for (size_t k = 0; k < m; ++k) {
            f[k] = std::max(0.0f, factor[c0 + k]);
            h[k] = std::max(1e-3f, halfWidth * std::sqrt(f[k]));  // crack half-width
            u[k] = d[k] / h[k];
            // Cosine-weighted sky seen from the bottom of a groove of aspect depth/half-width a
            // is 1/sqrt(1 + a²); the profile fades it out to the plateau (below).
            const float aspect = depth * std::sqrt(f[k]);
            bottom[k] = 1.0f / std::sqrt(1.0f + aspect * aspect);
        }
        if (c.gaussian) {
            size_t k = 0;
            for (; k + 8 <= m; k += 8) {
                Floats8 uk, pk;
                loadLanes(uk, u + k);
                gaussianProfile(uk, c.tail, pk);
                storeLanes(profile + k, pk);
            }
            for (; k < m; ++k) gaussianProfile(u[k], c.tail, profile[k]);
        } else {
            for (size_t k = 0; k < m; ++k)
                profile[k] = u[k] >= c.tail ? 0.0f : std::exp(-c.ln2 * std::pow(u[k], c.kappa));
        }
        // Dome, mask, occlusion and height; the weak cracks (if any) combine in a loop of
        // their own, so that the others are free of branches.
        size_t k = 0;
        for (; k + 8 <= m; k += 8) {  // eight texels per instruction
            Floats8 dk, hk, fk, bk, pk, domek, mask, occlusion, hgt;
            loadLanes(dk, d + k);
            loadLanes(hk, h + k);
            loadLanes(fk, f + k);
            loadLanes(bk, bottom + k);
            loadLanes(pk, profile + k);
            plateau(dk, hk, fk, bk, pk, domeRadius, depth, bulge, halfWidth, domek, mask,
                    occlusion, hgt);
            const size_t i = c0 + k;
            storeLanes(crackMask + i, mask);
            storeLanes(occlusionOut + i, occlusion);
            storeLanes(height + i, hgt);
            storeLanes(dome + k, domek);  // for the weak cracks below
        }
        for (; k < m; ++k) {
            const size_t i = c0 + k;
            plateau(d[k], h[k], f[k], bottom[k], profile[k], domeRadius, depth, bulge, halfWidth,
                    dome[k], crackMask[i], occlusionOut[i], height[i]);
        }
        for (k = 0; k < m; ++k) {
            crackDistance[c0 + k] = d[k];
            cellId[c0 + k] = siteIdValue[label[c0 + k]];
        }
        if (!weak) continue;
        for (size_t k = 0; k < m; ++k) {
            const size_t i = c0 + k;
            const WeakTexel& w = weak[i];
            height[i] = bulge * halfWidth * std::min(dome[k], w.dome) -
                        depth * halfWidth * std::max(f[k] * profile[k], w.crack);
            crackDistance[i] = std::min(d[k], w.distance);
            crackMask[i] = std::max(crackMask[i], w.mask);
            occlusionOut[i] = std::min(occlusionOut[i], w.occlusion);
        }
    }
}

// Every buffer of one evaluation (about 90 bytes per texel). The most recently used set is kept
// for the next call: re-touching fresh pages costs more than the transforms on the target VMs,
// and dragging a slider evaluates the same size again and again.
struct CrackScratch {
    std::vector<int32_t> label;
    NearestTwo nearestTwo;
    CrossingTable crossings;
    BorderScratch border;
    WeakBorder weakBorder;
    std::vector<float> distance, factor, blurTmp;
    std::vector<WeakTexel> weak;
};

class ScratchPool {
public:
    std::unique_ptr<CrackScratch> acquire() {
        std::lock_guard lock(mutex_);
        return kept_ ? std::move(kept_) : std::make_unique<CrackScratch>();
    }
    void release(std::unique_ptr<CrackScratch> scratch) {
        std::lock_guard lock(mutex_);
        if (!kept_) kept_ = std::move(scratch);
    }

private:
    std::mutex mutex_;
    std::unique_ptr<CrackScratch> kept_;
};

ScratchPool& scratchPool() {
    static ScratchPool pool;
    return pool;
}

}  // namespace

CrackMaps computeVoronoiCracks(const SiteSet& sites, const CrackParams& params,
                               const CancelToken* cancel) {
    const int n = params.resolution;
    if (n < 8) throw Error("resolution must be at least 8 (got " + std::to_string(n) + ")");
    const SiteGeometry g = buildGeometry(sites, n, params.pointSites);
    const int siteCount = int(g.presence.size());  // sites present (depth > 0)

    // Sites count by their presence, so that the spacing (and with it every length of the
    // pattern) changes continuously while morphing fades sites in and out.
    float presentSites = 0.0f;
    for (float p : g.presence) presentSites += p;
    const float meanSpacing = float(n) / std::sqrt(std::max(presentSites, 1.0f));
    const float halfWidth = std::max(0.0f, params.crackWidth) * meanSpacing * 0.5f;  // h0
    const float domeRadius = 0.5f * meanSpacing;

    // The profile pass below writes every texel of the five outputs, so they are not filled
    // first (20 MB of stores at 1024²); without sites they are constant.
    CrackMaps maps;
    if (siteCount == 0) {
        maps.height = Image::single(n, n, "height", params.bulge * halfWidth);
        maps.cellId = Image::single(n, n, "cell_id", -1.0f);
        maps.crackDistance = Image::single(n, n, "distance", float(n));
        maps.crackMask = Image::single(n, n, "mask", 0.0f);
        maps.occlusion = Image::single(n, n, "occlusion", 1.0f);
        return maps;
    }
    maps.height = Image::uninitialised(n, n, {"height"});
    maps.cellId = Image::uninitialised(n, n, {"cell_id"});
    maps.crackDistance = Image::uninitialised(n, n, {"distance"});
    maps.crackMask = Image::uninitialised(n, n, {"mask"});
    maps.occlusion = Image::uninitialised(n, n, {"occlusion"});

    std::unique_ptr<CrackScratch> scratch = scratchPool().acquire();
    struct Release {
        std::unique_ptr<CrackScratch>& s;
        ~Release() { scratchPool().release(std::move(s)); }
    } release{scratch};
    auto& [label, nearestTwo, crossings, border, weakBorder, distance, factor, blurTmp, weak] =
        *scratch;

    // 1. Nearest (weighted) site per texel, exactly.
    nearestSites(g, label, nearestTwo, cancel);

    // 2. Border samples on label-changing texel edges, then distance to them.
    findCrossings(g, label, nearestTwo, meanSpacing, params.depthVariation, crossings, cancel);
    borderDistance(n, crossings, distance, factor, border, cancel);
    boxBlurWrapped(n, std::max(1, int(std::lround(halfWidth))), factor, blurTmp, cancel);

    // 3. Profiles: height, mask, occlusion.
    const float kappa = std::pow(4.0f, std::clamp(params.sharpness, 0.0f, 1.0f));
    const bool gaussian = std::abs(kappa - 2.0f) < 1e-6f;
    const float ln2 = std::log(2.0f);
    const float tail = std::pow(30.0f / ln2, 1.0f / (gaussian ? 2.0f : kappa));
    const float depth = std::max(0.0f, params.depth);
    const bool anyWeak = g.weakCount > 0;
    if (anyWeak) {
        buildWeakBorder(n, crossings, weakBorder, cancel);
        weakCracks(n, weakBorder, {halfWidth, depth, params.bulge, domeRadius,
                                   gaussian ? 2.0f : kappa}, weak, cancel);
    }
    std::vector<float> siteIdValue(siteCount);
    for (int s = 0; s < siteCount; ++s) siteIdValue[s] = float(sites.sites()[g.siteIndex[s]].id);
    const CrackProfile profile{halfWidth, depth, params.bulge, domeRadius, kappa, gaussian,
                               ln2, tail};
    const CrackOutputs out{maps.height.channel(0), maps.crackDistance.channel(0),
                           maps.cellId.channel(0), maps.crackMask.channel(0),
                           maps.occlusion.channel(0)};
    parallelForRows(
        n,
        [&](int y0, int y1) {
            crackProfiles(profile, size_t(y0) * n, size_t(y1) * n, distance.data(),
                          factor.data(), label.data(), siteIdValue.data(),
                          anyWeak ? weak.data() : nullptr, out);
        },
        cancel);
    return maps;
}

}  // namespace mg

#include "distance_transform.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "graph/image.h"
#include "graph/lanes8.h"
#include "graph/parallel.h"

namespace mg {
namespace {

constexpr int kStripWidth = 32;  // columns scanned together (rows of a strip stay in cache)

// Pass 1: per column, the row of the nearest seed on the ring (−1 when the column has none).
void nearestSeedRowPerColumn(int width, int height, const uint8_t* seed, int32_t* nearestRow,
                             const CancelToken* cancel) {
    const int strips = (width + kStripWidth - 1) / kStripWidth;
    parallelFor(
        0, strips, 1,
        [&](int64_t s0, int64_t s1) {
            for (int64_t s = s0; s < s1; ++s) {
                const int x0 = int(s) * kStripWidth;
                const int n = std::min(kStripWidth, width - x0);
                int first[kStripWidth], last[kStripWidth], prev[kStripWidth], next[kStripWidth];
                std::fill(first, first + n, -1);
                std::fill(last, last + n, -1);
                for (int y = 0; y < height; ++y) {
                    const uint8_t* row = seed + size_t(y) * width + x0;
                    for (int i = 0; i < n; ++i)
                        if (row[i]) {
                            if (first[i] < 0) first[i] = y;
                            last[i] = y;
                        }
                }
                // Forward sweep: the previous seed, wrapping round from the column's last one.
                for (int i = 0; i < n; ++i) prev[i] = last[i] - height;
                for (int y = 0; y < height; ++y) {
                    const uint8_t* row = seed + size_t(y) * width + x0;
                    int32_t* out = nearestRow + size_t(y) * width + x0;
                    for (int i = 0; i < n; ++i) {
                        if (row[i]) prev[i] = y;
                        out[i] = prev[i];
                    }
                }
                // Backward sweep: the next seed; keep whichever is nearer (ties: previous).
                for (int i = 0; i < n; ++i) next[i] = first[i] + height;
                for (int y = height - 1; y >= 0; --y) {
                    const uint8_t* row = seed + size_t(y) * width + x0;
                    int32_t* out = nearestRow + size_t(y) * width + x0;
                    for (int i = 0; i < n; ++i) {
                        if (row[i]) next[i] = y;
                        if (first[i] < 0) {
                            out[i] = -1;
                            continue;
                        }
                        const int p = out[i];
                        const int r = (next[i] - y < y - p) ? next[i] : p;
                        out[i] = wrapNear(r, height);
                    }
                }
            }
        },
        cancel);
}

// Lower envelope of the parabolas f[q mod n] + (x − q)² over the ring positions q in
// [−margin, n + margin) (f = ∞: no parabola), Felzenszwalb & Huttenlocher 2012. For every x in
// [0, n), argmin[x] receives the unwrapped q of the lowest parabola (ties: the smaller q).
// Needs at least one finite f; v and z hold n + 2·margin + 2 elements.
void lowerEnvelope(int n, int margin, const float* f, int* v, float* z, int* argmin) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    int k = -1;
    for (int q = -margin; q < n + margin; ++q) {
        const float fq = f[wrapNear(q, n)];
        if (fq == kInf) continue;
        const float hq = fq + float(q) * float(q);
        float s = -kInf;
        while (k >= 0) {
            const int p = v[k];
            s = (hq - (f[wrapNear(p, n)] + float(p) * float(p))) / (2.0f * float(q - p));
            if (s > z[k]) break;
            --k;  // the new parabola hides vertex k everywhere it was lowest
        }
        if (k < 0) s = -kInf;
        ++k;
        v[k] = q;
        z[k] = s;
        z[k + 1] = kInf;
    }
    int j = 0;
    for (int x = 0; x < n; ++x) {
        while (z[j + 1] < float(x)) ++j;
        argmin[x] = v[j];
    }
}

// Short-range alternative to the envelope. Where every texel has a candidate within a few
// texels (dense borders: the crack case), min_q f(q) + (x − q)² is found faster by trying
// q = x ± 1, x ± 2, … for a run of texels at once and stopping when dq² reaches the largest
// best value of the run: exact (no farther q can win, as f ≥ 0), vectorised across the run,
// and in the column direction it reads whole rows, so no transpose is needed. Ties go to the
// smaller q, as in the envelope: a candidate below x wins ties, one above x loses them.
// Used when every f(x) ≤ reach² with reach ≤ kWindowReach (beyond it the envelope is cheaper)
// and 2·reach < n (each q is then met at its cyclic distance first).
constexpr int kWindowReach = 48;
constexpr int kRun = 64;  // texels tried together

bool windowApplies(float maxDistance, int n) {
    return maxDistance <= float(kWindowReach) && 2 * (int(std::ceil(maxDistance)) + 1) < n;
}

// best/who of a run against the candidates f[i] + dd (`orEqual`: ties go to the candidate).
template <bool orEqual>
inline void relaxRun(float* best, int32_t* who, const float* f, const int32_t* owner, float dd) {
    for (int i = 0; i < kRun; i += 8) {
        Floats8 c, b;
        Ints8 o, w;
        loadLanes(c, f + i);
        loadLanes(b, best + i);
        loadLanes(o, owner + i);
        loadLanes(w, who + i);
        c += dd;
        const Ints8 better = orEqual ? (c <= b) : (c < b);
        b = better ? c : b;
        w = better ? o : w;
        storeLanes(best + i, b);
        storeLanes(who + i, w);
    }
}

inline float runMaximum(const float* best) {
    Floats8 m, b;
    loadLanes(m, best);
    for (int i = 8; i < kRun; i += 8) {
        loadLanes(b, best + i);
        m = m > b ? m : b;
    }
    float r = m[0];
    for (int j = 1; j < 8; ++j) r = std::max(r, m[j]);
    return r;
}

// One cyclic line of n values f ≥ 0 with owners, given padded: pf[reach + i] = f(i mod n) for
// i in [−reach, n + reach), then kRun more entries (any finite value); 2·reach < n. Writes d2
// and owner, or returns false (the line is left to the envelope) if some texel's nearest
// candidate may lie reach or more away.
__attribute__((target_clones("avx2", "default"))) bool windowAlongLine(
    int n, int reach, const float* pf, const int32_t* po, float* d2, int32_t* owner) {
    for (int x0 = 0; x0 < n; x0 += kRun) {
        const int m = std::min(kRun, n - x0);
        const float* f = pf + reach + x0;
        const int32_t* o = po + reach + x0;
        float best[kRun];
        int32_t who[kRun];
        for (int i = 0; i < kRun; ++i) {
            best[i] = i < m ? f[i] : 0.0f;  // lanes past the line end stay 0: never the maximum
            who[i] = o[i];
        }
        float worst = runMaximum(best);
        for (int dq = 1; float(dq) * float(dq) < worst; ++dq) {
            if (dq >= reach) return false;
            const float dd = float(dq) * float(dq);
            relaxRun<true>(best, who, f - dq, o - dq, dd);
            relaxRun<false>(best, who, f + dq, o + dq, dd);
            worst = runMaximum(best);
        }
        std::copy(best, best + m, d2 + x0);
        std::copy(who, who + m, owner + x0);
    }
    return true;
}

// Across the rows of a width×height grid: d2(x, y) = min_q f(x, q) + (y − q)², f ≥ 0 row-major,
// every f ≤ reach². Parallel over rows.
__attribute__((target_clones("avx2", "default"))) void windowAcrossRowsChunk(
    int width, int height, int y0, int y1, const float* f, const int32_t* fOwner, float* d2,
    int32_t* owner) {
    for (int y = y0; y < y1; ++y)
        for (int x0 = 0; x0 < width; x0 += kRun) {
            const int m = std::min(kRun, width - x0);
            const size_t at = size_t(y) * width + x0;
            float best[kRun];
            int32_t who[kRun];
            float rowF[kRun];
            int32_t rowO[kRun];
            for (int i = 0; i < kRun; ++i) {
                best[i] = i < m ? f[at + i] : 0.0f;
                who[i] = i < m ? fOwner[at + i] : -1;
                rowF[i] = 0.0f;
                rowO[i] = -1;
            }
            float worst = runMaximum(best);
            for (int dq = 1; float(dq) * float(dq) < worst; ++dq) {
                const float dd = float(dq) * float(dq);
                // Rows above y (smaller q) win ties, rows below lose them.
                const size_t above = size_t(wrapNear(y - dq, height)) * width + x0;
                const size_t below = size_t(wrapNear(y + dq, height)) * width + x0;
                if (m == kRun) {
                    relaxRun<true>(best, who, f + above, fOwner + above, dd);
                    relaxRun<false>(best, who, f + below, fOwner + below, dd);
                } else {  // a short last run: copy the rows' ends into full runs
                    std::copy(f + above, f + above + m, rowF);
                    std::copy(fOwner + above, fOwner + above + m, rowO);
                    relaxRun<true>(best, who, rowF, rowO, dd);
                    std::copy(f + below, f + below + m, rowF);
                    std::copy(fOwner + below, fOwner + below + m, rowO);
                    relaxRun<false>(best, who, rowF, rowO, dd);
                }
                worst = runMaximum(best);
            }
            std::copy(best, best + m, d2 + at);
            std::copy(who, who + m, owner + at);
        }
}

}  // namespace

void periodicNearestSeed(int width, int height, const uint8_t* seed,
                         std::vector<int32_t>& nearestSeed, const CancelToken* cancel,
                         std::vector<int32_t>* scratch) {
    const size_t count = size_t(width) * size_t(height);
    nearestSeed.resize(count);
    if (count == 0) return;
    std::vector<int32_t> localRow;
    std::vector<int32_t>& nearestRow = scratch ? *scratch : localRow;
    nearestRow.resize(count);
    nearestSeedRowPerColumn(width, height, seed, nearestRow.data(), cancel);

    constexpr float kInf = std::numeric_limits<float>::infinity();
    // Pass 2: per row, the lower envelope of g(q)² + (x − q)² over columns q, with the columns
    // repeated on both sides by `margin` (no nearer seed can lie farther away than that).
    parallelForRows(
        height,
        [&](int y0, int y1) {
            const int maxMargin = (width + 1) / 2;
            std::vector<float> g2(width), z(size_t(width) + 2 * maxMargin + 2);
            std::vector<int> v(size_t(width) + 2 * maxMargin + 2), column(width);
            std::vector<float> padded, d2(width);
            std::vector<int32_t> paddedColumn;
            for (int y = y0; y < y1; ++y) {
                const int32_t* rowOfSeed = nearestRow.data() + size_t(y) * width;
                int maxDy = 0;
                bool anyEmpty = false, anySeed = false;
                for (int x = 0; x < width; ++x) {
                    if (rowOfSeed[x] < 0) {
                        g2[x] = kInf;
                        anyEmpty = true;
                        continue;
                    }
                    int dy = std::abs(rowOfSeed[x] - y);
                    dy = std::min(dy, height - dy);
                    g2[x] = float(dy) * float(dy);
                    maxDy = std::max(maxDy, dy);
                    anySeed = true;
                }
                int32_t* out = nearestSeed.data() + size_t(y) * width;
                if (!anySeed) {
                    std::fill_n(out, width, -1);  // no seed at all (every row is the same)
                    continue;
                }
                const int reach = std::min(maxDy + 1, kWindowReach);
                bool windowed = 2 * reach < width;
                if (windowed) {
                    padded.assign(size_t(width) + 2 * reach + kRun, 0.0f);
                    paddedColumn.assign(padded.size(), 0);
                    for (int i = -reach; i < width + reach; ++i) {
                        padded[size_t(i + reach)] = g2[size_t(wrapNear(i, width))];
                        paddedColumn[size_t(i + reach)] = i;  // unwrapped, as from the envelope
                    }
                    windowed = windowAlongLine(width, reach, padded.data(), paddedColumn.data(),
                                               d2.data(), column.data());
                }
                if (!windowed) {
                    const int margin = anyEmpty ? maxMargin : std::min(maxMargin, maxDy + 1);
                    lowerEnvelope(width, margin, g2.data(), v.data(), z.data(), column.data());
                }
                for (int x = 0; x < width; ++x) {
                    const int c = wrapNear(column[x], width);
                    out[x] = rowOfSeed[c] * width + c;
                }
            }
        },
        cancel);
}

namespace {

// Calls body(line, in, inOwner, out, outOwner) for every row (columns == false) or column of a
// width×height grid, each as a contiguous array of its length; columns are gathered and
// scattered in strips so that memory is read row by row.
template <typename Body>
void forEachLine(int width, int height, bool columns, const float* in, const int32_t* inOwner,
                 float* out, int32_t* outOwner, const Body& body, const CancelToken* cancel) {
    if (!columns) {
        parallelForRows(
            height,
            [&](int y0, int y1) {
                for (int y = y0; y < y1; ++y) {
                    const size_t r = size_t(y) * width;
                    body(y, in + r, inOwner ? inOwner + r : nullptr, out + r, outOwner + r);
                }
            },
            cancel);
        return;
    }
    const int strips = (width + kStripWidth - 1) / kStripWidth;
    parallelFor(
        0, strips, 1,
        [&](int64_t s0, int64_t s1) {
            // Per pool thread, reused: no allocation per call. A strip's columns are stored
            // `stride` apart, one cache line more than the height: a power-of-two stride would
            // put the strip's 32 values of a row into the same cache set.
            const size_t stride = size_t(height) + 16;
            thread_local std::vector<float> a, b;
            thread_local std::vector<int32_t> ai, bi;
            a.resize(size_t(kStripWidth) * stride);
            b.resize(a.size());
            ai.resize(a.size());
            bi.resize(a.size());
            for (int64_t s = s0; s < s1; ++s) {
                const int x0 = int(s) * kStripWidth, n = std::min(kStripWidth, width - x0);
                for (int y = 0; y < height; ++y)
                    for (int i = 0; i < n; ++i) {
                        a[size_t(i) * stride + y] = in[size_t(y) * width + x0 + i];
                        if (inOwner) ai[size_t(i) * stride + y] = inOwner[size_t(y) * width + x0 + i];
                    }
                for (int i = 0; i < n; ++i) {
                    const size_t c = size_t(i) * stride;
                    body(x0 + i, a.data() + c, inOwner ? ai.data() + c : nullptr, b.data() + c,
                         bi.data() + c);
                }
                for (int y = 0; y < height; ++y)
                    for (int i = 0; i < n; ++i) {
                        out[size_t(y) * width + x0 + i] = b[size_t(i) * stride + y];
                        outOwner[size_t(y) * width + x0 + i] = bi[size_t(i) * stride + y];
                    }
            }
        },
        cancel);
}

// Along one cyclic line of n texels: texel i may own a point at i + 0.5 + offset[i]. For each
// texel centre j + 0.5: the squared distance to the nearest point and its owner plus
// `ownerBase` (−1, ∞ when none); returns the largest distance. Owner positions are ordered
// (point i lies in [i + 0.5, i + 1.5]), so the nearest point is the last owner p < j or the
// first owner p ≥ j (ties to the former). The owners are listed first (`points`: n entries of
// scratch), then each gap between two is filled without a branch.
float nearestPointOnLine(int n, const float* offset, float* distance2, int32_t* owner,
                         int32_t ownerBase, int32_t* points) {
    int count = 0;
    for (int j = 0; j < n; ++j) {
        points[count] = j;
        count += offset[j] == offset[j] ? 1 : 0;  // not NaN
    }
    if (count == 0) {
        std::fill(distance2, distance2 + n, std::numeric_limits<float>::infinity());
        std::fill(owner, owner + n, -1);
        return std::numeric_limits<float>::infinity();
    }
    const int first = points[0], last = points[count - 1];
    float largest = 0.0f;
    // Texels j in [j0, j1) between the points prev (position prevPos) and next.
    auto fill = [&](int j0, int j1, float prevPos, int32_t prev, float nextPos, int32_t next) {
        prev += ownerBase;
        next += ownerBase;
        for (int j = j0; j < j1; ++j) {
            const float centre = float(j) + 0.5f;
            const float back = centre - prevPos, ahead = nextPos - centre;
            const bool nearer = ahead < back;
            const float d = nearer ? ahead : back;
            largest = d > largest ? d : largest;
            distance2[j] = d * d;
            owner[j] = nearer ? next : prev;
        }
    };
    const float wrappedLast = float(last - n) + 0.5f + offset[last];
    const float wrappedFirst = float(first + n) + 0.5f + offset[first];
    auto position = [&](int p) { return float(p) + 0.5f + offset[p]; };
    fill(0, first + 1, wrappedLast, last, position(first), first);
    for (int i = 0; i + 1 < count; ++i)
        fill(points[i] + 1, points[i + 1] + 1, position(points[i]), points[i],
             position(points[i + 1]), points[i + 1]);
    fill(last + 1, n, position(last), last, wrappedFirst, first);
    return largest;
}

constexpr Ints8 kLaneIndex = {0, 1, 2, 3, 4, 5, 6, 7};

// One strip of nearestPointAlongColumns: columns x0 … x0 + n − 1 (n ≤ kStripWidth); returns
// the largest distance in it.
__attribute__((target_clones("avx2", "default"))) float nearestPointAlongColumnStrip(
    int width, int height, int x0, int n, const float* offset, float* distance, int32_t* owner) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    float largest[kStripWidth];
    std::fill(largest, largest + n, 0.0f);
    int32_t first[kStripWidth], last[kStripWidth];
    float pos[kStripWidth];
    int32_t who[kStripWidth];
    std::fill(first, first + n, -1);
    std::fill(last, last + n, -1);
    // Each column's first and last point, scanning in from both ends only until
    // every column of the strip has one (points are a few rows apart).
    for (int y = 0, found = 0; y < height && found < n; ++y) {
        const float* row = offset + size_t(y) * width + x0;
        for (int i = 0; i < n; ++i)
            if (first[i] < 0 && row[i] == row[i]) first[i] = y, ++found;  // not NaN
    }
    for (int y = height - 1, found = 0; y >= 0 && found < n; --y) {
        const float* row = offset + size_t(y) * width + x0;
        for (int i = 0; i < n; ++i)
            if (last[i] < 0 && row[i] == row[i]) last[i] = y, ++found;
    }
    // Forward: the last point owned before row y (wrapping round from the end).
    for (int i = 0; i < n; ++i) {
        const int l = last[i];
        pos[i] = l < 0 ? -kInf
                       : float(l - height) + 0.5f + offset[size_t(l) * width + x0 + i];
        who[i] = l < 0 ? -1 : int32_t(size_t(l) * width + x0 + i);
    }
    for (int y = 0; y < height; ++y) {
        if (y > 0) {
            const float* prev = offset + size_t(y - 1) * width + x0;
            const float base = float(y - 1) + 0.5f;
            const int32_t index = int32_t(size_t(y - 1) * width + x0);
            for (int i = 0; i < n; ++i) {
                const bool has = prev[i] == prev[i];
                pos[i] = has ? base + prev[i] : pos[i];
                who[i] = has ? index + i : who[i];
            }
        }
        float* out = distance + size_t(y) * width + x0;
        int32_t* outOwner = owner + size_t(y) * width + x0;
        const float centre = float(y) + 0.5f;
        for (int i = 0; i < n; ++i) {
            out[i] = centre - pos[i];
            outOwner[i] = who[i];
        }
    }
    // Backward: the first point owned from row y on; keep whichever is nearer.
    for (int i = 0; i < n; ++i) {
        const int f = first[i];
        pos[i] = f < 0 ? kInf
                       : float(f + height) + 0.5f + offset[size_t(f) * width + x0 + i];
        who[i] = f < 0 ? -1 : int32_t(size_t(f) * width + x0 + i);
    }
    for (int y = height - 1; y >= 0; --y) {
        const float* row = offset + size_t(y) * width + x0;
        float* out = distance + size_t(y) * width + x0;
        int32_t* outOwner = owner + size_t(y) * width + x0;
        const float centre = float(y) + 0.5f;
        const int32_t index = int32_t(size_t(y) * width + x0);
        int i = 0;
        // Eight columns per instruction (the compiler cannot prove that the rows do not
        // overlap the strip's state), then the same arithmetic column by column.
        for (; i + 8 <= n; i += 8) {
            Floats8 r, p, o, l;
            Ints8 w, oo;
            loadLanes(r, row + i);
            loadLanes(p, pos + i);
            loadLanes(o, out + i);
            loadLanes(l, largest + i);
            loadLanes(w, who + i);
            loadLanes(oo, outOwner + i);
            const Ints8 has = r == r;
            p = has ? centre + r : p;
            w = has ? index + i + kLaneIndex : w;
            const Floats8 d = p - centre;
            const Ints8 nearer = d < o;
            const Floats8 best = nearer ? d : o;
            l = best > l ? best : l;
            storeLanes(pos + i, p);
            storeLanes(who + i, w);
            storeLanes(largest + i, l);
            storeLanes(out + i, best * best);
            storeLanes(outOwner + i, nearer ? w : oo);
        }
        for (; i < n; ++i) {
            const bool has = row[i] == row[i];
            pos[i] = has ? centre + row[i] : pos[i];
            who[i] = has ? index + i : who[i];
            const float d = pos[i] - centre;
            const bool nearer = d < out[i];
            const float best = nearer ? d : out[i];
            largest[i] = best > largest[i] ? best : largest[i];
            out[i] = best * best;
            outOwner[i] = nearer ? who[i] : outOwner[i];
        }
    }
    return *std::max_element(largest, largest + n);
}

// nearestPointOnLine for every column at once, row by row in strips of columns (no transpose,
// branch-free lanes), writing squared distances; owners are texel indices. Same arithmetic as
// nearestPointOnLine, so the same bits. Returns the largest distance (∞ for an empty column).
float nearestPointAlongColumns(int width, int height, const float* offset, float* distance2,
                               int32_t* owner, const CancelToken* cancel) {
    float* distance = distance2;  // distances first, squared in the last sweep
    const int strips = (width + kStripWidth - 1) / kStripWidth;
    std::vector<float> stripMax(size_t(strips), 0.0f);
    parallelFor(
        0, strips, 1,
        [&](int64_t s0, int64_t s1) {
            for (int64_t s = s0; s < s1; ++s) {
                const int x0 = int(s) * kStripWidth, n = std::min(kStripWidth, width - x0);
                stripMax[size_t(s)] = nearestPointAlongColumnStrip(width, height, x0, n, offset,
                                                                   distance, owner);
            }
        },
        cancel);
    return *std::max_element(stripMax.begin(), stripMax.end());
}

// Along one cyclic line of n texels: D(j) = min_q f(q) + (j − q)² over integer q, f = g²
// (∞: no candidate), by the lower envelope of parabolas; the owner of the minimising q is
// passed on.
void parabolaEnvelope(int n, const float* f, const int32_t* gOwner, float* d2, int32_t* owner,
                      std::vector<int>& v, std::vector<float>& z, std::vector<int>& arg) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    float maxF = 0.0f;
    bool anyEmpty = false, any = false;
    for (int q = 0; q < n; ++q) {
        if (f[q] == kInf) {
            anyEmpty = true;
            continue;
        }
        maxF = std::max(maxF, f[q]);
        any = true;
    }
    const float maxG = std::sqrt(maxF);
    if (!any) {
        std::fill(d2, d2 + n, kInf);
        std::fill(owner, owner + n, -1);
        return;
    }
    const int maxMargin = (n + 1) / 2;
    const int margin = anyEmpty ? maxMargin : std::min(maxMargin, int(std::ceil(maxG)) + 1);
    v.resize(size_t(n) + 2 * maxMargin + 2);
    z.resize(size_t(n) + 2 * maxMargin + 2);
    arg.resize(n);
    lowerEnvelope(n, margin, f, v.data(), z.data(), arg.data());
    for (int x = 0; x < n; ++x) {
        const int q = wrapNear(arg[x], n);
        const float dx = float(x - arg[x]);
        d2[x] = f[q] + dx * dx;
        owner[x] = gOwner[q];
    }
}

}  // namespace

void periodicNearestLinePoint(int width, int height, LineAxis axis, const float* offset,
                              std::vector<float>& dist2, std::vector<int32_t>& owner,
                              const CancelToken* cancel, LineTransformScratch* scratch,
                              const std::function<void(int, int)>& rowsDone) {
    const size_t count = size_t(width) * size_t(height);
    dist2.resize(count);  // every element is written below
    owner.resize(count);
    if (count == 0) return;
    const bool alongColumns = axis == LineAxis::Columns;
    LineTransformScratch local;
    LineTransformScratch& buffers = scratch ? *scratch : local;
    std::vector<float>& along = buffers.along;
    std::vector<int32_t>& alongOwner = buffers.alongOwner;
    along.resize(count);
    alongOwner.resize(count);
    // Pass 1: along the lines the points lie on, squared; owners become texel indices.
    float maxAlong = 0.0f;  // the largest distance along a line (∞ for a line without points)
    if (alongColumns) {
        maxAlong = nearestPointAlongColumns(width, height, offset, along.data(), alongOwner.data(),
                                            cancel);
    } else {
        std::vector<float> rowMax(size_t(height), 0.0f);
        parallelForRows(
            height,
            [&](int y0, int y1) {
                thread_local std::vector<int32_t> points;
                points.resize(size_t(width));
                for (int y = y0; y < y1; ++y) {
                    const size_t r = size_t(y) * width;
                    rowMax[size_t(y)] =
                        nearestPointOnLine(width, offset + r, along.data() + r,
                                           alongOwner.data() + r, int32_t(r), points.data());
                }
            },
            cancel);
        maxAlong = *std::max_element(rowMax.begin(), rowMax.end());
    }
    // Pass 2: across them, exact with integer line positions: windowed where every texel has a
    // point nearby along its line, else the parabola envelope.
    const int across = alongColumns ? width : height;
    if (!windowApplies(maxAlong, across)) {
        forEachLine(
            width, height, !alongColumns, along.data(), alongOwner.data(), dist2.data(),
            owner.data(),
            [&](int, const float* in, const int32_t* inOwner, float* out, int32_t* outOwner) {
                thread_local std::vector<int> v, arg;
                thread_local std::vector<float> z;
                parabolaEnvelope(across, in, inOwner, out, outOwner, v, z, arg);
            },
            cancel);
        if (rowsDone) parallelForRows(height, rowsDone, cancel);
        return;
    }
    const int reach = int(std::ceil(maxAlong)) + 1;
    if (!alongColumns) {  // points on rows: the window runs across the rows
        parallelForRows(
            height,
            [&](int y0, int y1) {
                windowAcrossRowsChunk(width, height, y0, y1, along.data(), alongOwner.data(),
                                      dist2.data(), owner.data());
                if (rowsDone) rowsDone(y0, y1);
            },
            cancel);
        return;
    }
    parallelForRows(  // points on columns: the window runs along each row
        height,
        [&](int y0, int y1) {
            thread_local std::vector<float> padded;
            thread_local std::vector<int32_t> paddedOwner;
            padded.assign(size_t(width) + 2 * reach + kRun, 0.0f);
            paddedOwner.assign(padded.size(), -1);
            for (int y = y0; y < y1; ++y) {
                const size_t r = size_t(y) * width;
                // The row, with `reach` wrapped values before and after (2·reach < width).
                std::copy_n(along.data() + r + width - reach, reach, padded.data());
                std::copy_n(along.data() + r, width, padded.data() + reach);
                std::copy_n(along.data() + r, reach, padded.data() + reach + width);
                std::copy_n(alongOwner.data() + r + width - reach, reach, paddedOwner.data());
                std::copy_n(alongOwner.data() + r, width, paddedOwner.data() + reach);
                std::copy_n(alongOwner.data() + r, reach, paddedOwner.data() + reach + width);
                // Every distance along ≤ maxAlong < reach: the window always completes.
                windowAlongLine(width, reach, padded.data(), paddedOwner.data(),
                                dist2.data() + r, owner.data() + r);
            }
            if (rowsDone) rowsDone(y0, y1);
        },
        cancel);
}

}  // namespace mg

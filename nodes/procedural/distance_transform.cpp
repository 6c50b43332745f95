#include "distance_transform.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "graph/image.h"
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
                const int margin = anyEmpty ? maxMargin : std::min(maxMargin, maxDy + 1);
                lowerEnvelope(width, margin, g2.data(), v.data(), z.data(), column.data());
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
// texel centre j + 0.5: the distance to the nearest point and its owner (−1, ∞ when none).
// Owner positions are ordered (point i lies in [i + 0.5, i + 1.5]), so the nearest point is
// the last owner before j or the first owner from j on.
void nearestPointOnLine(int n, const float* offset, float* distance, int32_t* owner) {
    int first = -1, last = -1;
    for (int i = 0; i < n; ++i)
        if (!std::isnan(offset[i])) {
            if (first < 0) first = i;
            last = i;
        }
    if (first < 0) {
        std::fill(distance, distance + n, std::numeric_limits<float>::infinity());
        std::fill(owner, owner + n, -1);
        return;
    }
    // Forward: position of the last point owned before j (wrapping round from the end).
    float prevPos = float(last - n) + 0.5f + offset[last];
    int prevOwner = last;
    for (int j = 0; j < n; ++j) {
        if (j > 0 && !std::isnan(offset[j - 1])) {
            prevPos = float(j - 1) + 0.5f + offset[j - 1];
            prevOwner = j - 1;
        }
        distance[j] = (float(j) + 0.5f) - prevPos;
        owner[j] = prevOwner;
    }
    float nextPos = float(first + n) + 0.5f + offset[first];
    int nextOwner = first;
    for (int j = n - 1; j >= 0; --j) {
        if (!std::isnan(offset[j])) {
            nextPos = float(j) + 0.5f + offset[j];
            nextOwner = j;
        }
        const float d = nextPos - (float(j) + 0.5f);
        if (d < distance[j]) {
            distance[j] = d;
            owner[j] = nextOwner;
        }
    }
}

// Along one cyclic line of n texels: D(j) = min_q g(q)² + (j − q)² over integer q (g = ∞: no
// candidate), by the lower envelope of parabolas; the owner of the minimising q is passed on.
void parabolaEnvelope(int n, const float* g, const int32_t* gOwner, float* d2, int32_t* owner,
                      std::vector<int>& v, std::vector<float>& z, float* f, std::vector<int>& arg) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    float maxG = 0.0f;
    bool anyEmpty = false, any = false;
    for (int q = 0; q < n; ++q) {
        if (g[q] == kInf) {
            anyEmpty = true;
            f[q] = kInf;
            continue;
        }
        f[q] = g[q] * g[q];
        maxG = std::max(maxG, g[q]);
        any = true;
    }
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
                              const CancelToken* cancel, LineTransformScratch* scratch) {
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
    // Pass 1: along the lines the points lie on; owners become texel indices.
    forEachLine(
        width, height, alongColumns, offset, nullptr, along.data(), alongOwner.data(),
        [&](int line, const float* in, const int32_t*, float* out, int32_t* outOwner) {
            const int n = alongColumns ? height : width;
            nearestPointOnLine(n, in, out, outOwner);
            for (int i = 0; i < n; ++i)
                if (outOwner[i] >= 0)
                    outOwner[i] = alongColumns ? outOwner[i] * width + line : line * width + outOwner[i];
        },
        cancel);
    // Pass 2: across them, exact with integer line positions.
    forEachLine(
        width, height, !alongColumns, along.data(), alongOwner.data(), dist2.data(), owner.data(),
        [&](int, const float* in, const int32_t* inOwner, float* out, int32_t* outOwner) {
            thread_local std::vector<int> v, arg;
            thread_local std::vector<float> z, f;
            const int n = alongColumns ? width : height;
            f.resize(n);
            parabolaEnvelope(n, in, inOwner, out, outOwner, v, z, f.data(), arg);
        },
        cancel);
}

}  // namespace mg

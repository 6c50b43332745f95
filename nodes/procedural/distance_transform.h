#pragma once
// Exact Euclidean distance transform with nearest-seed labels on a periodic (toroidal) grid.
// Felzenszwalb & Huttenlocher 2012, "Distance Transforms of Sampled Functions": a cyclic 1-D
// nearest-seed scan along columns, then min_q g(q)² + (x − q)² per row. Where every texel has a
// candidate within 48 texels (dense seeds or borders), that minimum is taken by a short-range
// window (q = x ± 1, ± 2, … for 64 texels at once, stopping once dq² exceeds their best:
// exact, vectorised, no transpose); elsewhere by the lower envelope of the parabolas over the
// columns wrapped around by as much as any distance can need. Both give the same distances
// and break ties towards the smaller q. Separable, parallel over column strips and rows;
// deterministic for any thread count (tests/procedural/test_distance_transform: brute force).
#include <cstdint>
#include <functional>
#include <vector>

#include "graph/cancel.h"
#include "graph/image.h"  // wrapNear

namespace mg {

// For every texel of a width×height torus: the linear index (y·width + x) of the nearest seed
// texel (seed[i] != 0), distances between texel centres measured on the torus; -1 everywhere
// when there is no seed. Ties go to the seed found first by the fixed scan order.
// `nearestSeed` is resized to width·height.
// `scratch` (optional) keeps the intermediate buffer between calls.
void periodicNearestSeed(int width, int height, const uint8_t* seed,
                         std::vector<int32_t>& nearestSeed, const CancelToken* cancel = nullptr,
                         std::vector<int32_t>* scratch = nullptr);

// Exact distance to points that lie on texel-centre lines (sub-texel positions along them), on a
// width×height torus. axis Rows: texel (x, y) may own the point (x + 0.5 + offset, y + 0.5);
// Columns: (x + 0.5, y + 0.5 + offset); offset in [0, 1], NaN where the texel owns none.
// The points of one line are 1-D (a cyclic scan finds the nearest along the line), and the
// transform across the lines is the parabola envelope over integer line positions, so the
// result is exact. Per texel centre: squared distance and owner index (−1 without points).
// rowsDone(y0, y1), when given, is called as soon as rows [y0, y1) of the result are final,
// from the thread that computed them (while they are in its cache), possibly concurrently for
// other rows; every row is passed exactly once.
enum class LineAxis { Rows, Columns };
struct LineTransformScratch {  // intermediate buffers, kept between calls by the caller
    std::vector<float> along;
    std::vector<int32_t> alongOwner;
};
void periodicNearestLinePoint(int width, int height, LineAxis axis, const float* offset,
                              std::vector<float>& dist2, std::vector<int32_t>& owner,
                              const CancelToken* cancel = nullptr,
                              LineTransformScratch* scratch = nullptr,
                              const std::function<void(int, int)>& rowsDone = {});

// Signed shortest offset from a to b on a ring of n: in [-n/2, n/2).
inline int wrapOffset(int a, int b, int n) {
    int d = (b - a) % n;
    if (d < -n / 2) d += n;
    if (d >= n - n / 2) d -= n;
    return d;
}
// wrapOffset for a, b in [0, n), without a division (hot loops).
inline int wrapOffsetNear(int a, int b, int n) {
    int d = b - a;
    d += d < -n / 2 ? n : 0;
    d -= d >= n - n / 2 ? n : 0;
    return d;
}

}  // namespace mg

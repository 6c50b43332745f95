#include "nodes/features/mesostructure.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <mutex>
#include <numbers>
#include <numeric>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kPolarPairs = 15;    // (l, |m|) with 0 <= |m| <= l <= 4
constexpr int kTableSize = 1024;   // polar table entries over s = sin(horizon) in [0, 1]

int pairIndex(int l, int m) { return l * (l + 1) / 2 + m; }

double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }

double shNorm(int l, int m) {  // K_l^m, with the √2 of m ≠ 0 folded in
    double k = std::sqrt((2 * l + 1) / (4 * kPi) * factorial(l - m) / factorial(l + m));
    return m == 0 ? k : std::sqrt(2.0) * k;
}

// Associated Legendre P_l^m(x) without the Condon–Shortley phase, for all l, m <= 4.
void legendre(double x, double P[5][5]) {
    double s = std::sqrt(std::max(0.0, 1 - x * x));
    double pmm = 1.0;
    for (int m = 0; m <= 4; ++m) {
        if (m > 0) pmm *= (2 * m - 1) * s;
        P[m][m] = pmm;
        if (m < 4) P[m + 1][m] = x * (2 * m + 1) * pmm;
        for (int l = m + 2; l <= 4; ++l)
            P[l][m] = ((2 * l - 1) * x * P[l - 1][m] - (l + m - 1) * P[l - 2][m]) / (l - m);
    }
}

// table[i][p]: K'_l^m ∫_{s_i}^1 P_l^m(x) dx at s_i = i / (kTableSize - 1), i.e. the polar part
// of the SH projection of a visibility that is 1 from the zenith down to the horizon whose
// elevation has sine s_i. Integrated in θ (a smooth trigonometric polynomial) by Simpson.
struct PolarTable {
    std::vector<std::array<float, 16>> values;
    PolarTable() : values(kTableSize) {
        for (int i = 0; i < kTableSize; ++i) {
            double s = double(i) / (kTableSize - 1);
            double thetaB = std::acos(std::clamp(s, 0.0, 1.0));
            const int n = 64;
            double sum[kPolarPairs] = {};
            for (int k = 0; k <= n; ++k) {
                double t = thetaB * k / n, w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
                double P[5][5];
                legendre(std::cos(t), P);
                for (int l = 0; l <= 4; ++l)
                    for (int m = 0; m <= l; ++m) sum[pairIndex(l, m)] += w * P[l][m] * std::sin(t);
            }
            values[i].fill(0.0f);
            for (int l = 0; l <= 4; ++l)
                for (int m = 0; m <= l; ++m)
                    values[i][pairIndex(l, m)] = float(shNorm(l, m) * sum[pairIndex(l, m)] * thetaB / (3.0 * n));
        }
    }
};

const PolarTable& polarTable() {
    static const PolarTable table;
    return table;
}

// Horizon slopes of one line direction and its opposite, on a w × h torus of heights `hf`.
// The forward direction advances one column (+1) and k/w rows per step, k = round(dy · w)
// (|dy| <= 1; snapping the direction by less than half a row per period, at most
// 0.5/w radians, is far inside the sector each azimuth stands for); the backward direction
// is its opposite. `fwd` / `bwd` (either may be null) receive slope[y * w + x] (every texel is
// written).
//
// With the snapped slope the line that starts at row y0 continues, one period later, as the
// line that starts at row y0 + k: the lines join into gcd(k, h) closed loops around the torus.
// A loop is swept in segments of up to kSegmentLines lines with one line of context on either
// side, so the context costs 2 lines per segment instead of 2 per line. Each step sits at a
// fractional row (heights interpolated between rows); its slope goes to the two texels around
// it with weights 1 − f and f. Forward horizons come from the upper convex hull of the steps
// ahead (a stack swept from the far end, Timonen & Westerholm 2010), backward horizons from
// the hull of the steps behind (swept from the start): each step is pushed and popped at most
// once per sweep, O(1) amortised per texel and direction. Every texel sees at least one
// period ahead (at most kSegmentLines + 1).
constexpr int kSegmentLines = 32;

struct HullPoint {
    float position, height;
};

struct SweepScratch {
    std::vector<float> heights, fwdSegment, bwdSegment;  // one segment's heights and slopes
    std::vector<float> lastRow;
    std::vector<HullPoint> stack;
    std::vector<int> rowOffset;
    std::vector<float> rowFrac;
    std::vector<float> fwdPlane, bwdPlane;  // a transposed task's line slopes
};

// `plane` holds at (x, Y) the slope of the line through column x just above row Y, i.e. of
// the line that starts at row Y − rowOffset[x]; texel (x, Y) blends it (weight 1 − f) with
// the line just below row Y, stored at (x, Y − 1) (weight f). In place, bottom row first.
void linesToTexels(float* plane, int w, int h, const float* rowFrac, std::vector<float>& lastRow) {
    lastRow.assign(plane + size_t(h - 1) * w, plane + size_t(h) * w);
    for (int Y = h - 1; Y >= 0; --Y) {
        float* row = plane + size_t(Y) * w;
        const float* below = Y > 0 ? row - w : lastRow.data();
        for (int x = 0; x < w; ++x) row[x] = rowFrac[x] * below[x] + (1 - rowFrac[x]) * row[x];
    }
}

// The same from `plane` (not modified) into `out`, transposed: texel (x, Y) goes to
// out[x · h + Y]. Per 32 × 32 block: blend rows into a small tile (vectorises), then write the
// tile's columns as contiguous runs of the output. Writing the output column-wise straight
// from the rows put 32 stores a power of two apart into the same few cache sets.
void linesToTexelsTransposed(const float* plane, int w, int h, const float* rowFrac, float* out) {
    constexpr int B = 32;
    alignas(64) float tile[B][B];
    for (int by = 0; by < h; by += B)
        for (int bx = 0; bx < w; bx += B) {
            const int ny = std::min(B, h - by), nx = std::min(B, w - bx);
            for (int i = 0; i < ny; ++i) {
                const int Y = by + i;
                const float* row = plane + size_t(Y) * w + bx;
                const float* below = plane + size_t(Y > 0 ? Y - 1 : h - 1) * w + bx;
                const float* f = rowFrac + bx;
                for (int j = 0; j < nx; ++j) tile[i][j] = f[j] * below[j] + (1 - f[j]) * row[j];
            }
            for (int j = 0; j < nx; ++j) {
                float* dst = out + size_t(bx + j) * h + by;
                for (int i = 0; i < ny; ++i) dst[i] = tile[i][j];
            }
        }
}

// Horizon slopes along one segment of `length` heights, for the steps in [w, end): the upper
// hull of the steps ahead (forward: towards larger j) or behind, kept on `stack`; step j's
// slope goes to dst[j − w]. Hull points under the line from j to the next one are popped: they
// are no horizon for j nor for any step after it in the sweep.
// The hull holds each point's step index and height as floats, side by side: indices are below
// 2²⁴, so distances between them are exact, as they were in int.
template <bool Forward>
void hullSweep(const float* heights, int length, int w, int end, float stepLength,
               HullPoint* stack, float* dst) {
    int top = 0;  // stack[0..top) holds the hull
    const int first = Forward ? length - 1 : 0, last = Forward ? w - 1 : end, step = Forward ? -1 : 1;
    for (int j = first; j != last; j += step) {
        const float hj = heights[j], fj = float(j);
        // Distances from j along the sweep's direction of view (positive).
        auto ahead = [fj](const HullPoint& p) { return Forward ? p.position - fj : fj - p.position; };
        while (top >= 2) {
            const HullPoint& p = stack[top - 1];
            const HullPoint& q = stack[top - 2];
            if ((p.height - hj) * ahead(q) <= (q.height - hj) * ahead(p)) --top;
            else break;
        }
        if (Forward ? j < end : j >= w) {
            float slope = 0.0f;
            if (top >= 1) {
                const HullPoint& p = stack[top - 1];
                slope = (p.height - hj) / (ahead(p) * stepLength);
            }
            dst[j - w] = std::max(slope, 0.0f);
        }
        stack[top++] = {fj, hj};
    }
}

// With `transposedOutput` the slopes go to fwd / bwd in the transposed layout (an h × w grid):
// the sweeps of directions nearer to ±y run on the transposed heights.
void sweepLinePair(const float* hf, int w, int h, double dy, float* fwd, float* bwd,
                   bool transposedOutput, SweepScratch& sc) {
    float* const fwdOut = fwd;
    float* const bwdOut = bwd;
    if (transposedOutput) {  // the lines go to scratch planes first
        sc.fwdPlane.resize(fwd ? size_t(w) * h : 0);
        sc.bwdPlane.resize(bwd ? size_t(w) * h : 0);
        if (fwd) fwd = sc.fwdPlane.data();
        if (bwd) bwd = sc.bwdPlane.data();
    }
    const int k = int(std::lround(dy * w));
    const double dySnapped = double(k) / w;
    const float stepLength = float(std::sqrt(1.0 + dySnapped * dySnapped));
    // Column x of every line is at row offset floor(x·k / w) + f, f = (x·k mod w) / w (exact).
    sc.rowOffset.resize(w);
    sc.rowFrac.resize(w);
    for (int x = 0; x < w; ++x) {
        const int64_t o = int64_t(x) * k;
        const int64_t fo = o >= 0 ? o / w : -((-o + w - 1) / w);
        sc.rowOffset[x] = wrapIndex(int(fo % h), h);
        sc.rowFrac[x] = float(double(o - fo * w) / w);
    }
    const int loops = std::gcd(wrapIndex(k, h), h);  // gcd(0, h) = h: one loop per row
    const int loopLines = h / loops;
    const int segmentLines = std::min(loopLines, kSegmentLines);
    const int maxLength = (segmentLines + 2) * w;
    sc.heights.resize(maxLength);
    sc.stack.resize(maxLength);
    sc.fwdSegment.resize(size_t(segmentLines) * w);
    sc.bwdSegment.resize(size_t(segmentLines) * w);
    float* heights = sc.heights.data();
    HullPoint* stack = sc.stack.data();
    const int* rowOffset = sc.rowOffset.data();
    const float* rowFrac = sc.rowFrac.data();
    // Start row of line i of loop s (i may run one past either end: the loop is closed).
    auto lineRow = [&](int s, int i) { return wrapIndex(int((s + int64_t(wrapIndex(i, loopLines)) * k) % h), h); };
    for (int s = 0; s < loops; ++s) {
        for (int i0 = 0; i0 < loopLines; i0 += segmentLines) {
            const int lines = std::min(segmentLines, loopLines - i0);
            const int length = (lines + 2) * w, end = (lines + 1) * w;  // texels: [w, end)
            for (int i = 0; i < lines + 2; ++i) {
                const int y0 = lineRow(s, i0 - 1 + i);
                float* seg = heights + size_t(i) * w;
                for (int x = 0; x < w; ++x) {
                    int r0 = y0 + rowOffset[x];
                    if (r0 >= h) r0 -= h;
                    const int r1 = r0 + 1 == h ? 0 : r0 + 1;
                    const float h0 = hf[size_t(r0) * w + x], h1 = hf[size_t(r1) * w + x];
                    seg[x] = h0 + rowFrac[x] * (h1 - h0);
                }
            }
            if (fwd) hullSweep<true>(heights, length, w, end, stepLength, stack, sc.fwdSegment.data());
            if (bwd) hullSweep<false>(heights, length, w, end, stepLength, stack, sc.bwdSegment.data());
            // Column x of the line that starts at row y0 passes just below row y0 + rowOffset[x].
            for (int i = 0; i < lines; ++i) {
                const int y0 = lineRow(s, i0 + i);
                const float* f = sc.fwdSegment.data() + size_t(i) * w;
                const float* b = sc.bwdSegment.data() + size_t(i) * w;
                for (int x = 0; x < w; ++x) {
                    int Y = y0 + rowOffset[x];
                    if (Y >= h) Y -= h;
                    if (fwd) fwd[size_t(Y) * w + x] = f[x];
                    if (bwd) bwd[size_t(Y) * w + x] = b[x];
                }
            }
        }
    }
    if (transposedOutput) {
        if (fwd) linesToTexelsTransposed(fwd, w, h, rowFrac, fwdOut);
        if (bwd) linesToTexelsTransposed(bwd, w, h, rowFrac, bwdOut);
    } else {
        if (fwd) linesToTexels(fwd, w, h, rowFrac, sc.lastRow);
        if (bwd) linesToTexels(bwd, w, h, rowFrac, sc.lastRow);
    }
}

// Blocked transpose of a w × h grid (result is h × w).
void transposeInto(const float* src, int w, int h, float* dst) {
    constexpr int B = 32;
    for (int by = 0; by < h; by += B)
        for (int bx = 0; bx < w; bx += B)
            for (int y = by; y < std::min(by + B, h); ++y)
                for (int x = bx; x < std::min(bx + B, w); ++x) dst[size_t(x) * h + y] = src[size_t(y) * w + x];
}

std::vector<float> scaledHeights(const Image& height, float scale) {
    std::vector<float> hf(height.pixelCount());
    const float* src = height.channel(0);
    for (size_t i = 0; i < hf.size(); ++i) {
        hf[i] = src[i] * scale;
        if (!std::isfinite(hf[i])) throw Error("features.mesostructure: the height input holds NaN or infinity");
    }
    return hf;
}

void validate(const Image& height, const MesostructureParams& p) {
    if (height.empty() || height.channelCount() < 1)
        throw Error("features.mesostructure: the height input is empty");
    if (p.azimuths < 4 || p.azimuths > 1024)
        throw Error("features.mesostructure: parameter 'azimuths' must lie in [4, 1024]");
    if (!std::isfinite(p.scale) || p.scale < 0)
        throw Error("features.mesostructure: parameter 'scale' must be finite and >= 0");
}

}  // namespace

std::array<float, kShCoefficients> evalRealSh(float x, float y, float z) {
    std::array<float, kShCoefficients> out{};
    double P[5][5];
    legendre(std::clamp(double(z), -1.0, 1.0), P);
    double phi = std::atan2(double(y), double(x));
    for (int l = 0; l <= 4; ++l) {
        out[l * (l + 1)] = float(shNorm(l, 0) * P[l][0]);
        for (int m = 1; m <= l; ++m) {
            double k = shNorm(l, m) * P[l][m];
            out[l * (l + 1) + m] = float(k * std::cos(m * phi));
            out[l * (l + 1) - m] = float(k * std::sin(m * phi));
        }
    }
    return out;
}

std::vector<std::string> mesostructureChannelNames() {
    std::vector<std::string> names{"height", "normal.x", "normal.y", "normal.z"};
    for (int j = 0; j < kShCoefficients; ++j)
        names.push_back(std::string("occ.sh") + char('0' + j / 10) + char('0' + j % 10));
    return names;
}

namespace {

// acc[x · 32 + q] += w_cos[q] · t and acc[x · 32 + 16 + q] += w_sin[q] · t for the polar
// table value t at each texel's coordinate; with a second sector (indexB non-null) t is
// T(s_A) + sign[q] · T(s_B). The hottest loop of the features: also compiled for AVX2 (same
// IEEE operations, so the same bits) and picked at load time where the CPU has it.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void accumulateSectorRow(const float* table, int w, const int* indexA, const float* fracA,
                         const int* indexB, const float* fracB, const float* pairSign,
                         const float* wc, const float* ws, float* acc) {
    if (indexB) {
        for (int x = 0; x < w; ++x) {
            const float* a0 = table + size_t(indexA[x]) * 16;
            const float* b0 = table + size_t(indexB[x]) * 16;
            const float fa = fracA[x], fb = fracB[x];
            float* c = acc + size_t(x) * 32;
            for (int q = 0; q < 16; ++q) {
                const float ta = a0[q] + fa * (a0[16 + q] - a0[q]);
                const float tb = b0[q] + fb * (b0[16 + q] - b0[q]);
                const float t = ta + pairSign[q] * tb;
                c[q] += wc[q] * t;
                c[16 + q] += ws[q] * t;
            }
        }
    } else {
        for (int x = 0; x < w; ++x) {
            const float* a0 = table + size_t(indexA[x]) * 16;
            const float fa = fracA[x];
            float* c = acc + size_t(x) * 32;
            for (int q = 0; q < 16; ++q) {
                const float t = a0[q] + fa * (a0[16 + q] - a0[q]);
                c[q] += wc[q] * t;
                c[16 + q] += ws[q] * t;
            }
        }
    }
}

// Table position of sin(horizon elevation) = slope / √(1 + slope²) (vectorises).
void tableCoordinates(const float* __restrict slope, int w, int* __restrict index,
                      float* __restrict frac) {
    for (int x = 0; x < w; ++x) {
        const float u = slope[x] / std::sqrt(1.0f + slope[x] * slope[x]) * (kTableSize - 1);
        const int i = std::min(int(u), kTableSize - 2);
        index[x] = i;
        frac[x] = u - float(i);
    }
}

// The row's accumulators (texel-major, 32 lanes) to the SH planes' rows: dst[lane] (null for an
// unused lane) is written by the first batch, added to by later ones. In runs of 16 texels, so
// each plane's cache line is written whole at once: the 25 planes are a power of two apart and
// share cache sets, and touching them texel by texel thrashed the cache.
void emitRow(const float* acc, int w, float* const* dst, bool first) {
    constexpr int kRun = 16;
    for (int x0 = 0; x0 < w; x0 += kRun) {
        const int n = std::min(kRun, w - x0);
        for (int lane = 0; lane < 32; ++lane) {
            if (!dst[lane]) continue;
            float* d = dst[lane] + x0;
            const float* a = acc + size_t(x0) * 32 + lane;
            if (first)
                for (int i = 0; i < n; ++i) d[i] = a[size_t(i) * 32];
            else
                for (int i = 0; i < n; ++i) d[i] += a[size_t(i) * 32];
        }
    }
}

// One unit of sweep work: an azimuth (forward) and optionally its opposite (backward) that
// share line geometry; `transposed` sweeps the transposed grid (directions nearer to ±y).
struct SweepTask {
    int forward = -1, backward = -1;
    bool transposed = false;
    double dy = 0.0;
};

std::vector<SweepTask> sweepTasks(int n) {
    std::vector<SweepTask> tasks;
    auto classify = [n](int k, SweepTask& t) {  // returns whether k is a forward direction
        const double phi = 2 * kPi * k / n, c = std::cos(phi), s = std::sin(phi);
        t.transposed = std::abs(c) < std::abs(s);
        const double major = t.transposed ? s : c, minor = t.transposed ? c : s;
        t.dy = minor / major;  // (±1, ±dy) per step; the backward walk negates both
        return major > 0;
    };
    if (n % 2 == 0) {
        // k and k + n/2 are exact opposites; classify once from k so they always pair.
        for (int k = 0; k < n / 2; ++k) {
            SweepTask t;
            const bool kForward = classify(k, t);
            t.forward = kForward ? k : k + n / 2;
            t.backward = kForward ? k + n / 2 : k;
            tasks.push_back(t);
        }
    } else {
        for (int k = 0; k < n; ++k) {
            SweepTask t;
            (classify(k, t) ? t.forward : t.backward) = k;
            tasks.push_back(t);
        }
    }
    return tasks;
}

// The transposed copy of the heights that tasks nearer to ±y sweep (empty if none does).
std::vector<float> transposedIfNeeded(const std::vector<float>& hf, int w, int h,
                                      const std::vector<SweepTask>& tasks) {
    std::vector<float> hfT;
    if (std::any_of(tasks.begin(), tasks.end(), [](const SweepTask& t) { return t.transposed; })) {
        hfT.resize(size_t(w) * h);
        transposeInto(hf.data(), w, h, hfT.data());
    }
    return hfT;
}

// Runs tasks [first, last): the slopes of azimuth a go to slopes[slot(a) * w * h + y * w + x].
// Tasks run in parallel, each writes only its own azimuths' planes, so the result is the same
// for any thread count.
template <typename Slot>
void sweepTasksInto(const std::vector<float>& hf, const std::vector<float>& hfT, int w, int h,
                    const std::vector<SweepTask>& tasks, int first, int last, Slot slot,
                    float* slopes, const CancelToken* cancel) {
    const size_t plane = size_t(w) * h;
    parallelFor(first, last, 1, [&](int64_t a, int64_t b) {
        // Per worker thread and kept between calls: the scratch holds two planes, and fresh
        // pages cost as much as the sweeps on a VM.
        thread_local SweepScratch scratch;
        for (int64_t i = a; i < b; ++i) {
            const SweepTask& t = tasks[size_t(i)];
            float* fwd = t.forward >= 0 ? slopes + size_t(slot(t.forward)) * plane : nullptr;
            float* bwd = t.backward >= 0 ? slopes + size_t(slot(t.backward)) * plane : nullptr;
            // Directions nearer to ±y sweep the transposed grid; their slopes are transposed
            // back on the way out.
            if (t.transposed) sweepLinePair(hfT.data(), h, w, t.dy, fwd, bwd, true, scratch);
            else sweepLinePair(hf.data(), w, h, t.dy, fwd, bwd, false, scratch);
        }
    }, cancel);
}

}  // namespace

std::vector<float> computeHorizonSlopes(const Image& height, const MesostructureParams& p,
                                        const CancelToken* cancel) {
    validate(height, p);
    const int w = height.width(), h = height.height();
    const std::vector<float> hf = scaledHeights(height, p.scale);
    const std::vector<SweepTask> tasks = sweepTasks(p.azimuths);
    const std::vector<float> hfT = transposedIfNeeded(hf, w, h, tasks);
    std::vector<float> slopes(size_t(p.azimuths) * w * h);
    sweepTasksInto(hf, hfT, w, h, tasks, 0, int(tasks.size()), [](int a) { return a; },
                   slopes.data(), cancel);
    return slopes;
}

Image computeMesostructureFeatures(const Image& height, const MesostructureParams& p,
                                   const CancelToken* cancel, const ProgressFn& progress) {
    validate(height, p);
    const int w = height.width(), h = height.height();
    const int n = p.azimuths;
    Image out(w, h, mesostructureChannelNames());
    std::copy_n(height.channel(0), height.pixelCount(), out.channel(0));
    const std::vector<float> hf = scaledHeights(height, p.scale);
    parallelForRows(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                auto at = [&](int xx, int yy) { return hf[size_t(wrapIndex(yy, h)) * w + wrapIndex(xx, w)]; };
                glm::vec3 nrm = glm::normalize(glm::vec3(-0.5f * (at(x + 1, y) - at(x - 1, y)),
                                                         -0.5f * (at(x, y + 1) - at(x, y - 1)), 1.0f));
                out.at(x, y, 1) = nrm.x, out.at(x, y, 2) = nrm.y, out.at(x, y, 3) = nrm.z;
            }
    }, cancel);
    if (progress) progress(0.05f);

    // Azimuth integrals of sector k (width Δ = 2π/N around φ_k) for m = -4..4 (index m + 4).
    std::vector<std::array<float, 9>> azimuthWeights(n);
    const double delta = 2 * kPi / n;
    for (int k = 0; k < n; ++k) {
        double phi = delta * k;
        azimuthWeights[k][4] = float(delta);
        for (int m = 1; m <= 4; ++m) {
            double f = 2 * std::sin(m * delta / 2) / m;
            azimuthWeights[k][4 + m] = float(f * std::cos(m * phi));
            azimuthWeights[k][4 - m] = float(f * std::sin(m * phi));
        }
    }
    // Per sector, the azimuth weight of each polar pair q = (l, |m|): cos part (m >= 0) and
    // sin part (m > 0), so the inner loop is two 16-lane multiply-adds.
    std::vector<std::array<float, 16>> weightCos(n), weightSin(n);
    int pairL[16] = {}, pairM[16] = {};
    for (int l = 0; l <= 4; ++l)
        for (int m = 0; m <= l; ++m) pairL[pairIndex(l, m)] = l, pairM[pairIndex(l, m)] = m;
    for (int k = 0; k < n; ++k) {
        weightCos[k].fill(0.0f);
        weightSin[k].fill(0.0f);
        for (int q = 0; q < kPolarPairs; ++q) {
            weightCos[k][q] = azimuthWeights[k][4 + pairM[q]];
            if (pairM[q] > 0) weightSin[k][q] = azimuthWeights[k][4 - pairM[q]];
        }
    }
    const float* table = polarTable().values.front().data();  // kTableSize × 16, contiguous
    // Opposite sectors k and k + N/2 (N even) have the same azimuth weights up to (−1)^m, so
    // they are projected together: c += w_k · (T(s_k) ± T(s_{k+N/2})), half the multiply-adds.
    // Sweep task g holds sector group g (the pair k = g, g + N/2; for odd N the sector g).
    const bool paired = n % 2 == 0;
    const std::vector<SweepTask> tasks = sweepTasks(n);
    const int groups = int(tasks.size());
    alignas(64) float pairSign[16];
    for (int q = 0; q < 16; ++q) pairSign[q] = q < kPolarPairs && pairM[q] % 2 ? -1.0f : 1.0f;
    const std::vector<float> hfT = transposedIfNeeded(hf, w, h, tasks);
    // Output channel of accumulator lane q (cos part of pair q) and 16 + q (its sin part).
    int laneChannel[32];
    std::fill(std::begin(laneChannel), std::end(laneChannel), -1);
    for (int q = 0; q < kPolarPairs; ++q) {
        const int l = pairL[q], m = pairM[q];
        laneChannel[q] = 4 + l * (l + 1) + m;
        if (m > 0) laneChannel[16 + q] = 4 + l * (l + 1) - m;
    }

    // Groups are swept and projected in batches: the slopes of one batch live in a buffer
    // reused by the next, and the output's SH planes accumulate across batches. Holding all N
    // slope planes at once would cost N fresh pages per texel row, which on a VM costs as much
    // as the sweeps themselves.
    constexpr int kGroupsPerBatch = 8;
    const int planesPerGroup = paired ? 2 : 1;
    const size_t plane = size_t(w) * h;
    // Uninitialised: the sweeps write every slope of the groups they run.
    std::unique_ptr<float[]> slopes(
        new float[size_t(std::min(groups, kGroupsPerBatch)) * planesPerGroup * plane]);
    for (int g0 = 0; g0 < groups; g0 += kGroupsPerBatch) {
        const int g1 = std::min(groups, g0 + kGroupsPerBatch);
        // Azimuth a's plane in the batch buffer: group-major, forward sector of a pair first.
        auto slot = [&](int a) {
            return paired ? (a % (n / 2) - g0) * 2 + (a >= n / 2 ? 1 : 0) : a - g0;
        };
        sweepTasksInto(hf, hfT, w, h, tasks, g0, g1, slot, slopes.get(), cancel);
        // Per row: sector groups outer, texels inner, so each sector's slopes stream
        // sequentially and the row's accumulators stay in cache.
        parallelForRows(h, [&](int y0, int y1) {
            std::vector<float> acc(size_t(w) * 32);
            std::vector<int> indexA(w), indexB(w);
            std::vector<float> fracA(w), fracB(w);
            for (int y = y0; y < y1; ++y) {
                std::fill(acc.begin(), acc.end(), 0.0f);
                for (int k = g0; k < g1; ++k) {
                    const float* planeA = slopes.get() + size_t(k - g0) * planesPerGroup * plane;
                    tableCoordinates(planeA + size_t(y) * w, w, indexA.data(), fracA.data());
                    const float* wc = weightCos[k].data();
                    const float* ws = weightSin[k].data();
                    if (paired)
                        tableCoordinates(planeA + plane + size_t(y) * w, w, indexB.data(),
                                         fracB.data());
                    accumulateSectorRow(table, w, indexA.data(), fracA.data(),
                                        paired ? indexB.data() : nullptr, fracB.data(),
                                        pairSign, wc, ws, acc.data());
                }
                // The first batch writes the SH planes, later ones add to them (in batch
                // order, so the sums are the same for any thread count).
                float* dst[32];
                for (int lane = 0; lane < 32; ++lane)
                    dst[lane] = laneChannel[lane] >= 0 ? out.row(laneChannel[lane], y) : nullptr;
                emitRow(acc.data(), w, dst, g0 == 0);
            }
        }, cancel, 4);
        if (progress) progress(0.05f + 0.95f * float(g1) / float(groups));
    }
    return out;
}

}  // namespace mg

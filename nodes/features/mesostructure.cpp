#include "nodes/features/mesostructure.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <mutex>
#include <numbers>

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
// The forward direction advances one column (+1) and `dy` rows per step, |dy| <= 1; the
// backward direction is its opposite (−1, −dy), which walks the same lines the other way, so
// one gather of the line heights serves both. `fwd` / `bwd` (either may be null) receive
// slope[y * w + x] (every texel is written).
//
// Line y0 samples step j ∈ [0, 3w) at column j − w and row y0 + (j − w)·dy (bilinear between
// rows); texels are the steps [w, 2w). Forward horizons come from the upper convex hull of the
// steps ahead (a stack swept from the far end, Timonen & Westerholm 2010), backward horizons
// from the hull of the steps behind (swept from the start): each step is pushed and popped at
// most once per sweep, O(1) amortised per texel and direction.
struct SweepScratch {
    std::vector<float> heights, fwdLine, bwdLine, fwdFirst, bwdFirst;
    std::vector<int> stack, rowOffset, column, texelRow;
    std::vector<float> rowFrac, texelFrac;
    std::vector<float> fwdPlane, bwdPlane;  // a transposed task's slopes before transposing
};

void sweepLinePair(const float* hf, int w, int h, double dy, float* fwd, float* bwd,
                   SweepScratch& sc) {
    const size_t rowStride = size_t(w);
    const float stepLength = float(std::sqrt(1.0 + dy * dy));
    const int length = 3 * w;
    sc.heights.resize(length);
    sc.stack.resize(length);
    sc.rowOffset.resize(length);
    sc.column.resize(length);
    sc.rowFrac.resize(length);
    sc.fwdLine.resize(w);
    sc.bwdLine.resize(w);
    sc.fwdFirst.resize(w);
    sc.bwdFirst.resize(w);
    sc.texelRow.resize(w);
    sc.texelFrac.resize(w);
    // Lines differ only by their integer start row: the column, row offset and interpolation
    // weight of step j are shared by all of them.
    for (int j = 0; j < length; ++j) {
        double o = (j - w) * dy, fo = std::floor(o);
        sc.column[j] = wrapIndex(j - w, w);
        sc.rowOffset[j] = wrapIndex(int(fo), h);
        sc.rowFrac[j] = float(o - fo);
    }
    // Texel x of line y0 lies at row y0 + floor(x·dy) + f: it feeds the texels (x, Y) and
    // (x, Y + 1) around it with weights 1 − f and f.
    for (int x = 0; x < w; ++x) {
        sc.texelRow[x] = sc.rowOffset[w + x];
        sc.texelFrac[x] = sc.rowFrac[w + x];
    }
    float* heights = sc.heights.data();
    int* stack = sc.stack.data();
    for (int y0 = 0; y0 < h; ++y0) {
        for (int j = 0; j < length; ++j) {
            int r0 = y0 + sc.rowOffset[j];
            if (r0 >= h) r0 -= h;
            const int r1 = r0 + 1 == h ? 0 : r0 + 1;
            const float h0 = hf[size_t(r0) * w + sc.column[j]];
            const float h1 = hf[size_t(r1) * w + sc.column[j]];
            heights[j] = h0 + sc.rowFrac[j] * (h1 - h0);
        }
        if (fwd) {
            int top = 0;  // stack[0..top) holds the upper hull of the steps ahead
            for (int j = length - 1; j >= w; --j) {
                const float hj = heights[j];
                // Pop hull points under the line from j to the next one: they are no horizon
                // for j nor for any step behind it.
                while (top >= 2) {
                    const int p = stack[top - 1], q = stack[top - 2];
                    if ((heights[p] - hj) * float(q - j) <= (heights[q] - hj) * float(p - j)) --top;
                    else break;
                }
                if (j < 2 * w) {
                    float s = 0.0f;
                    if (top >= 1) {
                        const int p = stack[top - 1];
                        s = (heights[p] - hj) / (float(p - j) * stepLength);
                    }
                    sc.fwdLine[j - w] = std::max(s, 0.0f);
                }
                stack[top++] = j;
            }
        }
        if (bwd) {
            int top = 0;  // the upper hull of the steps behind
            for (int j = 0; j < 2 * w; ++j) {
                const float hj = heights[j];
                while (top >= 2) {
                    const int p = stack[top - 1], q = stack[top - 2];
                    if ((heights[p] - hj) * float(j - q) <= (heights[q] - hj) * float(j - p)) --top;
                    else break;
                }
                if (j >= w) {
                    float s = 0.0f;
                    if (top >= 1) {
                        const int p = stack[top - 1];
                        s = (heights[p] - hj) / (float(j - p) * stepLength);
                    }
                    sc.bwdLine[j - w] = std::max(s, 0.0f);
                }
                stack[top++] = j;
            }
        }
        // Scatter the line into the grid: texel (x, Y) receives (1 − f)·v from this line and
        // f·v from the previous one, which already assigned it, so nothing needs zeroing.
        // Line 0's first terms belong to texels the last line assigns: held back until then.
        for (int x = 0; x < w; ++x) {
            int Y = y0 + sc.texelRow[x];
            if (Y >= h) Y -= h;
            const int Y1 = Y + 1 == h ? 0 : Y + 1;
            const float f = sc.texelFrac[x];
            if (fwd) {
                const float first = (1 - f) * sc.fwdLine[x];
                if (y0 == 0) sc.fwdFirst[x] = first;
                else fwd[Y * rowStride + x] += first;
                fwd[Y1 * rowStride + x] = f * sc.fwdLine[x];
            }
            if (bwd) {
                const float first = (1 - f) * sc.bwdLine[x];
                if (y0 == 0) sc.bwdFirst[x] = first;
                else bwd[Y * rowStride + x] += first;
                bwd[Y1 * rowStride + x] = f * sc.bwdLine[x];
            }
        }
    }
    for (int x = 0; x < w; ++x) {
        const size_t i = sc.texelRow[x] * rowStride + x;  // line 0's row at x
        if (fwd) fwd[i] += sc.fwdFirst[x];
        if (bwd) bwd[i] += sc.bwdFirst[x];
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
            if (!t.transposed) {
                sweepLinePair(hf.data(), w, h, t.dy, fwd, bwd, scratch);
                continue;
            }
            // The transposed grid's slopes are written in its own layout (row-contiguous),
            // then block-transposed: scattering them straight into the output would miss the
            // cache on every texel.
            scratch.fwdPlane.resize(fwd ? plane : 0);
            scratch.bwdPlane.resize(bwd ? plane : 0);
            sweepLinePair(hfT.data(), h, w, t.dy, fwd ? scratch.fwdPlane.data() : nullptr,
                          bwd ? scratch.bwdPlane.data() : nullptr, scratch);
            if (fwd) transposeInto(scratch.fwdPlane.data(), h, w, fwd);
            if (bwd) transposeInto(scratch.bwdPlane.data(), h, w, bwd);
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
            // Table position of sin(horizon elevation) = slope / √(1 + slope²); vectorises.
            auto tableCoordinates = [&](const float* slope, int* index, float* frac) {
                for (int x = 0; x < w; ++x) {
                    const float u =
                        slope[x] / std::sqrt(1.0f + slope[x] * slope[x]) * (kTableSize - 1);
                    const int i = std::min(int(u), kTableSize - 2);
                    index[x] = i;
                    frac[x] = u - float(i);
                }
            };
            for (int y = y0; y < y1; ++y) {
                std::fill(acc.begin(), acc.end(), 0.0f);
                for (int k = g0; k < g1; ++k) {
                    const float* planeA = slopes.get() + size_t(k - g0) * planesPerGroup * plane;
                    tableCoordinates(planeA + size_t(y) * w, indexA.data(), fracA.data());
                    const float* wc = weightCos[k].data();
                    const float* ws = weightSin[k].data();
                    if (paired)
                        tableCoordinates(planeA + plane + size_t(y) * w, indexB.data(),
                                         fracB.data());
                    accumulateSectorRow(table, w, indexA.data(), fracA.data(),
                                        paired ? indexB.data() : nullptr, fracB.data(),
                                        pairSign, wc, ws, acc.data());
                }
                // The first batch writes the SH planes, later ones add to them (in batch
                // order, so the sums are the same for any thread count).
                const bool first = g0 == 0;
                auto emit = [&](int channel, int lane) {
                    float* dst = out.row(channel, y);
                    if (first)
                        for (int x = 0; x < w; ++x) dst[x] = acc[size_t(x) * 32 + lane];
                    else
                        for (int x = 0; x < w; ++x) dst[x] += acc[size_t(x) * 32 + lane];
                };
                for (int q = 0; q < kPolarPairs; ++q) {
                    const int l = pairL[q], m = pairM[q];
                    emit(4 + l * (l + 1) + m, q);
                    if (m > 0) emit(4 + l * (l + 1) - m, 16 + q);
                }
            }
        }, cancel, 4);
        if (progress) progress(0.05f + 0.95f * float(g1) / float(groups));
    }
    return out;
}

}  // namespace mg

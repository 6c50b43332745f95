#include "nodes/synthesis/constraint_synthesis.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <string>
#include <utility>

#include <Imath/half.h>

#include "graph/error.h"
#include "graph/half_lanes.h"
#include "graph/lanes8.h"
#include "graph/parallel.h"
#include "nodes/synthesis/jitter.h"
#include "nodes/synthesis/k_coherence.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define MG_SYNTHESIS_AVX2 1
#endif

namespace mg {

namespace {

// ---- small fixed-size vector helpers (GCC/Clang vector extensions: SSE on x86, NEON on ARM)

typedef float v4 __attribute__((vector_size(16)));
typedef int32_t v4i __attribute__((vector_size(16)));

// (v0 + v1) + (v2 + v3), with two shuffles and two additions instead of three of each.
inline float hsum(v4 v) {
    const v4 pairs = v + __builtin_shuffle(v, v4i{1, 1, 3, 3});  // lanes 0, 2: v0 + v1, v2 + v3
    return pairs[0] + pairs[2];
}

// Eight lanes (graph/lanes8.h): one AVX instruction where the caller is compiled for AVX2
// (the kernels' row functions), two SSE ones otherwise. Lane-wise the same arithmetic as two
// v4 halves, so results do not depend on the instruction set (no FMA anywhere).
inline v4 lowHalf(const Floats8& v) { return v4{v[0], v[1], v[2], v[3]}; }
inline v4 highHalf(const Floats8& v) { return v4{v[4], v[5], v[6], v[7]}; }

// The lane order every distance of the kernels sums its squares in: lanes i and i + 4 of each
// 8-float block of differences t land in lane i, block after block (what a 4-lane loop over
// the floats would sum). The first block starts the sum without adding it to zero (0 + x is x
// for the squares, which are never −0), which the compiler cannot know.
inline v4 addSquares(v4 acc, const Floats8& t, bool firstBlock) {
    const Floats8 t2 = t * t;
    return firstBlock ? lowHalf(t2) + highHalf(t2) : (acc + lowHalf(t2)) + highHalf(t2);
}

// Σ (a − b)² over N floats (a multiple of 8; a in lanes), as four lane sums for hsum.
template <int N>
inline v4 squaredDistance8(const Floats8* a, const float* b) {
    v4 acc{};
    for (int i = 0; i < N / 8; ++i) {
        Floats8 bi;
        loadLanes(bi, b + 8 * i);
        acc = addSquares(acc, a[i] - bi, i == 0);
    }
    return acc;
}

// Σ (t − e)² over P floats in order, one after the other (the guidance error; P a constant,
// so the loop unrolls). Over the zero padding of interleaved vectors it adds exact zeros:
// the sum over their D dimensions, bit for bit.
template <int P>
inline float squaredError(const float* t, const float* e) {
    float s = 0;
    for (int d = 0; d < P; ++d) s += (t[d] - e[d]) * (t[d] - e[d]);
    return s;
}

// ---- packed source coordinates: v << 16 | u (sources are at most 65535 texels wide)

inline uint32_t pack(int u, int v) { return uint32_t(v) << 16 | uint32_t(u); }
inline int coordU(uint32_t c) { return int(c & 0xFFFFu); }
inline int coordV(uint32_t c) { return int(c >> 16); }

struct SourceTorus {
    int W, H;
    int index(uint32_t c) const { return coordV(c) * W + coordU(c); }
    size_t texelCount() const { return size_t(W) * H; }
    uint32_t coord(int32_t index) const { return pack(index % W, index / W); }
    // The index of c shifted by (SX·h, SY·h) for signs SX, SY ∈ {−1, 0, 1} known at compile
    // time, 0 < h < min(W, H): one wrap test per axis instead of two.
    template <int SX, int SY>
    int32_t shiftedIndex(uint32_t c, int h) const {
        int u = coordU(c) + SX * h, v = coordV(c) + SY * h;
        if constexpr (SX < 0) u += u < 0 ? W : 0;
        if constexpr (SX > 0) u -= u >= W ? W : 0;
        if constexpr (SY < 0) v += v < 0 ? H : 0;
        if constexpr (SY > 0) v -= v >= H ? H : 0;
        return v * W + u;
    }
    // Shifts by (du, dv) with |du| < W, |dv| < H.
    uint32_t shift(uint32_t c, int du, int dv) const {
        int u = coordU(c) + du, v = coordV(c) + dv;
        u += u < 0 ? W : 0;
        u -= u >= W ? W : 0;
        v += v < 0 ? H : 0;
        v -= v >= H ? H : 0;
        return pack(u, v);
    }
};

int paddedSize(int n) { return n <= 8 ? 8 : 16; }
constexpr int kMaxRuntimeDims = 16;

uint64_t splitmix(uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// Reads one byte of every cache line in share [y0, y1) of `rows` of a table, so that they
// stream in in order (the hardware prefetchers follow) before the correction kernels read
// them scattered.
template <typename T>
void streamThroughCache(const std::vector<T>& table, int y0, int y1, int rows) {
    const char* p = reinterpret_cast<const char*>(table.data());
    const size_t bytes = table.size() * sizeof(T);
    const size_t begin = bytes * size_t(y0) / size_t(rows) & ~size_t(63);
    const size_t end = y1 == rows ? bytes : bytes * size_t(y1) / size_t(rows) & ~size_t(63);
    for (size_t i = begin; i < end; i += 64) (void)*reinterpret_cast<const volatile char*>(p + i);
}

// Rows y0..y1 of a level's starting coordinates: the coarser level's coordinates `up` (width
// cw; null at the coarsest level: the source origin) upsampled, child (x, y) of texel
// (x/2, y/2) offset by (x & 1, y & 1)·h, then jittered by up to `amplitude` source texels
// (level l's hash of (x, y) and the seed).
void seedRows(const SourceTorus src, const uint32_t* up, int cw, int h, int l, uint64_t seed,
              float amplitude, int Wl, int y0, int y1, uint32_t* out) {
    // An amplitude under half a texel (the finest level's, by default) moves nothing.
    const bool moves = jitterOffset(amplitude, 0) != 0 || jitterOffset(amplitude, 0xFFFFFF) != 0;
    for (int y = y0; y < y1; ++y) {
        uint32_t* row = out + size_t(y) * Wl;
        if (up) {
            const uint32_t* parent = up + size_t(y / 2) * cw;
            const int dv = (y & 1) * h;
            for (int x = 0; x < Wl; ++x) row[x] = src.shift(parent[x / 2], (x & 1) * h, dv);
        } else {
            std::fill(row, row + Wl, 0u);
        }
        if (!moves) continue;
        const uint64_t rowKey = uint64_t(l) << 48 ^ uint64_t(y) << 24;
        for (int x = 0; x < Wl; ++x) {
            const uint64_t r = splitmix(seed ^ splitmix(rowKey ^ uint64_t(x)));
            row[x] = src.shift(row[x], jitterOffset(amplitude, r & 0xFFFFFF),
                               jitterOffset(amplitude, (r >> 32) & 0xFFFFFF));
        }
    }
}

// Planar D-channel image → texel-interleaved, zero-padded to `padded` floats per texel.
template <typename Buffer = std::vector<float>>
Buffer interleave(const Image& img, int padded) {
    const size_t N = img.pixelCount();
    const int D = img.channelCount();
    Buffer out(N * padded);  // every float is written below
    float* const dst = out.data();
    parallelFor(0, int64_t(N), 8192, [&](int64_t i0, int64_t i1) {
        for (int c = 0; c < D; ++c) {
            const float* src = img.channel(c);
            for (int64_t i = i0; i < i1; ++i) dst[size_t(i) * padded + c] = src[i];
        }
        for (int64_t i = i0; i < i1; ++i)
            std::fill(dst + size_t(i) * padded + D, dst + size_t(i + 1) * padded, 0.0f);
    });
    return out;
}

Image deinterleave(const std::vector<float>& data, int width, int height, int dims, int padded) {
    std::vector<std::string> names;
    for (int d = 0; d < dims; ++d) names.push_back("app" + std::to_string(d));
    Image img(width, height, names);
    const size_t N = img.pixelCount();
    for (int d = 0; d < dims; ++d) {
        float* dst = img.channel(d);
        for (size_t i = 0; i < N; ++i) dst[i] = data[i * padded + d];
    }
    return img;
}

// Mean of the 2×2 children (2p + δ, wrapped) of a finer level: the box stack (source, children
// `half` texels apart on the same grid) and the box pyramid (target, half-size grid).
std::vector<float> coarsenStack(const std::vector<float>& finer, int W, int H, int half,
                                int padded) {
    std::vector<float> out(finer.size());
    for (int y = 0; y < H; ++y) {
        const int y2 = (y + half) % H;
        for (int x = 0; x < W; ++x) {
            const int x2 = (x + half) % W;
            const float* a = &finer[(size_t(y) * W + x) * padded];
            const float* b = &finer[(size_t(y) * W + x2) * padded];
            const float* c = &finer[(size_t(y2) * W + x) * padded];
            const float* d = &finer[(size_t(y2) * W + x2) * padded];
            float* o = &out[(size_t(y) * W + x) * padded];
            for (int i = 0; i < padded; ++i) o[i] = ((a[i] + b[i]) + (c[i] + d[i])) * 0.25f;
        }
    }
    return out;
}

PixelBuffer coarsenPyramid(const PixelBuffer& finer, int fw, int fh, int cw, int ch, int padded) {
    PixelBuffer out(size_t(cw) * ch * padded);
    parallelForRows(ch, [&](int ya, int yb) {
        for (int y = ya; y < yb; ++y) {
            const int y0 = (2 * y) % fh, y1 = (2 * y + 1) % fh;
            for (int x = 0; x < cw; ++x) {
                const int x0 = (2 * x) % fw, x1 = (2 * x + 1) % fw;
                const float* a = &finer[(size_t(y0) * fw + x0) * padded];
                const float* b = &finer[(size_t(y0) * fw + x1) * padded];
                const float* c = &finer[(size_t(y1) * fw + x0) * padded];
                const float* d = &finer[(size_t(y1) * fw + x1) * padded];
                float* o = &out[(size_t(y) * cw + x) * padded];
                for (int i = 0; i < padded; ++i) o[i] = ((a[i] + b[i]) + (c[i] + d[i])) * 0.25f;
            }
        }
    }, nullptr, 16);
    return out;
}

int guidanceBinOf(const SynthesisLevel& level, int bins, const float* v) {
    int index = 0, stride = 1;
    for (int d = 0; d < level.guidanceDims; ++d) {
        int b = int((v[d] - level.binLow[d]) * level.binScale[d]);
        b = std::clamp(b, 0, bins - 1);
        index += b * stride;
        stride *= bins;
    }
    return index;
}

void buildGuidanceTable(SynthesisLevel& level, const SynthesisPrecompute& pre) {
    const int bins = pre.params.guidanceBins, M = pre.params.guidanceEntries;
    const int W = pre.width, H = pre.height, P = pre.paddedDims;
    const size_t N = size_t(W) * H;
    level.guidanceDims = std::min(3, pre.dims);
    for (int d = 0; d < level.guidanceDims; ++d) {
        float lo = level.appearance[d], hi = lo;
        for (size_t i = 0; i < N; ++i) {
            lo = std::min(lo, level.appearance[i * P + d]);
            hi = std::max(hi, level.appearance[i * P + d]);
        }
        level.binLow[d] = lo;
        level.binScale[d] = hi > lo ? float(bins) / (hi - lo) : 0.0f;
    }
    int binCount = 1;
    for (int d = 0; d < level.guidanceDims; ++d) binCount *= bins;
    std::vector<std::vector<int32_t>> members(binCount);
    for (int32_t i = 0; i < int32_t(N); ++i)
        members[guidanceBinOf(level, bins, &level.appearance[size_t(i) * P])].push_back(i);
    level.guidanceTable.assign(size_t(binCount) * M, 0);
    // Filled bins take evenly spaced members; empty bins copy the nearest filled bin (breadth-
    // first over the bin grid, seeded in bin order, so the choice is deterministic).
    std::vector<int> sourceBin(binCount, -1);
    std::deque<int> queue;
    for (int b = 0; b < binCount; ++b) {
        const auto& list = members[b];
        if (list.empty()) continue;
        for (int m = 0; m < M; ++m)
            level.guidanceTable[size_t(b) * M + m] = list[size_t(m) * list.size() / M];
        sourceBin[b] = b;
        queue.push_back(b);
    }
    while (!queue.empty()) {
        const int b = queue.front();
        queue.pop_front();
        int stride = 1;
        for (int d = 0; d < level.guidanceDims; ++d, stride *= bins) {
            const int coord = (b / stride) % bins;
            for (int step : {-1, 1}) {
                if (coord + step < 0 || coord + step >= bins) continue;
                const int nbIndex = b + step * stride;
                if (sourceBin[nbIndex] >= 0) continue;
                sourceBin[nbIndex] = sourceBin[b];
                for (int m = 0; m < M; ++m)
                    level.guidanceTable[size_t(nbIndex) * M + m] =
                        level.guidanceTable[size_t(sourceBin[b]) * M + m];
                queue.push_back(nbIndex);
            }
        }
    }
}

// ---- instruction sets

// The correction kernels are compiled twice: for the baseline target and, on x86-64, for AVX2
// with F16C (eight float lanes in one register, eight half floats converted by one
// instruction). Both give the same results: no FMA, and both half conversions are exact.
enum class Isa { Baseline, Avx2F16c };

#ifdef MG_SYNTHESIS_AVX2
// Not always_inline (a target mismatch in the kernel templates, which have no target of their
// own): the AVX2 row functions are `flatten`, so it is inlined there, with the kernels.
__attribute__((target("avx2,f16c"))) inline void loadHalfLanesF16c(Floats8& f,
                                                                    const uint16_t* p) {
    const __m256 v = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
    std::memcpy(&f, &v, sizeof f);
}
#endif

template <Isa I>
[[gnu::always_inline]] inline void loadHalves(Floats8& f, const uint16_t* p) {
#ifdef MG_SYNTHESIS_AVX2
    if constexpr (I == Isa::Avx2F16c) {
        loadHalfLanesF16c(f, p);
        return;
    }
#endif
    loadHalfLanes(f, p);
}

// Squared distance of `query` (RP floats in the units of the scaled half table) to the
// candidate's half-float runtime vector: the compact kernel's distances and the window
// kernels' lower bounds.
template <int RP, Isa I>
[[gnu::always_inline]] inline v4 squaredDistanceToHalves(const Floats8* query,
                                                         const uint16_t* candidate) {
    v4 acc{};
    for (int r = 0; r < RP / 8; ++r) {
        Floats8 c;
        loadHalves<I>(c, candidate + 8 * r);
        acc = addSquares(acc, query[r] - c, r == 0);
    }
    return acc;
}

bool cpuHasAvx2F16c() {
#ifdef MG_SYNTHESIS_AVX2
    static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("f16c");
    return has;
#else
    return false;
#endif
}

// ---- the per-level view the correction kernels read

struct LevelView {
    SourceTorus src;
    int h = 1, k = 1;
    const float* E = nullptr;       // source stack level, N × DP
    const uint16_t* Rh = nullptr;   // source runtime vectors as scaled halves, N × RP
    float halfScale = 1;            // their scale
    float halfBoundSlack = 0;       // window: how far their rounding can move a bound's root
    const int32_t* K = nullptr;     // k-coherence sets, as source texel indices
    const int32_t* G = nullptr;     // guidance table, as source texel indices
    int M = 0;                      // guidance entries per bin
    int Wl = 0, Hl = 0;             // target level size
    const float* T = nullptr;       // target level, Nl × DP
    const int32_t* bin = nullptr;   // guidance bin per target texel
    const float* B = nullptr;       // runtime projection, [r][o][i] (compact query, window bound)
    const float* c = nullptr;       // its constant (RP)
    float guidance = 0, penalty = 1;
    // window mode: sample offsets sorted by ring, in target-level texels and source floats
    const Offset* windowOffsets = nullptr;
    const int* sourceOffsetFloats = nullptr;
    const int* targetOffsets = nullptr;  // dy · Wl + dx
    float windowNorm = 0;  // bound on the norm of a source window vector (rounding slack)
    bool exhaustive = false;
};

constexpr int kCompactSamples = 5;
constexpr int kCompactDx[kCompactSamples] = {0, -1, 1, -1, 1};
constexpr int kCompactDy[kCompactSamples] = {0, -1, -1, 1, 1};

// Lanes 0–3 of vhaddps: (x0 + x1, x2 + x3, y0 + y1, y2 + y3), and the same for lanes 4–7.
[[gnu::always_inline]] inline void pairSums(const Floats8& x, const Floats8& y, Floats8& out) {
    out = __builtin_shufflevector(x, y, 0, 2, 8, 10, 4, 6, 12, 14) +
          __builtin_shufflevector(x, y, 1, 3, 9, 11, 5, 7, 13, 15);
}

// The lane sums of eight vectors as the lanes of one: out[j] = Σ_i a[j][i].
[[gnu::always_inline]] inline void laneSums8(const Floats8* a, Floats8& out) {
    Floats8 p[4], low, high;
    for (int j = 0; j < 4; ++j) pairSums(a[2 * j], a[2 * j + 1], p[j]);
    pairSums(p[0], p[1], low);   // lanes 0–3: a0..a3 over their lanes 0–3; 4–7: over 4–7
    pairSums(p[2], p[3], high);  // the same for a4..a7
    out = __builtin_shufflevector(low, high, 0, 1, 2, 3, 8, 9, 10, 11) +
          __builtin_shufflevector(low, high, 4, 5, 6, 7, 12, 13, 14, 15);
}

// The runtime projection of SAMPLES blended samples x (DP floats each, in lanes) minus its
// constant, in RP floats: the compact query, or a window query's lower-bound projection. Each
// output is the lane sum of the samples times its row of the [r][o][i] basis: a multiply and
// an add per eight inputs and output, where a [o][i][r] basis needs each input broadcast to
// all lanes first (two shuffles per input, from a register).
template <int DP, int RP, int SAMPLES>
[[gnu::always_inline]] inline void projectRuntime(const LevelView& L,
                                                  const Floats8 (&x)[SAMPLES][DP / 8],
                                                  Floats8 (&out)[RP / 8]) {
    for (int r8 = 0; r8 < RP / 8; ++r8) {
        // Eight outputs at a time, sample after sample: each sample is loaded once.
        // Term t is lanes 8t.. of the samples (x[o][i] with t = o · DP / 8 + i).
        constexpr int terms = SAMPLES * DP / 8;
        const Floats8* xt = &x[0][0];
        const float* rows = L.B + size_t(r8) * 8 * SAMPLES * DP;
        Floats8 products[8];
        for (int j = 0; j < 8; ++j) {
            Floats8 b;
            loadLanes(b, rows + size_t(j) * SAMPLES * DP);
            products[j] = xt[0] * b;
        }
        for (int t = 1; t < terms; ++t)
            for (int j = 0; j < 8; ++j) {
                Floats8 b;
                loadLanes(b, rows + size_t(j) * SAMPLES * DP + 8 * t);
                products[j] += xt[t] * b;
            }
        Floats8 c;
        loadLanes(c, L.c + 8 * r8);
        laneSums8(products, out[r8]);
        out[r8] -= c;
    }
}

// Adds `base` (a source texel index) to the distinct candidate bases and prefetches its
// coherent set and runtime vector (the kernels wait on scattered reads; addresses known early
// are fetched early). The test for a duplicate is a scan of the first `scan` entries of
// `bases`, as many as there were earlier calls, so they hold every base so far
// (entries past `count` are −1, no texel index, or a copy of an earlier base): a duplicate is
// written past `count` too and not counted, so there is no branch to mispredict (its
// prefetches fetch lines that are on their way already). The reference kernels keep
// duplicates: a base evaluated again comes later in the scan and ties keep the earlier
// candidate, so the winner is the same, and comparing with them checks the dedupe.
template <int RP, typename V>
[[gnu::always_inline]] inline void addBase(const LevelView& L, int k, const V* vectors,
                                           int32_t base, int32_t* bases, int& count, int scan) {
    bool seen = false;
    for (int i = 0; i < scan; ++i) seen |= bases[i] == base;
    seen &= !L.exhaustive;
    bases[count] = base;  // count ≤ the calls so far < the array's size
    count += !seen;
    __builtin_prefetch(L.K + size_t(base) * k);
    __builtin_prefetch(vectors + size_t(base) * RP);
}

// The guidance candidates (source texel indices) of target texel (x, y), their runtime vectors
// (in `vectors`) prefetched.
template <int RP, typename V>
[[gnu::always_inline]] inline const int32_t* guidanceCandidates(const LevelView& L,
                                                                const V* vectors, int x, int y) {
    const int32_t* guide = L.G + size_t(L.bin[size_t(y) * L.Wl + x]) * L.M;
    for (int m = 0; m < L.M; ++m) __builtin_prefetch(vectors + size_t(guide[m]) * RP);
    return guide;
}

// KC: the k of the k-coherence sets when it is known at compile time (the loops over a set
// unroll), 0 for L.k. I: the instruction set the caller is compiled for.
template <int DP, int RP, int KC, Isa I>
[[gnu::always_inline]] inline uint32_t correctCompact(const LevelView& L, const uint32_t* S,
                                                      int x, int y) {
    const int W = L.Wl, k = KC > 0 ? KC : L.k;
    const int xm = x ? x - 1 : W - 1, xp = x + 1 < W ? x + 1 : 0;
    const int ym = y ? y - 1 : L.Hl - 1, yp = y + 1 < L.Hl ? y + 1 : 0;
    const size_t at[kCompactSamples] = {size_t(y) * W + x, size_t(ym) * W + xm,
                                        size_t(ym) * W + xp, size_t(yp) * W + xm,
                                        size_t(yp) * W + xp};
    uint32_t nb[kCompactSamples];
    for (int o = 0; o < kCompactSamples; ++o) nb[o] = S[at[o]];
    // The kernel is bound by the latency of scattered reads (source texels of the samples,
    // their k-coherence sets, the candidates' runtime vectors): all addresses that are known
    // early are prefetched first, so the misses overlap instead of queueing one by one.
    const float* samples[kCompactSamples];
    for (int o = 0; o < kCompactSamples; ++o) {
        samples[o] = L.E + size_t(L.src.index(nb[o])) * DP;
        __builtin_prefetch(samples[o]);
    }
    // Bases and candidates are source texel indices.
    int32_t bases[kCompactSamples] = {-1, -1, -1, -1, -1};
    int baseCount = 0;
    // Base o: sample o's source texel shifted back by h·o (the offsets' signs are constants),
    // compared with the o bases before it.
    [&]<int... o>(std::integer_sequence<int, o...>) {
        (addBase<RP>(L, k, L.Rh, L.src.shiftedIndex<-kCompactDx[o], -kCompactDy[o]>(nb[o], L.h),
                     bases, baseCount, o),
         ...);
    }(std::make_integer_sequence<int, kCompactSamples>());
    const int32_t* guide = guidanceCandidates<RP>(L, L.Rh, x, y);

    // The query: the projection of the blended neighbourhood (1 − g) N_S + g N_T, in the units
    // of the half-float table (a power of two: exact).
    const float g = L.guidance, ng = 1.0f - g;
    Floats8 blended[kCompactSamples][DP / 8];
    for (int o = 0; o < kCompactSamples; ++o) {
        const float* t = L.T + at[o] * DP;
        for (int i = 0; i < DP / 8; ++i) {
            Floats8 ei, ti;
            loadLanes(ei, samples[o] + 8 * i);
            loadLanes(ti, t + 8 * i);
            blended[o][i] = ei * ng + ti * g;
        }
    }
    Floats8 query[RP / 8];
    projectRuntime<DP, RP, kCompactSamples>(L, blended, query);
    for (int r = 0; r < RP / 8; ++r) query[r] *= L.halfScale;

    // The coherent candidates' runtime vectors, now that their sets have arrived.
    for (int b = 0; b < baseCount; ++b) {
        const int32_t* set = L.K + size_t(bases[b]) * k;
        for (int j = 1; j < k; ++j) __builtin_prefetch(L.Rh + size_t(set[j]) * RP);
    }

    float best = INFINITY;
    int32_t bestIndex = -1;
    auto evaluate = [&](int32_t c, float factor) {
        const float d = hsum(squaredDistanceToHalves<RP, I>(query, L.Rh + size_t(c) * RP)) * factor;
        if (d < best) {
            best = d;
            bestIndex = c;
        }
    };
    for (int b = 0; b < baseCount; ++b) {
        evaluate(bases[b], 1.0f);
        const int32_t* set = L.K + size_t(bases[b]) * k;
        for (int j = 1; j < k; ++j) evaluate(set[j], L.penalty);
    }
    for (int m = 0; m < L.M; ++m) evaluate(guide[m], L.penalty);
    return bestIndex < 0 ? nb[0] : L.src.coord(bestIndex);
}

// The window kernels compare w×w×D vectors (the paper's 200-D for 5×5 × 8) exactly, but first
// bound every candidate from below by the distance of the runtime projections, P q against
// R = P x_c (P: the window PCA's orthonormal axes, so |P (q − x)| ≤ |q − x|): the candidate
// with the least bound is evaluated first and most others are ruled out by their bound alone.
// The winner is the one the plain scan in candidate order picks (least distance, first on
// ties), so results are bit-identical to evaluating every candidate.
template <int DP, int WIN, int RP, int KC, Isa I>
[[gnu::always_inline]] inline uint32_t correctWindow(const LevelView& L, const uint32_t* S,
                                                     int x, int y) {
    constexpr int n = WIN * WIN, reach = WIN / 2;
    constexpr int sources = 9;  // the 3×3 ring: the first 9 ring-sorted offsets
    constexpr int maxCandidates = sources * 64 + 16;  // k ≤ 64, guidance entries ≤ 16
    const int W = L.Wl, k = KC > 0 ? KC : L.k;
    // Like the compact kernel this is bound by the latency of scattered reads, so addresses
    // are prefetched as soon as they are known: the bases' coherent sets, then the candidates'
    // runtime vectors (while the query is gathered and projected).
    // The window's target texels: offsets within the row-major level away from its border.
    size_t at[n];
    if (x >= reach && x + reach < W && y >= reach && y + reach < L.Hl) {
        for (int o = 0; o < n; ++o) at[o] = size_t(y) * W + x + L.targetOffsets[o];
    } else {
        for (int o = 0; o < n; ++o)  // levels are ≥ 2 texels
            at[o] = size_t(wrapNear(y + L.windowOffsets[o].dy, L.Hl)) * W +
                    wrapNear(x + L.windowOffsets[o].dx, W);
    }
    // Bases and candidates are source texel indices.
    uint32_t nb[sources];
    int32_t bases[sources] = {-1, -1, -1, -1, -1, -1, -1, -1, -1};
    int baseCount = 0;
    for (int o = 0; o < sources; ++o) {
        nb[o] = S[at[o]];
        // Compared with the o bases before it (the same o for every texel: no mispredicts).
        addBase<RP>(L, k, L.Rh,
                    L.src.index(L.src.shift(nb[o], -L.h * L.windowOffsets[o].dx,
                                            -L.h * L.windowOffsets[o].dy)),
                    bases, baseCount, o);
    }
    const int32_t* guide = guidanceCandidates<RP>(L, L.Rh, x, y);

    Floats8 q[n][DP / 8];
    const float g = L.guidance, ng = 1.0f - g;
    v4 norm2 = {0, 0, 0, 0};
    for (int o = 0; o < n; ++o) {
        const uint32_t c = o < sources ? nb[o] : S[at[o]];
        const float* e = L.E + size_t(L.src.index(c)) * DP;
        const float* t = L.T + at[o] * DP;
        for (int i = 0; i < DP / 8; ++i) {
            Floats8 ei, ti;
            loadLanes(ei, e + 8 * i);
            loadLanes(ti, t + 8 * i);
            const Floats8 v = ei * ng + ti * g;
            q[o][i] = v;
            const Floats8 v2 = v * v;
            norm2 += lowHalf(v2) + highHalf(v2);
        }
    }

    // The candidates in scan order: each base, then its coherent set, then the guidance bin.
    int32_t coord[maxCandidates];
    float factor[maxCandidates];
    int count = 0;
    for (int b = 0; b < baseCount; ++b) {
        coord[count] = bases[b];
        factor[count++] = 1.0f;
        const int32_t* set = L.K + size_t(bases[b]) * k;
        for (int j = 1; j < k; ++j) {
            __builtin_prefetch(L.Rh + size_t(set[j]) * RP);
            coord[count] = set[j];
            factor[count++] = L.penalty;
        }
    }
    for (int m = 0; m < L.M; ++m) {
        coord[count] = guide[m];
        factor[count++] = L.penalty;
    }

    // Lower bounds |P q − R_c|² (unweighted) and the first candidate to evaluate. R_c is read
    // from the half copy (half the bytes of the table that every candidate touches), so the
    // bounds are in its units: × halfScale², a power of two (exact); its rounding is allowed
    // for below (halfBoundSlack).
    Floats8 qr[RP / 8];
    projectRuntime<DP, RP, n>(L, q, qr);
    for (int r = 0; r < RP / 8; ++r) qr[r] *= L.halfScale;
    float bound[maxCandidates];
    int first = 0;
    // The least weighted bound so far, in a register: comparing against bound[first] ·
    // factor[first] re-read through `first` made every candidate wait for the previous one.
    float firstKey = INFINITY;
    for (int c = 0; c < count; ++c) {
        bound[c] = hsum(squaredDistanceToHalves<RP, I>(qr, L.Rh + size_t(coord[c]) * RP));
        const float key = bound[c] * factor[c];
        if (key < firstKey) {
            firstKey = key;
            first = c;
        }
    }
    // Rounding: the bound and the distance are sums of terms as large as the vectors, so a
    // bound is trusted only to a small fraction of their norms; the half copy of R_c moves
    // the bound's root by at most halfBoundSlack more.
    const float slack = 1e-4f * (std::sqrt(hsum(norm2)) + L.windowNorm) + L.halfBoundSlack;

    const int margin = reach * L.h;
    float best = INFINITY;
    int bestIndex = -1;
    // Candidate c's cost, made the best if it is less (or equal and earlier in scan order);
    // given up once its partial sum shows it cannot be.
    auto evaluate = [&](int c) {
        const int cu = coord[c] % L.src.W, cv = coord[c] / L.src.W;
        const bool interior = cu >= margin && cu + margin < L.src.W && cv >= margin &&
                              cv + margin < L.src.H;
        const float* centre = L.E + size_t(coord[c]) * DP;
        v4 acc = {0, 0, 0, 0};
        // Sums the samples four at a time and returns false as soon as the partial sum shows
        // that c cannot win (exact early termination: the partial sum only grows).
        auto sum = [&](auto sampleAt) {
            int o = 0;
            for (; o + 4 <= n; o += 4) {
                for (int i = o; i < o + 4; ++i) acc += squaredDistance8<DP>(q[i], sampleAt(i));
                const float partial = hsum(acc) * factor[c];
                if (partial > best || (partial == best && c > bestIndex)) return false;
            }
            for (; o < n; ++o) acc += squaredDistance8<DP>(q[o], sampleAt(o));
            return true;
        };
        const bool complete =
            interior ? sum([&](int o) { return centre + L.sourceOffsetFloats[o]; })
                     : sum([&](int o) {
                           const int u = wrapNear(cu + L.windowOffsets[o].dx * L.h, L.src.W);
                           const int v = wrapNear(cv + L.windowOffsets[o].dy * L.h, L.src.H);
                           return L.E + (size_t(v) * L.src.W + u) * DP;  // 2h ≤ W/2
                       });
        if (!complete) return;
        const float d = hsum(acc) * factor[c];
        if (d < best || (d == best && c < bestIndex)) {
            best = d;
            bestIndex = c;
        }
    };
    if (L.exhaustive) {
        for (int c = 0; c < count; ++c) evaluate(c);
        return L.src.coord(coord[bestIndex]);
    }
    evaluate(first);
    for (int c = 0; c < count; ++c) {
        if (c == first) continue;
        const float reachable = (std::sqrt(best / factor[c]) + slack) * L.halfScale;
        if (bound[c] > reachable * reachable) continue;
        evaluate(c);
    }
    return L.src.coord(coord[bestIndex]);
}

// One row of a sub-lattice: texels x0, x0 + step, … of row y, from S into out.
using CorrectRowFn = void (*)(const LevelView&, const uint32_t* S, uint32_t* out, int y, int x0,
                              int step);

// The kernels are inlined into these, so each is compiled for the row function's instruction set.
template <uint32_t (*Correct)(const LevelView&, const uint32_t*, int, int)>
void correctRowBaseline(const LevelView& L, const uint32_t* S, uint32_t* out, int y, int x0,
                        int step) {
    for (int x = x0; x < L.Wl; x += step) out[size_t(y) * L.Wl + x] = Correct(L, S, x, y);
}
#ifdef MG_SYNTHESIS_AVX2
template <uint32_t (*Correct)(const LevelView&, const uint32_t*, int, int)>
__attribute__((target("avx2,f16c"), flatten)) void correctRowAvx2(const LevelView& L,
                                                                  const uint32_t* S,
                                                                  uint32_t* out, int y, int x0,
                                                                  int step) {
    for (int x = x0; x < L.Wl; x += step) out[size_t(y) * L.Wl + x] = Correct(L, S, x, y);
}
#endif

template <Isa I, uint32_t (*Correct)(const LevelView&, const uint32_t*, int, int)>
CorrectRowFn rowFunction() {
#ifdef MG_SYNTHESIS_AVX2
    if constexpr (I == Isa::Avx2F16c) return correctRowAvx2<Correct>;
#endif
    return correctRowBaseline<Correct>;
}

// The default k of each mode (4 compact, 8 window) gets kernels with k fixed at compile time;
// k = 0 picks the generic kernels, which read it at run time.
template <int DP, int RP, Isa I>
CorrectRowFn kernelFor(SynthesisNeighbourhood mode, int k) {
    switch (mode) {
        case SynthesisNeighbourhood::Compact:
            return k == 4 ? rowFunction<I, correctCompact<DP, RP, 4, I>>()
                          : rowFunction<I, correctCompact<DP, RP, 0, I>>();
        case SynthesisNeighbourhood::Window3:
            return k == 8 ? rowFunction<I, correctWindow<DP, 3, RP, 8, I>>()
                          : rowFunction<I, correctWindow<DP, 3, RP, 0, I>>();
        case SynthesisNeighbourhood::Window5:
            return k == 8 ? rowFunction<I, correctWindow<DP, 5, RP, 8, I>>()
                          : rowFunction<I, correctWindow<DP, 5, RP, 0, I>>();
    }
    return nullptr;
}

template <Isa I>
CorrectRowFn kernelFor(SynthesisNeighbourhood mode, int DP, int RP, int k) {
    if (DP == 8) return RP == 8 ? kernelFor<8, 8, I>(mode, k) : kernelFor<8, 16, I>(mode, k);
    return RP == 8 ? kernelFor<16, 8, I>(mode, k) : kernelFor<16, 16, I>(mode, k);
}

// The reference kernels (SynthesisParams::exhaustive) are the generic baseline ones.
CorrectRowFn pickKernel(SynthesisNeighbourhood mode, int DP, int RP, int k, bool reference) {
    if (reference) return kernelFor<Isa::Baseline>(mode, DP, RP, 0);
    return cpuHasAvx2F16c() ? kernelFor<Isa::Avx2F16c>(mode, DP, RP, k)
                            : kernelFor<Isa::Baseline>(mode, DP, RP, k);
}

// Window offsets sorted by ring (Chebyshev radius), raster order within a ring: the centre and
// the 3×3 ring come first (candidate sources, and the most telling terms for early exits).
std::vector<Offset> ringSortedOffsets(int window) {
    std::vector<Offset> offsets = windowOffsets(window);
    std::stable_sort(offsets.begin(), offsets.end(), [](const Offset& a, const Offset& b) {
        return std::max(std::abs(a.dx), std::abs(a.dy)) <
               std::max(std::abs(b.dx), std::abs(b.dy));
    });
    return offsets;
}

int windowOf(SynthesisNeighbourhood mode) {
    return mode == SynthesisNeighbourhood::Window5 ? 5 : 3;
}

}  // namespace

std::vector<Offset> synthesisNeighbourhoodOffsets(SynthesisNeighbourhood mode) {
    if (mode == SynthesisNeighbourhood::Compact) {
        std::vector<Offset> o;
        for (int i = 0; i < kCompactSamples; ++i) o.push_back({kCompactDx[i], kCompactDy[i]});
        return o;
    }
    return ringSortedOffsets(windowOf(mode));
}

float SynthesisLevel::runtimeHalfError() const {
    // A half rounds each component by at most 2^-11 of it (2^-25 in the scaled units where it
    // is subnormal), so a vector of ≤ 16 components by 2^-11 |R| + 4 · 2^-25 / scale; twice
    // that, for the float arithmetic around it.
    return std::ldexp(maxRuntimeNorm, -10) + std::ldexp(1.0f, -22) / runtimeHalfScale;
}

size_t SynthesisPrecompute::memoryBytes() const {
    size_t bytes = sizeof(*this);
    for (const auto& l : levels)
        bytes += (l.appearance.size() + l.runtime.size() + l.runtimePca.basis.size()) *
                     sizeof(float) +
                 (l.kCoherence.size() + l.guidanceTable.size()) * sizeof(int32_t) +
                 l.runtimeHalf.size() * sizeof(uint16_t);
    return bytes;
}

namespace {

void checkSource(const Image& app, const SynthesisPrecomputeParams& p) {
    if (app.empty()) throw Error("synthesis: the source appearance image is empty");
    if (app.channelCount() > 16)
        throw Error("synthesis: at most 16 appearance dimensions, got " +
                    std::to_string(app.channelCount()));
    if (app.width() > 65535 || app.height() > 65535)
        throw Error("synthesis: the source is larger than 65535 texels");
    // Texel indices (k-coherence sets, guidance bins) are int32.
    if (app.pixelCount() > size_t(INT32_MAX))
        throw Error("synthesis: the source has more than 2^31 - 1 texels");
    if (app.width() < 4 || app.height() < 4)
        throw Error("synthesis: the source must be at least 4×4 texels");
    if (p.k < 1 || p.k > 64) throw Error("synthesis: k must be in 1..64");
    if (p.runtimeDims < 1 || p.runtimeDims > kMaxRuntimeDims)
        throw Error("synthesis: runtime dimensions must be in 1.." +
                    std::to_string(kMaxRuntimeDims));
    if (p.guidanceBins < 1 || p.guidanceBins > 64)
        throw Error("synthesis: guidance bins must be in 1..64");
    if (p.guidanceEntries < 0 || p.guidanceEntries > 16)
        throw Error("synthesis: guidance entries must be in 0..16");
}

int stackLevelCount(int W, int H, int maxLevels) {
    int levels = 1;
    while ((1 << levels) <= std::min(W, H) / 4) ++levels;
    return maxLevels > 0 ? std::min(levels, maxLevels) : levels;
}

// The kernels' half-float copy of a level's runtime vectors (SynthesisLevel).
void packRuntimeHalves(SynthesisLevel& level, int RP) {
    level.runtimeHalf.clear();
    level.runtimeHalfScale = 1;
    float largest = 0, largestNorm2 = 0;
    for (size_t i = 0; i < level.runtime.size(); i += RP) {
        float norm2 = 0;
        for (int r = 0; r < RP; ++r) {
            const float v = level.runtime[i + r];
            largest = std::max(largest, std::abs(v));
            norm2 += v * v;
        }
        largestNorm2 = std::max(largestNorm2, norm2);
    }
    level.maxRuntimeNorm = std::sqrt(largestNorm2);
    if (largest > 0) {
        int exponent = 0;
        std::frexp(largest, &exponent);  // largest < 2^exponent
        level.runtimeHalfScale = std::ldexp(1.0f, std::clamp(14 - exponent, -100, 100));
    }
    level.runtimeHalf.resize(level.runtime.size());
    for (size_t i = 0; i < level.runtime.size(); ++i)
        level.runtimeHalf[i] = Imath::half(level.runtime[i] * level.runtimeHalfScale).bits();
}

}  // namespace

void rebuildDerivedLevelData(SynthesisPrecompute& pre, const Image& sourceAppearance,
                             const CancelToken* cancel) {
    const int W = pre.width, H = pre.height;
    for (size_t l = 0; l < pre.levels.size(); ++l) {
        SynthesisLevel& level = pre.levels[l];
        level.spacing = 1 << l;
        level.appearance = l == 0 ? interleave(sourceAppearance, pre.paddedDims)
                                  : coarsenStack(pre.levels[l - 1].appearance, W, H,
                                                 level.spacing / 2, pre.paddedDims);
        buildGuidanceTable(level, pre);
        float maxNorm2 = 0;
        for (size_t i = 0; i < level.appearance.size(); i += pre.paddedDims) {
            const float* e = level.appearance.data() + i;
            float t = 0;
            for (int d = 0; d < pre.paddedDims; ++d) t += e[d] * e[d];
            maxNorm2 = std::max(maxNorm2, t);
        }
        level.maxTexelNorm = std::sqrt(maxNorm2);
        if (!level.runtime.empty()) packRuntimeHalves(level, pre.runtimePaddedDims);
        if (cancel) cancel->checkCancelled();
    }
}

SynthesisPrecompute precomputeSynthesis(const Image& sourceAppearance,
                                        const SynthesisPrecomputeParams& params,
                                        const CancelToken* cancel, const ProgressFn& progress) {
    checkSource(sourceAppearance, params);
    SynthesisPrecompute pre;
    pre.width = sourceAppearance.width();
    pre.height = sourceAppearance.height();
    pre.dims = sourceAppearance.channelCount();
    pre.paddedDims = paddedSize(pre.dims);
    pre.params = params;
    const int levelCount = stackLevelCount(pre.width, pre.height, params.maxLevels);
    pre.levels.resize(levelCount);
    rebuildDerivedLevelData(pre, sourceAppearance, cancel);

    const std::vector<Offset> offsets = synthesisNeighbourhoodOffsets(params.neighbourhood);
    // The k-NN metric has runtimeDims axes; window modes keep twice as many (at most 16) for
    // their lower bound, whose leading axes are the metric's (one PCA).
    const int inputSize = int(offsets.size()) * pre.dims;
    const int metricDims = std::min(params.runtimeDims, inputSize);
    const int runtimeDims =
        params.neighbourhood == SynthesisNeighbourhood::Compact
            ? metricDims
            : std::min({2 * params.runtimeDims, kMaxRuntimeDims, inputSize});
    pre.runtimePaddedDims = paddedSize(runtimeDims);
    const int W = pre.width, H = pre.height, RP = pre.runtimePaddedDims;
    const int MP = paddedSize(metricDims);
    std::vector<float> metric;
    for (int l = 0; l < levelCount; ++l) {
        SynthesisLevel& level = pre.levels[l];
        const Image planar = deinterleave(level.appearance, W, H, pre.dims, pre.paddedDims);
        level.runtimePca =
            computeNeighbourhoodPca(planar, offsets, runtimeDims, {}, level.spacing, cancel);
        const Image projected = projectNeighbourhoods(level.runtimePca, planar, level.spacing,
                                                      cancel);
        level.runtime = interleave(projected, RP);
        packRuntimeHalves(level, RP);
        const int exclusion = std::clamp(level.spacing, 1, std::max(1, std::min(W, H) / 8));
        const int stride = std::max(1, level.spacing / 2);
        const float* metricVectors = level.runtime.data();
        if (MP != RP) {
            metric.assign(size_t(W) * H * MP, 0.0f);
            for (size_t i = 0; i < size_t(W) * H; ++i)
                std::copy_n(level.runtime.data() + i * RP, metricDims, metric.data() + i * MP);
            metricVectors = metric.data();
        }
        level.kCoherence = computeKCoherence(metricVectors, MP, W, H, params.k, exclusion,
                                             stride, cancel);
        if (progress) progress(float(l + 1) / float(levelCount));
    }
    return pre;
}

SynthesisResult synthesize(const SynthesisPrecompute& pre, const Image& targetAppearance,
                           const SynthesisParams& params, const CancelToken* cancel,
                           const ProgressFn& progress) {
    if (pre.levels.empty()) throw Error("synthesis: the source precomputation is empty");
    if (targetAppearance.channelCount() != pre.dims)
        throw Error("synthesis: the target has " +
                    std::to_string(targetAppearance.channelCount()) +
                    " appearance dimensions, the source " + std::to_string(pre.dims));
    if (params.correctionPasses < 0 || params.correctionPasses > 16)
        throw Error("synthesis: correction passes must be in 0..16");
    if (!(params.guidance >= 0 && params.guidance <= 1))
        throw Error("synthesis: guidance must be in [0, 1]");
    if (!(params.coherence >= 0 && std::isfinite(params.coherence)))
        throw Error("synthesis: coherence weight must be ≥ 0");
    if (!(params.jitter >= 0 && params.jitter <= 1))
        throw Error("synthesis: jitter must be in [0, 1]");

    const int Wt = targetAppearance.width(), Ht = targetAppearance.height();
    const int DP = pre.paddedDims, RP = pre.runtimePaddedDims;
    const SynthesisNeighbourhood mode = pre.params.neighbourhood;
    const bool compact = mode == SynthesisNeighbourhood::Compact;
    const SourceTorus src{pre.width, pre.height};

    int levelCount = int(pre.levels.size());
    int targetLevels = 1;
    while ((1 << targetLevels) <= std::max(1, std::min(Wt, Ht) / 2)) ++targetLevels;
    levelCount = std::min(levelCount, targetLevels);
    if (params.levels > 0) levelCount = std::min(levelCount, params.levels);

    // Target pyramid (box means), sizes halving with rounding up.
    std::vector<int> lw(levelCount), lh(levelCount);
    std::vector<PixelBuffer> targetLevels_(levelCount);
    lw[0] = Wt;
    lh[0] = Ht;
    targetLevels_[0] = interleave<PixelBuffer>(targetAppearance, DP);
    for (int l = 1; l < levelCount; ++l) {
        lw[l] = (lw[l - 1] + 1) / 2;
        lh[l] = (lh[l - 1] + 1) / 2;
        targetLevels_[l] =
            coarsenPyramid(targetLevels_[l - 1], lw[l - 1], lh[l - 1], lw[l], lh[l], DP);
    }

    const std::vector<Offset> offsets = synthesisNeighbourhoodOffsets(mode);
    const int lattice = mode == SynthesisNeighbourhood::Window5 ? 3 : 2;
    const float penalty = 1.0f + params.coherence;

    // Per-level buffers, written in full before they are read (so not zero-filled), sized
    // for the finest level once.
    std::vector<uint32_t, DefaultInitAllocator<uint32_t>> current, staged, coarser;
    std::vector<int32_t, DefaultInitAllocator<int32_t>> bins;
    std::vector<float> basis, constant;
    const size_t finest = size_t(Wt) * Ht;
    current.reserve(finest);
    coarser.reserve(finest);
    bins.reserve(finest);
    std::vector<int> sourceOffsetFloats, targetOffsets;

    for (int l = levelCount - 1; l >= 0; --l) {
        const SynthesisLevel& level = pre.levels[l];
        const int Wl = lw[l], Hl = lh[l], h = level.spacing;
        const size_t Nl = size_t(Wl) * Hl;

        // Upsample the coarser level's coordinates (or start from the origin), then jitter.
        current.resize(Nl);
        {
            const uint32_t* up = l < levelCount - 1 ? coarser.data() : nullptr;
            const int cw = up ? lw[l + 1] : 0;
            uint32_t* const out = current.data();
            // The level's source tables (4 MB for a 256² compact source) are first touched by
            // the first correction sub-pass, in scattered order: that sub-pass took 1.6× as
            // long as the others (lap timers, level 0: 1.43 against 0.80 ms). Where the
            // corrections will touch nearly every line anyway (as many as half the source's
            // texels, each reading some 20 lines), the seeding streams them in first, in order.
            const bool stream = Nl * size_t(params.correctionPasses) * 2 >= src.texelCount();
            parallelForRows(Hl, [&, up, cw, out](int y0, int y1) {
                seedRows(src, up, cw, h, l, params.seed, float(h) * params.jitter, Wl, y0, y1,
                         out);
                if (!stream) return;
                streamThroughCache(level.appearance, y0, y1, Hl);
                streamThroughCache(level.runtimeHalf, y0, y1, Hl);
                streamThroughCache(level.kCoherence, y0, y1, Hl);
            }, nullptr, 32);
        }

        LevelView view;
        view.src = src;
        view.h = h;
        view.k = pre.params.k;
        view.E = level.appearance.data();
        view.Rh = level.runtimeHalf.data();
        view.halfScale = level.runtimeHalfScale;
        view.K = level.kCoherence.data();
        view.G = level.guidanceTable.data();
        view.M = pre.params.guidanceEntries;
        view.Wl = Wl;
        view.Hl = Hl;
        view.T = targetLevels_[l].data();
        view.guidance = params.guidance;
        view.penalty = penalty;
        view.exhaustive = params.exhaustive;

        // Guidance bins of the target texels, by their leading appearance components.
        bins.resize(Nl);
        parallelForRows(Hl, [&](int y0, int y1) {
            for (size_t i = size_t(y0) * Wl; i < size_t(y1) * Wl; ++i)
                bins[i] = guidanceBinOf(level, pre.params.guidanceBins, view.T + i * DP);
        }, cancel, 16);
        view.bin = bins.data();

        // The runtime projection as [output][sample][input] with zero padding: it projects
        // the compact query, and bounds the window kernels' distances from below.
        {
            const NeighbourhoodPca& pca = level.runtimePca;
            const int samples = int(offsets.size());
            basis.assign(size_t(RP) * samples * DP, 0.0f);
            constant.assign(RP, 0.0f);
            for (int r = 0; r < pca.dims; ++r) {
                double k = 0;
                for (int o = 0; o < samples; ++o)
                    for (int i = 0; i < pre.dims; ++i) {
                        const float b = pca.basis[size_t(r) * pca.inputSize() + o * pre.dims + i];
                        basis[(size_t(r) * samples + o) * DP + i] = b;
                        k += double(b) * pca.channelMean[i];
                    }
                constant[r] = float(k);
            }
            view.B = basis.data();
            view.c = constant.data();
        }
        if (!compact) {
            sourceOffsetFloats.resize(offsets.size());
            for (size_t o = 0; o < offsets.size(); ++o)
                sourceOffsetFloats[o] =
                    (offsets[o].dy * h * pre.width + offsets[o].dx * h) * DP;
            targetOffsets.resize(offsets.size());
            for (size_t o = 0; o < offsets.size(); ++o)
                targetOffsets[o] = offsets[o].dy * Wl + offsets[o].dx;
            view.windowOffsets = offsets.data();
            view.sourceOffsetFloats = sourceOffsetFloats.data();
            view.targetOffsets = targetOffsets.data();
            view.windowNorm = std::sqrt(float(offsets.size())) * level.maxTexelNorm;
            view.halfBoundSlack = level.runtimeHalfError();
        }

        const CorrectRowFn correctRowOf =
            pickKernel(mode, DP, RP, pre.params.k, params.exhaustive);
        // In place is safe when the sub-lattice divides the torus: then no texel reads another
        // texel of its own sub-lattice. Otherwise results go through a staging buffer.
        const bool inPlace = Wl % lattice == 0 && Hl % lattice == 0;
        if (!inPlace) staged.resize(Nl);
        for (int pass = 0; pass < params.correctionPasses; ++pass)
            for (int sub = 0; sub < lattice * lattice; ++sub) {
                const int sx = sub % lattice, sy = sub / lattice;
                if (sx >= Wl || sy >= Hl) continue;
                const int rows = (Hl - sy + lattice - 1) / lattice;
                const int texelsPerRow = (Wl - sx + lattice - 1) / lattice;
                // Tasks of ~50 µs or more (≈ 512 compact corrections or 32 window ones; a
                // window correction takes 1 µs at the finest level, up to 10 at the coarsest),
                // and sub-passes of a quarter of that or more split at least four ways, so that
                // coarse levels too are shared between the threads.
                const int texelsPerTask = compact ? 512 : 32;
                int grain = std::max(1, texelsPerTask / std::max(1, texelsPerRow));
                if (rows * texelsPerRow >= texelsPerTask / 4)
                    grain = std::max(1, std::min(grain, rows / 4));
                uint32_t* out = inPlace ? current.data() : staged.data();
                parallelFor(0, rows, grain, [&](int64_t r0, int64_t r1) {
                    for (int64_t r = r0; r < r1; ++r)
                        correctRowOf(view, current.data(), out, sy + int(r) * lattice, sx, lattice);
                }, cancel);
                if (!inPlace)
                    for (int y = sy; y < Hl; y += lattice)
                        for (int x = sx; x < Wl; x += lattice)
                            current[size_t(y) * Wl + x] = staged[size_t(y) * Wl + x];
            }
        if (cancel) cancel->checkCancelled();
        if (progress) progress(float(levelCount - l) / float(levelCount));
        std::swap(coarser, current);
    }

    // `coarser` holds the finest level now.
    SynthesisResult result{CoordMap(Wt, Ht, pre.width, pre.height),
                           Image::single(Wt, Ht, "error"), levelCount};
    const float* E0 = pre.levels[0].appearance.data();
    const float* T0 = targetLevels_[0].data();
    parallelForRows(Ht, [&](int y0, int y1) {
        // The source vectors are scattered reads: fetched a few texels ahead.
        constexpr int kAhead = 8;
        const size_t i0 = size_t(y0) * Wt, i1 = size_t(y1) * Wt;
        for (size_t i = i0; i < std::min(i1, i0 + kAhead); ++i)
            __builtin_prefetch(E0 + size_t(src.index(coarser[i])) * DP);
        for (int y = y0; y < y1; ++y) {
            float* u = &result.coords.u(0, y);
            float* v = &result.coords.v(0, y);
            float* error = result.guidanceError.row(0, y);
            for (int x = 0; x < Wt; ++x) {
                const size_t i = size_t(y) * Wt + x;
                if (i + kAhead < i1)
                    __builtin_prefetch(E0 + size_t(src.index(coarser[i + kAhead])) * DP);
                const uint32_t c = coarser[i];
                u[x] = float(coordU(c));
                v[x] = float(coordV(c));
                const float* e = E0 + size_t(src.index(c)) * DP;
                const float* t = T0 + i * DP;
                error[x] = std::sqrt(DP == 8 ? squaredError<8>(t, e) : squaredError<16>(t, e));
            }
        }
    }, cancel, 16);
    return result;
}

Image lookupThroughCoords(const Image& source, const CoordMap& coords) {
    if (coords.sourceWidth() != source.width() || coords.sourceHeight() != source.height())
        throw Error("coordinate map indexes a " + std::to_string(coords.sourceWidth()) + "x" +
                    std::to_string(coords.sourceHeight()) + " source, the image is " +
                    std::to_string(source.width()) + "x" + std::to_string(source.height()));
    Image out(coords.width(), coords.height(), source.channelNames());
    for (int c = 0; c < source.channelCount(); ++c)
        for (int y = 0; y < coords.height(); ++y)
            for (int x = 0; x < coords.width(); ++x) {
                const int u = wrapIndex(int(std::lround(coords.u(x, y))), source.width());
                const int v = wrapIndex(int(std::lround(coords.v(x, y))), source.height());
                out.at(x, y, c) = source.at(u, v, c);
            }
    return out;
}

}  // namespace mg

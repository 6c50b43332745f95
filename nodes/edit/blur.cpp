#include "blur.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {
namespace {

// Eight floats: GCC/Clang vector extensions compile to SSE or AVX without intrinsics. The
// type is only 4-byte aligned and may alias floats, so it reads and writes unaligned rows
// (as _mm256_loadu_ps does); it is never passed by value, which keeps the ABI out of it.
typedef float Float8 __attribute__((vector_size(32), aligned(4), may_alias));

inline const Float8* vec8(const float* p) { return reinterpret_cast<const Float8*>(p); }
inline Float8* vec8(float* p) { return reinterpret_cast<Float8*>(p); }

// dst[x] = w[0]·centre[x] + Σ_{k=1..r} w[k]·(lo[k][x] + hi[k][x]) for x in [0, n), where lo[k]
// and hi[k] are the rows (or row positions) at offsets −k and +k. The horizontal taps pass shifted
// pointers into one padded row, the vertical taps the wrapped input rows. Symmetric pairs
// halve the multiplies; eight outputs accumulate in registers over all taps, so each tap costs
// two loads. The scalar tail does the same operations in the same order, so every texel gets
// the same value whichever path computed it. Compiled twice (AVX2 and baseline) and chosen at
// load time; without FMA contraction both give identical results.
__attribute__((target_clones("avx2", "default"))) void convolveSymmetric(
    float* __restrict dst, int n, const float* centre, const float* const* lo,
    const float* const* hi, const float* w, int r) {
    int x = 0;
    // Four independent accumulators hide the add latency and share the per-tap loads.
    for (; x + 32 <= n; x += 32) {
        const Float8* c = vec8(centre + x);
        Float8 a0 = w[0] * c[0], a1 = w[0] * c[1], a2 = w[0] * c[2], a3 = w[0] * c[3];
        for (int k = 1; k <= r; ++k) {
            const Float8* l = vec8(lo[k] + x);
            const Float8* h = vec8(hi[k] + x);
            const float wk = w[k];
            a0 += wk * (l[0] + h[0]);
            a1 += wk * (l[1] + h[1]);
            a2 += wk * (l[2] + h[2]);
            a3 += wk * (l[3] + h[3]);
        }
        Float8* d = vec8(dst + x);
        d[0] = a0;
        d[1] = a1;
        d[2] = a2;
        d[3] = a3;
    }
    for (; x + 8 <= n; x += 8) {
        Float8 acc = w[0] * *vec8(centre + x);
        for (int k = 1; k <= r; ++k) acc += w[k] * (*vec8(lo[k] + x) + *vec8(hi[k] + x));
        *vec8(dst + x) = acc;
    }
    for (; x < n; ++x) {
        float acc = w[0] * centre[x];
        for (int k = 1; k <= r; ++k) acc += w[k] * (lo[k][x] + hi[k][x]);
        dst[x] = acc;
    }
}

}  // namespace

int gaussianRadius(float sigma) {
    if (!(sigma > 0.0f)) return 0;
    return int(std::ceil(kBlurTruncation * double(sigma)));
}

std::vector<float> gaussianKernel(float sigma) {
    const int r = gaussianRadius(sigma);
    std::vector<double> w(size_t(2 * r + 1), 1.0);
    double sum = 0.0;
    for (int k = -r; k <= r; ++k) {
        const double v = r == 0 ? 1.0 : std::exp(-double(k) * k / (2.0 * double(sigma) * sigma));
        w[size_t(k + r)] = v;
        sum += v;
    }
    std::vector<float> out(w.size());
    for (size_t i = 0; i < w.size(); ++i) out[i] = float(w[i] / sum);
    return out;
}

Image gaussianBlur(const Image& in, float sigma, const CancelToken* cancel) {
    if (!std::isfinite(sigma) || sigma < 0.0f)
        throw Error("blur radius must be a finite value >= 0, got " + std::to_string(sigma));
    if (in.empty()) throw Error("blur: the input image is empty");
    const int r = gaussianRadius(sigma);
    if (r == 0) return in;
    const int W = in.width(), H = in.height(), C = in.channelCount();
    const std::vector<float> kernel = gaussianKernel(sigma);
    const float* half = kernel.data() + r;  // half[k] = weight of offset ±k

    // No intermediate image: per chunk of output rows, the vertical taps combine whole input
    // rows (wrapped once per row and tap, not per texel) into row buffers padded with r
    // wrapped texels on each side; the horizontal taps then run over those buffers without any
    // modulo. Only the output is allocated at image size (fresh pages cost more than the
    // arithmetic here). The vertical taps go strip by strip so that the 2r+1 input rows a strip
    // needs stay in cache across the chunk's rows; strips change the order of loads only, not
    // of arithmetic, so the result does not depend on them.
    constexpr int kStrip = 512;
    constexpr int kRowsPerChunk = 16;
    const int paddedWidth = W + 2 * r;
    Image out(W, H, in.channelNames());
    parallelForRows(
        C * H,
        [&](int row0, int row1) {
            std::vector<float> buffers(size_t(row1 - row0) * paddedWidth);
            std::vector<const float*> lo(size_t(r + 1)), hi(size_t(r + 1));
            for (int x0 = 0; x0 < W; x0 += kStrip) {
                const int n = std::min(kStrip, W - x0);
                for (int row = row0; row < row1; ++row) {
                    const int c = row / H, y = row % H;
                    for (int k = 0; k <= r; ++k) {
                        lo[size_t(k)] = in.row(c, wrapIndex(y - k, H)) + x0;
                        hi[size_t(k)] = in.row(c, wrapIndex(y + k, H)) + x0;
                    }
                    float* centre = buffers.data() + size_t(row - row0) * paddedWidth + r;
                    convolveSymmetric(centre + x0, n, lo[0], lo.data(), hi.data(), half, r);
                }
            }
            for (int row = row0; row < row1; ++row) {
                const int c = row / H, y = row % H;
                float* centre = buffers.data() + size_t(row - row0) * paddedWidth + r;
                for (int i = 1; i <= r; ++i) {
                    centre[-i] = centre[wrapIndex(-i, W)];
                    centre[W - 1 + i] = centre[wrapIndex(W - 1 + i, W)];
                }
                for (int k = 0; k <= r; ++k) {
                    lo[size_t(k)] = centre - k;
                    hi[size_t(k)] = centre + k;
                }
                convolveSymmetric(out.row(c, y), W, centre, lo.data(), hi.data(), half, r);
            }
        },
        cancel, kRowsPerChunk);
    return out;
}

}  // namespace mg

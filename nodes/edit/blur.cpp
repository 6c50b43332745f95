#include "blur.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "graph/error.h"
#include "graph/lanes8.h"
#include "graph/parallel.h"

namespace mg {
namespace {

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
        Floats8 a0, a1, a2, a3;
        loadLanes(a0, centre + x);
        loadLanes(a1, centre + x + 8);
        loadLanes(a2, centre + x + 16);
        loadLanes(a3, centre + x + 24);
        a0 = w[0] * a0;
        a1 = w[0] * a1;
        a2 = w[0] * a2;
        a3 = w[0] * a3;
        for (int k = 1; k <= r; ++k) {
            Floats8 l0, l1, l2, l3, h0, h1, h2, h3;
            loadLanes(l0, lo[k] + x);
            loadLanes(l1, lo[k] + x + 8);
            loadLanes(l2, lo[k] + x + 16);
            loadLanes(l3, lo[k] + x + 24);
            loadLanes(h0, hi[k] + x);
            loadLanes(h1, hi[k] + x + 8);
            loadLanes(h2, hi[k] + x + 16);
            loadLanes(h3, hi[k] + x + 24);
            const float wk = w[k];
            a0 += wk * (l0 + h0);
            a1 += wk * (l1 + h1);
            a2 += wk * (l2 + h2);
            a3 += wk * (l3 + h3);
        }
        storeLanes(dst + x, a0);
        storeLanes(dst + x + 8, a1);
        storeLanes(dst + x + 16, a2);
        storeLanes(dst + x + 24, a3);
    }
    for (; x + 8 <= n; x += 8) {
        Floats8 acc, l, h;
        loadLanes(acc, centre + x);
        acc = w[0] * acc;
        for (int k = 1; k <= r; ++k) {
            loadLanes(l, lo[k] + x);
            loadLanes(h, hi[k] + x);
            acc += w[k] * (l + h);
        }
        storeLanes(dst + x, acc);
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

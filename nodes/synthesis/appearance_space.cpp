#include "nodes/synthesis/appearance_space.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "graph/error.h"
#include "graph/lanes8.h"
#include "graph/parallel.h"

namespace mg {

namespace {

// Σ_x a[x]·b[(x + shift) mod n] over one row, eight float lanes summed in a fixed order.
double wrappedRowDot(const float* a, const float* b, int n, int shift) {
    float lanes[8] = {};
    auto segment = [&](const float* pa, const float* pb, int len) {
        int x = 0;
        for (; x + 8 <= len; x += 8)
            for (int j = 0; j < 8; ++j) lanes[j] += pa[x + j] * pb[x + j];
        for (; x < len; ++x) lanes[x & 7] += pa[x] * pb[x];
    };
    segment(a, b + shift, n - shift);
    segment(a + (n - shift), b, shift);
    double s = 0;
    for (float l : lanes) s += double(l);
    return s;
}

struct Lag {
    int dx, dy;
    auto operator<=>(const Lag&) const = default;
};

// δ and −δ give transposed correlation blocks; keep the half-plane representative.
bool isCanonical(const Lag& l) { return l.dy > 0 || (l.dy == 0 && l.dx >= 0); }

}  // namespace

std::vector<Offset> windowOffsets(int window) {
    if (window < 1 || window % 2 == 0)
        throw Error("neighbourhood window must be a positive odd size, got " +
                    std::to_string(window));
    const int r = window / 2;
    std::vector<Offset> offsets;
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) offsets.push_back({dx, dy});
    return offsets;
}

double NeighbourhoodPca::keptVariance() const {
    double kept = 0;
    for (float e : eigenvalues) kept += e;
    return totalVariance > 0 ? kept / totalVariance : 1.0;
}

NeighbourhoodPca computeNeighbourhoodPca(const Image& image, const std::vector<Offset>& offsets,
                                         int dims, const std::vector<float>& weights,
                                         int spacing, const CancelToken* cancel) {
    const int C = image.channelCount(), W = image.width(), H = image.height();
    if (image.empty()) throw Error("appearance space: the source image is empty");
    if (offsets.empty()) throw Error("appearance space: no neighbourhood offsets");
    if (dims < 1) throw Error("appearance space: dimensions must be ≥ 1");
    if (!weights.empty() && int(weights.size()) != C)
        throw Error("appearance space: " + std::to_string(weights.size()) +
                    " channel weights for " + std::to_string(C) + " channels");
    if (spacing < 1) throw Error("appearance space: spacing must be ≥ 1");

    NeighbourhoodPca pca;
    pca.channels = C;
    pca.offsets = offsets;
    pca.channelWeights = weights.empty() ? std::vector<float>(C, 1.0f) : weights;
    const int M = pca.inputSize();
    pca.dims = std::min(dims, M);
    const size_t N = image.pixelCount();

    // Weighted, centred channels.
    std::vector<float> centred(size_t(C) * N);
    pca.channelMean.assign(C, 0.0f);
    for (int c = 0; c < C; ++c) {
        const float* src = image.channel(c);
        double sum = 0;
        for (int y = 0; y < H; ++y) {
            double rowSum = 0;
            for (int x = 0; x < W; ++x) rowSum += src[size_t(y) * W + x];
            sum += rowSum;
        }
        const float w = pca.channelWeights[c];
        const float mean = float(sum / double(N)) * w;
        pca.channelMean[c] = mean;
        float* dst = centred.data() + size_t(c) * N;
        for (size_t i = 0; i < N; ++i) dst[i] = src[i] * w - mean;
    }

    // The lags the covariance needs, each by its canonical representative.
    std::map<Lag, int> lagIndex;
    std::vector<Lag> lags;
    for (const Offset& a : offsets)
        for (const Offset& b : offsets) {
            Lag l{(b.dx - a.dx) * spacing, (b.dy - a.dy) * spacing};
            if (!isCanonical(l)) l = {-l.dx, -l.dy};
            if (lagIndex.emplace(l, int(lags.size())).second) lags.push_back(l);
        }

    // R[lag][c1][c2] = mean over p of g_c1(p) g_c2(p + lag), one task per (lag, c1).
    std::vector<double> corr(lags.size() * size_t(C) * C);
    parallelFor(
        0, int64_t(lags.size()) * C, 1,
        [&](int64_t t0, int64_t t1) {
            for (int64_t t = t0; t < t1; ++t) {
                const Lag& lag = lags[size_t(t / C)];
                const int c1 = int(t % C);
                const int shift = wrapIndex(lag.dx, W);
                for (int c2 = 0; c2 < C; ++c2) {
                    double s = 0;
                    for (int y = 0; y < H; ++y) {
                        const float* a = centred.data() + size_t(c1) * N + size_t(y) * W;
                        const float* b = centred.data() + size_t(c2) * N +
                                         size_t(wrapIndex(y + lag.dy, H)) * W;
                        s += wrappedRowDot(a, b, W, shift);
                    }
                    corr[size_t(t) * C + c2] = s / double(N);
                }
            }
        },
        cancel);

    Eigen::MatrixXd cov(M, M);
    for (size_t i = 0; i < offsets.size(); ++i)
        for (size_t j = 0; j < offsets.size(); ++j) {
            Lag l{(offsets[j].dx - offsets[i].dx) * spacing,
                  (offsets[j].dy - offsets[i].dy) * spacing};
            const bool canonical = isCanonical(l);
            if (!canonical) l = {-l.dx, -l.dy};
            const double* block = corr.data() + size_t(lagIndex.at(l)) * C * C;
            for (int c1 = 0; c1 < C; ++c1)
                for (int c2 = 0; c2 < C; ++c2)
                    cov(int(i) * C + c1, int(j) * C + c2) =
                        canonical ? block[c1 * C + c2] : block[c2 * C + c1];
        }
    if (cancel) cancel->checkCancelled();

    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(cov);
    if (solver.info() != Eigen::Success)
        throw Error("appearance space: the eigen-decomposition did not converge");
    pca.totalVariance = cov.trace();
    pca.basis.assign(size_t(pca.dims) * M, 0.0f);
    pca.eigenvalues.assign(pca.dims, 0.0f);
    for (int d = 0; d < pca.dims; ++d) {
        const int col = M - 1 - d;  // eigenvalues come in ascending order
        Eigen::VectorXd v = solver.eigenvectors().col(col);
        int largest = 0;
        for (int i = 1; i < M; ++i)
            if (std::abs(v(i)) > std::abs(v(largest)) + 1e-12) largest = i;
        if (v(largest) < 0) v = -v;
        for (int i = 0; i < M; ++i) pca.basis[size_t(d) * M + i] = float(v(i));
        pca.eigenvalues[d] = float(std::max(0.0, solver.eigenvalues()(col)));
    }
    return pca;
}

namespace {

// Eight texels × eight axes of a projected row, accumulated in registers: for every input j
// (an offset o and a channel c, in that order) acc_d += b_d(j) · src_j[x], the terms with
// b_d(j) = 0 skipped — the order and the terms the projection has always summed, so the result
// is the same bit for bit whatever the instruction set (the AVX2 clone does the same IEEE
// multiplies and adds, no FMA contraction). `src[j]` points into a wrap-padded copy of the
// input row, shifted so that src[j][x] is the input at (x + o.dx · spacing) mod W; `coef` holds
// the inputs' coefficients for these eight axes, eight per input; `dense[j]` says none of them
// is zero. Rows are processed in blocks of eight texels; `out` has room for the last block.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void projectRowBlocks(float* const* out, const float* init, const float* const* src,
                      const float* coef, const uint8_t* dense, int inputs, int blocks) {
    for (int block = 0; block < blocks; ++block) {
        const int x = 8 * block;
        Floats8 acc[8];
        for (int d = 0; d < 8; ++d)
            for (int i = 0; i < 8; ++i) acc[d][i] = init[d];
        for (int j = 0; j < inputs; ++j) {
            Floats8 v;
            loadLanes(v, src[j] + x);
            const float* b = coef + 8 * j;
            if (dense[j]) {
                for (int d = 0; d < 8; ++d) acc[d] += v * b[d];
            } else {
                for (int d = 0; d < 8; ++d)
                    if (b[d] != 0.0f) acc[d] += v * b[d];
            }
        }
        for (int d = 0; d < 8; ++d) storeLanes(out[d] + x, acc[d]);
    }
}

}  // namespace

Image projectNeighbourhoods(const NeighbourhoodPca& pca, const Image& image, int spacing,
                            const CancelToken* cancel) {
    const int C = image.channelCount(), W = image.width(), H = image.height(), D = pca.dims;
    if (C != pca.channels)
        throw Error("appearance space: the image has " + std::to_string(C) +
                    " channels, the projection expects " + std::to_string(pca.channels));
    const int M = pca.inputSize();
    const int offsetCount = int(pca.offsets.size());
    // Fold the channel weights into the basis and the means into a constant per axis; the axes
    // go in groups of eight (the last one padded with zero axes), each group's coefficients
    // input by input: coef[group][j · 8 + d] for input j = o · C + c.
    const int groups = (D + 7) / 8;
    std::vector<float> coef(size_t(groups) * M * 8, 0.0f);
    std::vector<uint8_t> dense(size_t(groups) * M, 1);
    std::vector<float> init(size_t(groups) * 8, 0.0f);
    for (int d = 0; d < D; ++d) {
        double k = 0;
        for (int i = 0; i < M; ++i) {
            const float b = pca.basis[size_t(d) * M + i];
            const float folded = b * pca.channelWeights[i % C];
            coef[(size_t(d / 8) * M + i) * 8 + d % 8] = folded;
            if (folded == 0.0f) dense[size_t(d / 8) * M + i] = 0;
            k += double(b) * pca.channelMean[i % C];
        }
        init[d] = -float(k);
    }
    // The offsets' distinct rows (each input row is copied once per output row, with wrap
    // padding as wide as the offsets reach horizontally).
    std::vector<int> rowOf(offsetCount), rowDy;
    int reach = 0;
    for (int o = 0; o < offsetCount; ++o) {
        const int dy = pca.offsets[o].dy;
        auto it = std::find(rowDy.begin(), rowDy.end(), dy);
        rowOf[o] = int(it - rowDy.begin());
        if (it == rowDy.end()) rowDy.push_back(dy);
        reach = std::max(reach, std::abs(pca.offsets[o].dx) * spacing);
    }
    const int blocks = (W + 7) / 8;
    const int padded = reach + 8 * blocks + reach;

    std::vector<std::string> names;
    for (int d = 0; d < D; ++d) names.push_back("app" + std::to_string(d));
    Image out(W, H, names);
    parallelForRows(
        H,
        [&](int y0, int y1) {
            // Per thread: the wrap-padded input rows of one output row (by distinct row, then
            // channel), the inputs' row pointers, eight output rows of whole blocks.
            std::vector<float> rows(rowDy.size() * C * padded);
            std::vector<const float*> src(static_cast<size_t>(M));
            std::vector<float> outRows(size_t(8) * 8 * blocks);
            float* outPointers[8];
            for (int d = 0; d < 8; ++d) outPointers[d] = outRows.data() + size_t(d) * 8 * blocks;
            for (int y = y0; y < y1; ++y) {
                for (size_t r = 0; r < rowDy.size(); ++r) {
                    const int yy = wrapIndex(y + rowDy[r] * spacing, H);
                    for (int c = 0; c < C; ++c) {
                        float* row = rows.data() + (r * C + c) * padded;
                        const float* in = image.row(c, yy);
                        std::copy_n(in, W, row + reach);
                        for (int i = 0; i < reach; ++i) row[i] = in[wrapIndex(i - reach, W)];
                        for (int i = reach + W; i < padded; ++i) row[i] = in[wrapIndex(i - reach, W)];
                    }
                }
                for (int o = 0; o < offsetCount; ++o)
                    for (int c = 0; c < C; ++c)
                        src[size_t(o) * C + c] = rows.data() + (size_t(rowOf[o]) * C + c) * padded +
                                                 reach + pca.offsets[o].dx * spacing;
                for (int g = 0; g < groups; ++g) {
                    projectRowBlocks(outPointers, init.data() + 8 * g, src.data(),
                                     coef.data() + size_t(g) * M * 8, dense.data() + size_t(g) * M,
                                     M, blocks);
                    for (int d = 8 * g; d < std::min(D, 8 * g + 8); ++d)
                        std::copy_n(outPointers[d - 8 * g], W, out.row(d, y));
                }
            }
        },
        cancel, 4);
    return out;
}

NeighbourhoodPca computeAppearanceSpace(const Image& sourceFeatures,
                                        const AppearanceSpaceParams& params,
                                        const CancelToken* cancel) {
    return computeNeighbourhoodPca(sourceFeatures, windowOffsets(params.window), params.dims,
                                   params.weights, 1, cancel);
}

std::vector<float> groupBalancedWeights(const Image& source, const std::vector<int>& group,
                                        const std::vector<float>& groupWeight) {
    const int C = source.channelCount();
    if (int(group.size()) != C)
        throw Error("appearance space: channel groups do not match the channel count");
    std::vector<double> variance(groupWeight.size(), 0.0);
    const double N = double(source.pixelCount());
    for (int c = 0; c < C; ++c) {
        if (group[c] < 0) continue;
        if (group[c] >= int(groupWeight.size()))
            throw Error("appearance space: channel group index out of range");
        const float* p = source.channel(c);
        double s = 0, s2 = 0;
        for (size_t i = 0; i < source.pixelCount(); ++i) {
            s += p[i];
            s2 += double(p[i]) * p[i];
        }
        variance[group[c]] += std::max(0.0, s2 / N - (s / N) * (s / N));
    }
    std::vector<float> w(C, 0.0f);
    for (int c = 0; c < C; ++c) {
        if (group[c] < 0) continue;
        const double v = variance[group[c]];
        w[c] = v > 1e-20 ? float(groupWeight[group[c]] / std::sqrt(v)) : 0.0f;
    }
    return w;
}

}  // namespace mg

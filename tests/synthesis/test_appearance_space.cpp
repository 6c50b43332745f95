// Appearance space and k-coherence: the neighbourhood PCA against a brute-force covariance of
// explicitly gathered neighbourhood vectors, the projection against explicit dot products,
// the sign convention, group-balanced weights, and the kd-tree k-NN against a brute-force scan.
#include <Eigen/Eigenvalues>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "graph/parallel.h"
#include "nodes/synthesis/appearance_space.h"
#include "nodes/synthesis/k_coherence.h"

using namespace mg;

namespace {

Image randomImage(int w, int h, int channels, unsigned seed) {
    std::vector<std::string> names;
    for (int c = 0; c < channels; ++c) names.push_back("c" + std::to_string(c));
    Image img(w, h, names);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int c = 0; c < channels; ++c)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                // Correlated channels and a smooth component, so the spectrum is not flat.
                img.at(x, y, c) = u(rng) * 0.3f + float(c + 1) * std::sin(0.9f * x + 0.4f * y);
    return img;
}

// The explicit neighbourhood vector x_{o,c} = w_c f_c(p + o), wrapped.
std::vector<double> gather(const Image& img, const std::vector<Offset>& offsets,
                           const std::vector<float>& w, int x, int y, int spacing) {
    std::vector<double> v;
    for (const Offset& o : offsets)
        for (int c = 0; c < img.channelCount(); ++c)
            v.push_back(double(w[c]) *
                        img.atWrapped(x + o.dx * spacing, y + o.dy * spacing, c));
    return v;
}

}  // namespace

class TestAppearanceSpace : public QObject {
    Q_OBJECT

private slots:
    void pcaMatchesBruteForceCovariance() {
        const Image img = randomImage(9, 7, 3, 1);
        const std::vector<Offset> offsets = windowOffsets(3);
        const std::vector<float> weights = {1.0f, 0.5f, 2.0f};
        for (int spacing : {1, 2}) {
            const NeighbourhoodPca pca =
                computeNeighbourhoodPca(img, offsets, 5, weights, spacing);
            const int M = 27;
            QCOMPARE(pca.inputSize(), M);
            // Brute force: gather every neighbourhood, covariance in double.
            Eigen::MatrixXd X(img.width() * img.height(), M);
            for (int y = 0; y < img.height(); ++y)
                for (int x = 0; x < img.width(); ++x) {
                    auto v = gather(img, offsets, weights, x, y, spacing);
                    for (int i = 0; i < M; ++i) X(y * img.width() + x, i) = v[i];
                }
            const Eigen::RowVectorXd mean = X.colwise().mean();
            const Eigen::MatrixXd centred = X.rowwise() - mean;
            const Eigen::MatrixXd cov = centred.transpose() * centred / double(X.rows());
            for (int i = 0; i < M; ++i)
                QVERIFY(std::abs(mean(i) - pca.channelMean[i % 3]) < 1e-5);
            QVERIFY(std::abs(cov.trace() - pca.totalVariance) < 1e-4 * cov.trace());
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(cov);
            for (int d = 0; d < pca.dims; ++d) {
                const double lambda = solver.eigenvalues()(M - 1 - d);
                QVERIFY2(std::abs(pca.eigenvalues[d] - lambda) < 1e-4 * (1 + lambda),
                         qPrintable(QString("eigenvalue %1: %2 vs %3")
                                        .arg(d).arg(pca.eigenvalues[d]).arg(lambda)));
                Eigen::VectorXd b(M);
                for (int i = 0; i < M; ++i) b(i) = pca.basis[size_t(d) * M + i];
                // A unit eigenvector of the brute-force covariance …
                QVERIFY(std::abs(b.norm() - 1.0) < 1e-5);
                QVERIFY((cov * b - lambda * b).norm() < 1e-4 * (1 + lambda));
                // … with its largest-magnitude component positive.
                int largest = 0;
                for (int i = 1; i < M; ++i)
                    if (std::abs(b(i)) > std::abs(b(largest)) + 1e-9) largest = i;
                QVERIFY(b(largest) > 0);
            }
            QVERIFY(pca.eigenvalues[0] >= pca.eigenvalues[1]);
            QVERIFY(pca.keptVariance() > 0 && pca.keptVariance() <= 1.0 + 1e-6);

            // Projection = explicit dot products with the centred neighbourhood vectors.
            const Image projected = projectNeighbourhoods(pca, img, spacing);
            QCOMPARE(projected.channelCount(), pca.dims);
            for (int y = 0; y < img.height(); ++y)
                for (int x = 0; x < img.width(); ++x) {
                    auto v = gather(img, offsets, weights, x, y, spacing);
                    for (int d = 0; d < pca.dims; ++d) {
                        double s = 0;
                        for (int i = 0; i < M; ++i)
                            s += pca.basis[size_t(d) * M + i] * (v[i] - mean(i));
                        QVERIFY2(std::abs(projected.at(x, y, d) - s) < 1e-4,
                                 qPrintable(QString("(%1,%2) dim %3: %4 vs %5")
                                                .arg(x).arg(y).arg(d)
                                                .arg(projected.at(x, y, d)).arg(s)));
                    }
                }
        }
    }

    void projectionSumsInInputOrderBitForBit() {
        // The projection's documented arithmetic, in float: y_d = −k_d, then + (b_d,i · w_c) ·
        // f_c(p + o·s) for the inputs i = o·C + c in order, zero coefficients skipped, with
        // k_d = Σ_i b_d,i · mean_c in double. Checked bit for bit on awkward shapes: widths below
        // and not a multiple of the eight-texel blocks, offsets reaching farther than the width,
        // axis counts that are not a multiple of eight, a channel of weight zero (no terms).
        struct Case { int w, h, channels, window, dims, spacing; };
        for (const Case& k : {Case{9, 7, 3, 3, 5, 1}, Case{6, 5, 2, 5, 12, 3}, Case{3, 4, 4, 3, 16, 2},
                              Case{17, 3, 3, 5, 8, 1}}) {
            const Image img = randomImage(k.w, k.h, k.channels, unsigned(k.w * 31 + k.dims));
            std::vector<float> weights(k.channels, 1.0f);
            weights[1] = 0.0f;  // no terms from channel 1
            weights[0] = 0.7f;
            const std::vector<Offset> offsets = windowOffsets(k.window);
            const NeighbourhoodPca pca =
                computeNeighbourhoodPca(img, offsets, k.dims, weights, k.spacing);
            const Image projected = projectNeighbourhoods(pca, img, k.spacing);
            const int M = pca.inputSize(), C = k.channels;
            for (int d = 0; d < pca.dims; ++d) {
                double constant = 0;
                for (int i = 0; i < M; ++i)
                    constant += double(pca.basis[size_t(d) * M + i]) * pca.channelMean[i % C];
                for (int y = 0; y < k.h; ++y)
                    for (int x = 0; x < k.w; ++x) {
                        float acc = -float(constant);
                        for (int i = 0; i < M; ++i) {
                            const float b = pca.basis[size_t(d) * M + i] * pca.channelWeights[i % C];
                            if (b == 0.0f) continue;
                            const Offset& o = offsets[size_t(i / C)];
                            acc += b * img.atWrapped(x + o.dx * k.spacing, y + o.dy * k.spacing, i % C);
                        }
                        const float got = projected.at(x, y, d);
                        QVERIFY2(std::memcmp(&acc, &got, sizeof acc) == 0,
                                 qPrintable(QString("%1×%2, %3 dims, spacing %4: (%5,%6) axis %7: "
                                                    "%8 vs %9")
                                                .arg(k.w).arg(k.h).arg(pca.dims).arg(k.spacing)
                                                .arg(x).arg(y).arg(d)
                                                .arg(double(got), 0, 'g', 9)
                                                .arg(double(acc), 0, 'g', 9)));
                    }
            }
        }
    }

    void projectionOfAnotherImageUsesSourceMean() {
        // A constant target projects to −basis·mean + basis·(weighted constant).
        const Image src = randomImage(8, 8, 2, 3);
        const NeighbourhoodPca pca = computeNeighbourhoodPca(src, windowOffsets(3), 4, {});
        Image target(5, 6, src.channelNames(), 0.25f);
        const Image p = projectNeighbourhoods(pca, target);
        for (int d = 0; d < pca.dims; ++d) {
            double expected = 0;
            for (int i = 0; i < pca.inputSize(); ++i)
                expected += pca.basis[size_t(d) * pca.inputSize() + i] *
                            (0.25 - pca.channelMean[i % 2]);
            QVERIFY(std::abs(p.at(3, 4, d) - expected) < 1e-5);
        }
        // A channel-count mismatch is an error, not a crash.
        QVERIFY_THROWS_EXCEPTION(Error, projectNeighbourhoods(pca, Image::single(4, 4)));
    }

    void pcaIsDeterministicAcrossThreadCounts() {
        const Image img = randomImage(32, 24, 4, 5);
        setThreadCount(1);
        const NeighbourhoodPca a = computeNeighbourhoodPca(img, windowOffsets(5), 8, {});
        const Image pa = projectNeighbourhoods(a, img);
        setThreadCount(2);
        const NeighbourhoodPca b = computeNeighbourhoodPca(img, windowOffsets(5), 8, {});
        const Image pb = projectNeighbourhoods(b, img);
        QVERIFY(a.basis == b.basis);
        QVERIFY(pa == pb);
    }

    void groupWeightsBalanceVariance() {
        Image img(16, 16, {"height", "normal.x", "normal.y"});
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) {
                img.at(x, y, 0) = 10.0f * float(x % 2);       // variance 25
                img.at(x, y, 1) = float(y % 2);               // variance 0.25
                img.at(x, y, 2) = float((x + y) % 2);         // variance 0.25
            }
        const auto w = groupBalancedWeights(img, {0, 1, 1}, {1.0f, 2.0f});
        QVERIFY(std::abs(w[0] - 1.0f / 5.0f) < 1e-5f);
        QVERIFY(std::abs(w[1] - 2.0f / std::sqrt(0.5f)) < 1e-4f);
        QCOMPARE(w[1], w[2]);
        // A constant group gets weight 0 instead of a division by zero.
        Image flat(4, 4, {"a"}, 3.0f);
        QCOMPARE(groupBalancedWeights(flat, {0}, {1.0f})[0], 0.0f);
    }

    void kCoherenceMatchesBruteForce() {
        const int W = 19, H = 13, dims = 8;
        std::mt19937 rng(7);
        std::uniform_int_distribution<int> q(0, 5);  // few distinct values: many exact ties
        std::vector<float> v(size_t(W) * H * dims);
        for (auto& x : v) x = float(q(rng)) * 0.5f;
        for (int k : {1, 2, 5}) {
            for (int radius : {0, 1, 3})
            for (int stride : {1, 2}) {
                setThreadCount(2);
                const auto sets = computeKCoherence(v.data(), dims, W, H, k, radius, stride);
                for (int i = 0; i < W * H; ++i) {
                    std::vector<std::pair<float, int>> all;
                    for (int j = 0; j < W * H; ++j)
                        if ((j % W) % stride == 0 && (j / W) % stride == 0 &&
                            !withinTorusRadius(i, j, W, H, radius))
                            all.push_back({squaredDistance(&v[size_t(i) * dims],
                                                           &v[size_t(j) * dims], dims),
                                           j});
                    std::sort(all.begin(), all.end());
                    QCOMPARE(sets[size_t(i) * k], i);
                    for (int j = 1; j < k; ++j)
                        QCOMPARE(sets[size_t(i) * k + j], all[j - 1].second);
                }
            }
        }
        // The exclusion zone really excludes: radius ≥ half the torus leaves only the texel.
        const auto none = computeKCoherence(v.data(), dims, W, H, 3, 20);
        for (int i = 0; i < W * H; ++i) QCOMPARE(none[size_t(i) * 3 + 2], i);
    }
};

QTEST_APPLESS_MAIN(TestAppearanceSpace)
#include "test_appearance_space.moc"

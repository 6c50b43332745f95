// Gaussian blur: against a brute-force wrapped 2D convolution, conservation, wrap symmetry,
// thread independence, parameter checks.
#include <QtTest>

#include "edit_test_util.h"
#include "nodes/edit/blur.h"

using namespace mg;
using namespace edittest;

namespace {

// Direct 2D convolution with the 2D Gaussian exp(−(dx²+dy²)/2σ²) over the (2r+1)² window,
// normalised in double, wrapping every tap: the definition, with no separability.
Image bruteForceBlur(const Image& in, double sigma, int r) {
    Image out(in.width(), in.height(), in.channelNames());
    double total = 0.0;
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) total += std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
    for (int c = 0; c < in.channelCount(); ++c)
        for (int y = 0; y < in.height(); ++y)
            for (int x = 0; x < in.width(); ++x) {
                double acc = 0.0;
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx)
                        acc += std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma)) *
                               in.atWrapped(x + dx, y + dy, c);
                out.at(x, y, c) = float(acc / total);
            }
    return out;
}

double mean(const Image& img, int c) {
    double s = 0.0;
    for (size_t i = 0; i < img.pixelCount(); ++i) s += img.channel(c)[i];
    return s / double(img.pixelCount());
}

// A rough, non-smooth input: every texel independent.
Image randomImage(int w, int h, int channels, uint32_t seed) {
    std::vector<std::string> names;
    for (int c = 0; c < channels; ++c) names.push_back("n" + std::to_string(c));
    Image img(w, h, names);
    for (float& v : img.pixels()) {
        seed = seed * 1664525u + 1013904223u;
        v = float(seed >> 8) / float(1u << 24);
    }
    return img;
}

}  // namespace

class TestEditBlur : public QObject {
    Q_OBJECT

private slots:
    void kernelIsNormalisedAndSymmetric() {
        for (float sigma : {0.3f, 1.0f, 4.0f, 16.0f}) {
            const auto k = gaussianKernel(sigma);
            const int r = gaussianRadius(sigma);
            QCOMPARE(int(k.size()), 2 * r + 1);
            QVERIFY(r >= int(std::ceil(3.0 * sigma)));  // truncated at 3σ or more
            double sum = 0.0;
            for (float w : k) sum += w;
            QVERIFY(std::fabs(sum - 1.0) < 1e-6);
            for (int i = 0; i < r; ++i) QCOMPARE(k[size_t(i)], k[size_t(2 * r - i)]);
            // Exact Gaussian shape: ratio of neighbouring weights.
            QVERIFY(std::fabs(double(k[size_t(r + 1)]) / k[size_t(r)] -
                              std::exp(-1.0 / (2.0 * sigma * sigma))) < 1e-6);
        }
        QCOMPARE(gaussianRadius(0.0f), 0);
    }

    void matchesBruteForceConvolution_data() {
        QTest::addColumn<float>("sigma");
        QTest::newRow("0.5") << 0.5f;
        QTest::newRow("1") << 1.0f;
        QTest::newRow("2.5") << 2.5f;
        QTest::newRow("6 (kernel wraps several times)") << 6.0f;
    }
    void matchesBruteForceConvolution() {
        QFETCH(float, sigma);
        const Image in = randomImage(17, 13, 2, 7);
        const Image fast = gaussianBlur(in, sigma);
        const Image ref = bruteForceBlur(in, sigma, gaussianRadius(sigma));
        QVERIFY(fast.channelNames() == in.channelNames());
        const double err = maxAbsDiff(fast, ref);
        QVERIFY2(err < 1e-5, qPrintable(QString("max error %1").arg(err)));
    }

    void truncationErrorIsSmall() {
        // Against a kernel truncated at 10σ (≈ the untruncated periodic Gaussian).
        const Image in = randomImage(40, 40, 1, 3);
        const float sigma = 2.0f;
        const double err = maxAbsDiff(gaussianBlur(in, sigma), bruteForceBlur(in, sigma, 20));
        QVERIFY2(err < 2e-4, qPrintable(QString("max error %1").arg(err)));
    }

    void zeroRadiusIsIdentity() {
        const Image in = randomImage(9, 5, 3, 11);
        QVERIFY(gaussianBlur(in, 0.0f) == in);
    }

    void preservesMeanAndConstants() {
        const Image in = randomImage(31, 22, 1, 5);
        for (float sigma : {0.7f, 3.0f, 12.0f}) {
            const Image out = gaussianBlur(in, sigma);
            QVERIFY(std::fabs(mean(out, 0) - mean(in, 0)) < 1e-6);
        }
        const Image flat = Image::single(20, 11, "height", 0.37f);
        const Image out = gaussianBlur(flat, 5.0f);
        for (float v : out.pixels()) QVERIFY(std::fabs(v - 0.37f) < 1e-6f);
    }

    void impulseWrapsSymmetrically() {
        const int W = 16, H = 12;
        Image impulse = Image::single(W, H);
        impulse.at(0, 0) = 1.0f;
        const Image out = gaussianBlur(impulse, 1.5f);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                QCOMPARE(out.at(x, y), out.at((W - x) % W, y));
                QCOMPARE(out.at(x, y), out.at(x, (H - y) % H));
            }
        // The mass reaching the opposite edges equals the mass next to the impulse.
        QVERIFY(out.at(W - 1, 0) > 0.05f);
        QCOMPARE(out.at(W - 1, H - 1), out.at(1, 1));
        // Separable: the 2D response is the product of the 1D kernel weights.
        const auto k = gaussianKernel(1.5f);
        const int r = gaussianRadius(1.5f);
        QVERIFY(std::fabs(out.at(2, 1) - k[size_t(r + 2)] * k[size_t(r + 1)]) < 1e-7f);
    }

    void keepsTileableImagesSeamless() {
        const Image in = tileablePattern(48, 40, 2, 9);
        QVERIFY(seamless(in));
        for (float sigma : {1.0f, 3.0f, 9.0f}) QVERIFY(seamless(gaussianBlur(in, sigma)));
    }

    void threadCountDoesNotChangeResult() {
        const Image in = randomImage(64, 72, 2, 13);
        checkThreadIndependent([&] { return gaussianBlur(in, 2.5f); });
        checkThreadIndependent([&] { return gaussianBlur(in, 10.0f); });
    }

    void rejectsBadRadius() {
        const Image in = randomImage(4, 4, 1, 1);
        QVERIFY_THROWS_EXCEPTION(Error, gaussianBlur(in, -1.0f));
        QVERIFY_THROWS_EXCEPTION(Error, gaussianBlur(in, NAN));
    }

    void honoursCancellation() {
        const Image in = randomImage(64, 64, 1, 1);
        CancelToken token;
        token.cancel();
        QVERIFY_THROWS_EXCEPTION(Cancelled, gaussianBlur(in, 2.0f, &token));
    }
};

QTEST_GUILESS_MAIN(TestEditBlur)
#include "test_edit_blur.moc"

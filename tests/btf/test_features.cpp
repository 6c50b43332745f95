// features.mesostructure: channel layout, the flat-field hemisphere, SH occlusion against
// brute-force ray casting, horizons against brute force, tiling, determinism, the node.
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "graph/evaluator.h"
#include "graph/parallel.h"
#include "nodes/features/mesostructure.h"
#include "nodes/io/image_file.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

const double kPi = std::numbers::pi;

Image testField(int w, int h) {
    Image img = Image::single(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.at(x, y) = float(std::sin(2 * kPi * 2 * x / w) * std::cos(2 * kPi * y / h) +
                                 0.5 * std::sin(2 * kPi * (x + 3 * y) / w));
    return img;
}

float bilinear(const Image& img, double x, double y, float scale) { return img.sampleWrapped(float(x), float(y)) * scale; }

// Ray-cast visibility from texel (x, y) in direction (θ, φ), fine steps, up to one period.
bool rayVisible(const Image& hf, float scale, int x, int y, double theta, double phi) {
    double z0 = hf.at(x, y) * scale;
    double dx = std::sin(theta) * std::cos(phi), dy = std::sin(theta) * std::sin(phi), dz = std::cos(theta);
    double rxy = std::hypot(dx, dy);
    if (rxy < 1e-9) return true;
    double step = 0.05 / rxy;
    for (double t = step; t * rxy < hf.width(); t += step)
        if (bilinear(hf, x + t * dx, y + t * dy, scale) > z0 + t * dz + 1e-5) return false;
    return true;
}

// Brute-force SH projection of the ray-cast visibility (midpoint rule in φ and cos θ).
std::array<double, 25> bruteForceSh(const Image& hf, float scale, int x, int y) {
    std::array<double, 25> c{};
    const int nPhi = 96, nZ = 48;
    for (int i = 0; i < nPhi; ++i)
        for (int j = 0; j < nZ; ++j) {
            double phi = 2 * kPi * (i + 0.5) / nPhi, z = (j + 0.5) / nZ, theta = std::acos(z);
            if (!rayVisible(hf, scale, x, y, theta, phi)) continue;
            auto Y = evalRealSh(float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)), float(z));
            for (int k = 0; k < 25; ++k) c[k] += Y[k] * (2 * kPi / nPhi) * (1.0 / nZ);
        }
    return c;
}

}  // namespace

class TestFeatures : public QObject {
    Q_OBJECT
private slots:
    void channelNamesAndShBasis() {
        auto names = mesostructureChannelNames();
        QCOMPARE(int(names.size()), 29);
        QCOMPARE(names[0], std::string("height"));
        QCOMPARE(names[3], std::string("normal.z"));
        QCOMPARE(names[4], std::string("occ.sh00"));
        QCOMPARE(names[28], std::string("occ.sh24"));
        // Orthonormality of the basis by quadrature over the sphere.
        double gram[25][25] = {};
        const int nPhi = 64, nZ = 256;
        for (int i = 0; i < nPhi; ++i)
            for (int j = 0; j < nZ; ++j) {
                double phi = 2 * kPi * (i + 0.5) / nPhi, z = -1 + 2 * (j + 0.5) / nZ, s = std::sqrt(1 - z * z);
                auto Y = evalRealSh(float(s * std::cos(phi)), float(s * std::sin(phi)), float(z));
                for (int a = 0; a < 25; ++a)
                    for (int b = 0; b < 25; ++b) gram[a][b] += Y[a] * Y[b] * (2 * kPi / nPhi) * (2.0 / nZ);
            }
        double worst = 0;
        for (int a = 0; a < 25; ++a)
            for (int b = 0; b < 25; ++b) worst = std::max(worst, std::abs(gram[a][b] - (a == b)));
        QVERIFY2(worst < 1e-3, qPrintable(QString::number(worst)));
        // No Condon–Shortley phase: Y_1^1 ∝ +x, Y_1^-1 ∝ +y.
        auto Y = evalRealSh(1, 0, 0);
        QVERIFY(std::abs(Y[3] - std::sqrt(3 / (4 * kPi))) < 1e-6);
        Y = evalRealSh(0, 1, 0);
        QVERIFY(std::abs(Y[1] - std::sqrt(3 / (4 * kPi))) < 1e-6);
    }

    void flatFieldSeesTheWholeHemisphere() {
        Image f = computeMesostructureFeatures(Image::single(16, 8, "height", 3.0f), {32, 5.0f});
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 16; ++x) {
                QCOMPARE(f.at(x, y, 0), 3.0f);
                QCOMPARE(f.at(x, y, 3), 1.0f);
                QCOMPARE(f.at(x, y, 1), 0.0f);
                for (int j = 0; j < 25; ++j) {
                    double want = j == 0 ? std::sqrt(kPi) : j == 2 ? std::sqrt(3 * kPi) / 2
                                  : j == 12 ? -std::sqrt(7 * kPi) / 8 : 0.0;
                    QVERIFY2(std::abs(f.at(x, y, 4 + j) - want) < 1e-4,
                             qPrintable(QString("coefficient %1: %2 vs %3").arg(j).arg(f.at(x, y, 4 + j)).arg(want)));
                }
            }
    }

    void horizonsMatchBruteForce() {
        Image hf = testField(32, 32);
        MesostructureParams p{16, 4.0f};
        std::vector<float> slopes = computeHorizonSlopes(hf, p);
        double sumErr = 0;
        int count = 0;
        std::vector<double> errs;
        for (int k = 0; k < 16; ++k)
            for (int y = 0; y < 32; y += 3)
                for (int x = 0; x < 32; x += 3) {
                    double phi = 2 * kPi * k / 16, best = 0;
                    double dx = std::cos(phi), dy = std::sin(phi);
                    // From the sweep's first sample distance on (one column or row step): the
                    // sweeps, like a triangle mesh over the texels, see no sub-texel slope.
                    for (double t = 1 / std::max(std::abs(dx), std::abs(dy)); t < 32; t += 0.05)
                        best = std::max(best, (bilinear(hf, x + t * dx, y + t * dy, 4) - hf.at(x, y) * 4.0) / t);
                    double err = std::abs(std::atan(slopes[size_t(k) * 1024 + y * 32 + x]) - std::atan(best));
                    errs.push_back(err);
                    sumErr += err;
                    ++count;
                }
        std::sort(errs.begin(), errs.end());
        double p95 = errs[errs.size() * 95 / 100], maxErr = errs.back();
        qInfo("horizon elevation vs brute force: mean %.3f deg, 95th percentile %.3f deg, max %.3f deg",
              sumErr / count * 180 / kPi, p95 * 180 / kPi, maxErr * 180 / kPi);
        QVERIFY(sumErr / count < 1.0 * kPi / 180);
        QVERIFY(p95 < 3.0 * kPi / 180);
    }

    void shOcclusionMatchesRayCasting() {
        Image hf = testField(32, 32);
        const float scale = 4.0f;
        Image f = computeMesostructureFeatures(hf, {64, scale});
        std::mt19937 rng(7);
        std::uniform_int_distribution<int> texel(0, 31);
        double coeffErr = 0, visErr = 0, visErrFloor = 0;
        int nCoeff = 0, nVis = 0;
        for (int trial = 0; trial < 6; ++trial) {
            int x = texel(rng), y = texel(rng);
            auto ref = bruteForceSh(hf, scale, x, y);
            for (int j = 0; j < 25; ++j, ++nCoeff) coeffErr += std::pow(f.at(x, y, 4 + j) - ref[j], 2);
            // Reconstructed visibility at random upper-hemisphere directions vs ray casting,
            // and the same for the exact projection (the floor set by truncating at l = 4).
            std::uniform_real_distribution<double> u(0, 1);
            for (int i = 0; i < 200; ++i, ++nVis) {
                double z = u(rng), phi = 2 * kPi * u(rng), s = std::sqrt(1 - z * z);
                auto Y = evalRealSh(float(s * std::cos(phi)), float(s * std::sin(phi)), float(z));
                double vSh = 0, vRef = 0;
                for (int j = 0; j < 25; ++j) vSh += f.at(x, y, 4 + j) * Y[j], vRef += ref[j] * Y[j];
                double truth = rayVisible(hf, scale, x, y, std::acos(z), phi) ? 1 : 0;
                visErr += std::abs(vSh - truth);
                visErrFloor += std::abs(vRef - truth);
            }
        }
        double coeffRms = std::sqrt(coeffErr / nCoeff);
        qInfo("SH occlusion, 64 azimuths: coefficient RMS error vs brute-force projection %.4f; "
              "visibility mean abs error %.4f (exact projection truncated at l=4: %.4f)",
              coeffRms, visErr / nVis, visErrFloor / nVis);
        QVERIFY(coeffRms < 0.03);
        QVERIFY(visErr / nVis < visErrFloor / nVis + 0.02);
        QVERIFY(visErr / nVis < 0.25);
    }

    void tiles() {
        // Each tile of the 2×2 tiled field has the single tile's features (the sweeps see at least one
        // period either way; height and normals exactly, occlusion up to direction snapping, which
        // depends on the width, and far-horizon effects).
        Image hf = testField(24, 16);
        Image big = Image::single(48, 32);
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 48; ++x) big.at(x, y) = hf.atWrapped(x, y);
        Image a = computeMesostructureFeatures(hf, {32, 3.0f});
        Image b = computeMesostructureFeatures(big, {32, 3.0f});
        double maxOcc = 0, sumOcc = 0;
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 48; ++x) {
                for (int c = 0; c < 4; ++c) QCOMPARE(b.at(x, y, c), a.at(x % 24, y % 16, c));
                for (int c = 4; c < 29; ++c) {
                    double d = std::abs(b.at(x, y, c) - a.at(x % 24, y % 16, c));
                    maxOcc = std::max(maxOcc, d);
                    sumOcc += d / (48 * 32 * 25);
                }
            }
        qInfo("tiling: occlusion coefficient difference mean %.5f, max %.4f", sumOcc, maxOcc);
        QVERIFY(sumOcc < 0.005);
        QVERIFY(maxOcc < 0.1);
    }

    void deterministicForAnyThreadCount() {
        Image hf = testField(40, 36);
        setThreadCount(1);
        Image a = computeMesostructureFeatures(hf, {24, 2.0f});
        setThreadCount(2);
        Image b = computeMesostructureFeatures(hf, {24, 2.0f});
        QVERIFY(a == b);
        QVERIFY_THROWS_EXCEPTION(Error, computeMesostructureFeatures(hf, {2, 1.0f}));
    }

    void nodeWritesTheSameFeatures() {
        QTemporaryDir dir;
        std::string file = dir.filePath("h.exr").toStdString();
        Image hf = testField(16, 16);
        writeImageFile(hf, file, {ImageWriteOptions::Depth::Float});
        Graph g(builtinRegistry());
        g.addNode("io.image_read", "h");
        g.setParam("h", "file", file);
        g.addNode("features.mesostructure", "f");
        g.setParam("f", "azimuths", 16ll);
        g.setParam("f", "scale", 2.0);
        g.connect(PortRef{"h", "image"}, PortRef{"f", "height"});
        ValueCache cache;
        Evaluator ev(g, cache);
        auto f = dataAs<Image>(ev.evaluate(PortRef{"f", "features"}));
        QVERIFY(f);
        QVERIFY(*f == computeMesostructureFeatures(hf, {16, 2.0f}));
        // 29 channels survive a round trip through one EXR.
        std::string out = dir.filePath("f.exr").toStdString();
        writeImageFile(*f, out, {ImageWriteOptions::Depth::Float});
        QVERIFY(readImageFile(out) == *f);
    }
};

QTEST_MAIN(TestFeatures)
#include "test_features.moc"

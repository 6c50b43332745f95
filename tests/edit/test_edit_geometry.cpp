// Transform and warp: exact rolls and index permutations, lattice snapping, tiling, noise.
#include <QtTest>

#include "edit_test_util.h"
#include "nodes/edit/transform.h"
#include "nodes/edit/warp.h"

using namespace mg;
using namespace edittest;

namespace {

TransformParams offsetBy(double u, double v, bool keepTiling = true) {
    TransformParams p;
    p.offset = {u, v};
    p.keepTiling = keepTiling;
    return p;
}

Image constantField(int w, int h, float dx, float dy) {
    Image f(w, h, {"dx", "dy"});
    std::fill(f.channel(0), f.channel(0) + f.pixelCount(), dx);
    std::fill(f.channel(1), f.channel(1) + f.pixelCount(), dy);
    return f;
}

}  // namespace

class TestEditGeometry : public QObject {
    Q_OBJECT

    const Image pattern = tileablePattern(16, 12, 2, 21);

private slots:
    void integerOffsetIsExactRoll() {
        for (bool keep : {true, false}) {
            QVERIFY(transformImage(pattern, offsetBy(0.25, -0.5, keep)) == roll(pattern, 4, -6));
            QVERIFY(transformImage(pattern, offsetBy(-1.0 / 16, 1.0 / 12, keep)) ==
                    roll(pattern, -1, 1));
            QVERIFY(transformImage(pattern, offsetBy(3.0, 0.0, keep)) == pattern);
        }
    }

    void halfTexelOffsetAveragesNeighbours() {
        const Image out = transformImage(pattern, offsetBy(0.5 / 16, 0.0));
        for (int x = 0; x < 16; ++x) {
            const float expected = pattern.at((x + 15) % 16, 3, 1) +
                                   (pattern.at(x, 3, 1) - pattern.at((x + 15) % 16, 3, 1)) * 0.5f;
            QCOMPARE(out.at(x, 3, 1), expected);
        }
    }

    void quarterTurnsOfSquareImagesPermuteTexels() {
        const int N = 10;
        const Image sq = tileablePattern(N, N, 1, 5);
        for (bool keep : {true, false}) {
            TransformParams p;
            p.keepTiling = keep;
            p.rotationDegrees = 90.0;
            const Image r90 = transformImage(sq, p);
            p.rotationDegrees = -270.0;
            QVERIFY(transformImage(sq, p) == r90);
            p.rotationDegrees = 180.0;
            const Image r180 = transformImage(sq, p);
            for (int y = 0; y < N; ++y)
                for (int x = 0; x < N; ++x) {
                    QCOMPARE(r90.at(x, y), sq.at(y, N - 1 - x));
                    QCOMPARE(r180.at(x, y), sq.at(N - 1 - x, N - 1 - y));
                }
        }
    }

    void mirrorScaleFlips() {
        TransformParams p;
        p.scale = {-1.0, 1.0};
        const Image out = transformImage(pattern, p);
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 16; ++x) QCOMPARE(out.at(x, y, 0), pattern.at(15 - x, y, 0));
    }

    void halfScaleRepeatsTheTile() {
        TransformParams p;
        p.scale = {0.5, 1.0 / 3.0};
        const Image out = transformImage(pattern, p);
        for (int c = 0; c < 2; ++c)
            for (int y = 0; y < 12; ++y)
                for (int x = 0; x < 16; ++x) {
                    QCOMPARE(out.at((x + 8) % 16, y, c), out.at(x, y, c));
                    QCOMPARE(out.at(x, (y + 4) % 12, c), out.at(x, y, c));
                }
    }

    void keepTilingSnapsToLatticeMaps() {
        TransformParams p;
        p.rotationDegrees = 40.0;  // nearest lattice map: 45° with scale 1/sqrt(2)
        // Row-major [[1, 1], [-1, 1]]; glm stores columns.
        QVERIFY(transformInverseMatrix(p, 32, 32) == glm::dmat2(1.0, -1.0, 1.0, 1.0));
        // In tile units of a non-square image the snapped map is an integer matrix.
        p.scale = {0.3, 0.7};
        const glm::dmat2 k = transformInverseMatrix(p, 40, 24);
        const double n[2] = {40, 24};
        for (int col = 0; col < 2; ++col)
            for (int row = 0; row < 2; ++row) {
                const double a = k[col][row] * n[col] / n[row];
                QVERIFY(std::fabs(a - std::round(a)) < 1e-12);
            }
        // Magnifying cannot tile: the snapped map falls back to the identity.
        p.rotationDegrees = 0.0;
        p.scale = {3.0, 3.0};
        QVERIFY(transformInverseMatrix(p, 16, 16) == glm::dmat2(1.0));
        // Without keepTiling the exact map is used.
        p.keepTiling = false;
        QVERIFY(std::fabs(transformInverseMatrix(p, 16, 16)[0][0] - 1.0 / 3.0) < 1e-15);
    }

    void transformsStaySeamless() {
        const Image in = tileablePattern(48, 40, 2, 7);
        const TransformParams cases[] = {
            {{1.0, 1.0}, 33.0, {0.37, -0.21}, true},
            {{0.5, 0.25}, 0.0, {0.1, 0.0}, true},
            {{0.7, 1.4}, -61.0, {0.0, 0.4}, true},
            {{1.0, 1.0}, 0.0, {0.123, 0.456}, false},  // any offset tiles
        };
        for (const TransformParams& p : cases) QVERIFY(seamless(transformImage(in, p), 2.0));
    }

    void seamCheckDetectsFreeRotation() {
        // The check can fail: a free 30° rotation of a tileable image leaves a seam.
        const Image in = tileablePattern(48, 40, 1, 7, 2);
        TransformParams p;
        p.rotationDegrees = 30.0;
        p.keepTiling = false;
        QVERIFY(!seamless(transformImage(in, p), 2.0));
    }

    void transformIsThreadIndependent() {
        const Image in = tileablePattern(64, 72, 2, 3);
        TransformParams p{{0.8, 1.3}, 21.0, {0.3, 0.1}, false};
        checkThreadIndependent([&] { return transformImage(in, p); });
    }

    void transformRejectsZeroScale() {
        TransformParams p;
        p.scale = {0.0, 1.0};
        QVERIFY_THROWS_EXCEPTION(Error, transformImage(pattern, p));
    }

    void zeroFieldIsIdentity() {
        QVERIFY(warpByField(pattern, constantField(16, 12, 0.0f, 0.0f), 1.0f) == pattern);
        const Image busy = tileablePattern(16, 12, 2, 99);
        QVERIFY(warpByField(pattern, busy, 0.0f) == pattern);
    }

    void constantWholeTexelFieldIsRoll() {
        // dx = 3/16, dy = −2/12 tile → the content moves 3 texels right and 2 up.
        QVERIFY(warpByField(pattern, constantField(16, 12, 3.0f / 16, -2.0f / 12), 1.0f) ==
                roll(pattern, 3, -2));
        QVERIFY(warpByField(pattern, constantField(16, 12, 1.0f / 16, 0.5f / 12), 2.0f) ==
                roll(pattern, 2, 1));
    }

    void fieldDisplacementIsPerTexel() {
        // Only texel (5, 4) is displaced, by one texel in x: it takes its left neighbour.
        Image field = constantField(16, 12, 0.0f, 0.0f);
        field.at(5, 4, 0) = 1.0f / 16;
        const Image out = warpByField(pattern, field, 1.0f);
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 16; ++x)
                QCOMPARE(out.at(x, y, 1), x == 5 && y == 4 ? pattern.at(4, 4, 1) : pattern.at(x, y, 1));
    }

    void fieldChecks() {
        const Image one = Image::single(16, 12);
        QVERIFY_THROWS_EXCEPTION(Error, warpByField(pattern, one, 1.0f));
        const Image small = constantField(8, 6, 2.0f / 16, 0.0f);
        try {
            warpByField(pattern, small, 1.0f);
            QFAIL("expected an error");
        } catch (const Error& e) {
            QVERIFY2(QString(e.what()).contains("8x6") && QString(e.what()).contains("16x12"),
                     e.what());
        }
        QVERIFY(warpByField(pattern, small, 1.0f, true) == roll(pattern, 2, 0));
    }

    void fieldWarpStaysSeamless() {
        const Image in = tileablePattern(48, 40, 2, 11);
        Image field = tileablePattern(48, 40, 2, 12, 2);
        for (float& v : field.pixels()) v -= 0.5f;
        QVERIFY(seamless(warpByField(in, field, 0.05f), 2.0));
    }

    void noiseFieldTilesAndIsBounded() {
        NoiseWarpParams p;
        p.periods = 3;
        p.octaves = 3;
        p.seed = 5;
        const Image f = noiseWarpField(48, 40, p);
        QCOMPARE(f.channelCount(), 2);
        float lo = 1, hi = -1;
        for (float v : f.pixels()) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        QVERIFY(lo >= -1.0f && hi <= 1.0f);
        QVERIFY(hi - lo > 0.3f);  // not flat
        QVERIFY(seamless(f));
        // The two axes are decorrelated.
        double diff = 0.0;
        for (size_t i = 0; i < f.pixelCount(); ++i)
            diff = std::max(diff, double(std::fabs(f.channel(0)[i] - f.channel(1)[i])));
        QVERIFY(diff > 0.2);
    }

    void noiseWarpIsSeededAndSeamless() {
        const Image in = tileablePattern(48, 40, 1, 13);
        NoiseWarpParams p;
        p.periods = 4;
        p.amount = 0.04f;
        p.seed = 1;
        const Image w1 = warpByNoise(in, p);
        QVERIFY(warpByNoise(in, p) == w1);
        QVERIFY(seamless(w1, 2.0));
        QVERIFY(maxAbsDiff(w1, in) > 0.01);
        p.seed = 2;
        QVERIFY(maxAbsDiff(warpByNoise(in, p), w1) > 0.01);
        p.amount = 0.0f;
        QVERIFY(warpByNoise(in, p) == in);
        p.periods = 0;
        QVERIFY_THROWS_EXCEPTION(Error, warpByNoise(in, p));
    }

    void warpIsThreadIndependent() {
        const Image in = tileablePattern(64, 72, 2, 3);
        NoiseWarpParams p;
        p.octaves = 2;
        p.seed = 9;
        checkThreadIndependent([&] { return warpByNoise(in, p); });
    }
};

QTEST_GUILESS_MAIN(TestEditGeometry)
#include "test_edit_geometry.moc"

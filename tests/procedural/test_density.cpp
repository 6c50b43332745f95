// Periodic improved Perlin noise, fractal sums and the density nodes (issue 3, item 1).
#include <QtTest>
#include <algorithm>
#include <cmath>

#include "graph/evaluator.h"
#include "graph/graph.h"
#include "graph/parallel.h"
#include "nodes/procedural/density.h"
#include "nodes/procedural/perlin.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

// Largest |difference| between horizontally/vertically adjacent texels, split into the
// wrap-around seam (last column/row against the first) and the interior.
struct SeamStats {
    float seam = 0.0f, interior = 0.0f;
};
SeamStats seamStats(const Image& img) {
    SeamStats s;
    const int w = img.width(), h = img.height();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float dx = std::abs(img.at(x, y) - img.atWrapped(x + 1, y));
            const float dy = std::abs(img.at(x, y) - img.atWrapped(x, y + 1));
            (x == w - 1 ? s.seam : s.interior) = std::max(x == w - 1 ? s.seam : s.interior, dx);
            (y == h - 1 ? s.seam : s.interior) = std::max(y == h - 1 ? s.seam : s.interior, dy);
        }
    return s;
}

}  // namespace

class TestDensity : public QObject {
    Q_OBJECT

private slots:
    void cleanup() { setThreadCount(2); }

    void noiseIsExactlyPeriodic() {
        const PeriodicPerlin perlin(42);
        for (int px : {1, 2, 3, 5, 8, 17, 64}) {
            for (int py : {1, 4, 7}) {
                for (int k = 0; k < 200; ++k) {
                    // Dyadic coordinates: x + period is exact in float.
                    const float x = float(k * 37 % 512) / 64.0f - 3.0f;
                    const float y = float(k * 91 % 512) / 64.0f - 2.0f;
                    const float n = perlin.noise(x, y, px, py);
                    QCOMPARE(perlin.noise(x + float(px), y, px, py), n);
                    QCOMPARE(perlin.noise(x, y + float(py), px, py), n);
                    QCOMPARE(perlin.noise(x - float(3 * px), y + float(2 * py), px, py), n);
                }
            }
        }
    }

    void noiseIsZeroAtLatticePoints() {
        const PeriodicPerlin perlin(7);
        for (int i = -5; i < 20; ++i)
            for (int j = -5; j < 20; ++j)
                QCOMPARE(perlin.noise(float(i), float(j), 8, 6, i & 3), 0.0f);
    }

    void noiseIsBoundedAndNotTrivial() {
        const PeriodicPerlin perlin(3);
        float lo = 0.0f, hi = 0.0f;
        double sumSq = 0.0;
        const int n = 400;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const float v = perlin.noise(i * 0.0371f, j * 0.0413f, 16, 16);
                lo = std::min(lo, v);
                hi = std::max(hi, v);
                sumSq += double(v) * v;
            }
        QVERIFY(lo >= -1.0f && hi <= 1.0f);
        QVERIFY(hi > 0.5f && lo < -0.5f);  // uses a good part of the range
        QVERIFY(std::sqrt(sumSq / (n * n)) > 0.15);
        // A cell centre whose four gradients point at it attains the bound: (√2/2)·√2 = 1.
        const float fx = 0.5f, u = PeriodicPerlin::fade(0.5f);
        const float c = 0.70710678f;
        QCOMPARE(PeriodicPerlin::cellValue(fx, fx, u, u, c, c, -c, c, c, -c, -c, -c), 1.0f);
    }

    void seedsDecorrelateAndReproduce() {
        const PeriodicPerlin a(1), a2(1), b(2);
        int differ = 0;
        for (int k = 0; k < 100; ++k) {
            const float x = 0.31f * k, y = 0.17f * k + 0.5f;
            QCOMPARE(a.noise(x, y, 8, 8), a2.noise(x, y, 8, 8));
            differ += a.noise(x, y, 8, 8) != b.noise(x, y, 8, 8);
        }
        QVERIFY(differ > 90);
    }

    void octavePeriodsTile() {
        QCOMPARE(octavePeriod(4, 2.0f, 0), 4);
        QCOMPARE(octavePeriod(4, 2.0f, 3), 32);
        QCOMPARE(octavePeriod(3, 1.5f, 1), 5);  // round(4.5) = 5 (away from zero)
        QCOMPARE(octavePeriod(1, 0.5f, 4), 1);  // never below 1
        QCOMPARE(fractalAmplitude(FractalParams{}), 1.9375f);
        const PeriodicPerlin perlin(9);
        for (float lac : {2.0f, 1.7f, 2.5f}) {
            FractalParams p;
            p.octaves = 6;
            p.lacunarity = lac;
            for (bool turb : {false, true}) {
                p.turbulence = turb;
                for (int k = 0; k < 64; ++k) {
                    const float u = float(k) / 64.0f, v = float((k * 13) % 64) / 64.0f;
                    const float f = fractalNoise(perlin, u, v, 3, p);
                    QCOMPARE(fractalNoise(perlin, u + 1.0f, v, 3, p), f);
                    QCOMPARE(fractalNoise(perlin, u, v - 1.0f, 3, p), f);
                    QVERIFY(std::abs(f) <= fractalAmplitude(p));
                    if (turb) QVERIFY(f >= 0.0f);
                }
            }
        }
    }

    void imageMatchesPointwiseFractal() {
        FractalParams p;
        p.octaves = 4;
        p.lacunarity = 2.3f;
        p.gain = 0.6f;
        for (bool turb : {false, true}) {
            p.turbulence = turb;
            const Image img = fractalNoiseImage(48, 40, 3, p, 77);
            const PeriodicPerlin perlin(77);
            QCOMPARE(img.channelName(0), std::string("noise"));
            for (int y = 0; y < 40; ++y)
                for (int x = 0; x < 48; ++x) {
                    const float ref =
                        fractalNoise(perlin, float(x) / 48.0f, float(y) / 40.0f, 3, p);
                    QVERIFY2(
                        std::abs(img.at(x, y) - ref) <= 1e-6f,
                        qPrintable(
                            QString("%1,%2: %3 vs %4").arg(x).arg(y).arg(img.at(x, y)).arg(ref)));
                }
        }
    }

    void densityTilesWithoutSeam() {
        for (bool turb : {false, true}) {
            PerlinDensityParams p;
            p.fractal.turbulence = turb;
            p.scale = 5;
            p.contrast = 1.5f;
            const Image d = perlinDensity(256, 256, p, 5);
            const SeamStats s = seamStats(d);
            QVERIFY(s.interior > 0.0f);
            QVERIFY2(s.seam <= s.interior,
                     qPrintable(QString("seam %1 interior %2").arg(s.seam).arg(s.interior)));
            const auto [lo, hi] = std::minmax_element(d.pixels().begin(), d.pixels().end());
            QVERIFY(*lo >= 0.0f && *hi <= 1.0f);
            QVERIFY(*hi - *lo > 0.3f);
        }
    }

    void densityDeterministicAcrossThreads() {
        PerlinDensityParams p;
        setThreadCount(1);
        const Image one = perlinDensity(300, 200, p, 11);
        setThreadCount(2);
        const Image two = perlinDensity(300, 200, p, 11);
        QVERIFY(one == two);
        QVERIFY(!(perlinDensity(300, 200, p, 12) == two));
    }

    void densityMappingFormula() {
        // With one octave the density is the documented affine map of the noise.
        PerlinDensityParams p;
        p.fractal.octaves = 1;
        p.fractal.turbulence = false;
        p.contrast = 2.0f;
        p.randomness = 0.5f;
        const Image d = perlinDensity(32, 32, p, 3);
        const Image n = fractalNoiseImage(32, 32, p.scale, p.fractal, 3);
        for (int i = 0; i < 32 * 32; ++i) {
            const float m = 0.5f + 0.5f * n.pixels()[i];
            const float c = std::clamp(0.5f + 2.0f * (m - 0.5f), 0.0f, 1.0f);
            QVERIFY(std::abs(d.pixels()[i] - (0.5f + 0.5f * (c - 0.5f))) < 1e-6f);
        }
        p.randomness = 0.0f;
        const Image flat = perlinDensity(16, 16, p, 3);
        QVERIFY(std::all_of(flat.pixels().begin(), flat.pixels().end(),
                            [](float v) { return v == 0.5f; }));
    }

    void invalidParametersAreErrors() {
        FractalParams p;
        p.octaves = 0;
        QVERIFY_THROWS_EXCEPTION(Error, fractalNoiseImage(8, 8, 4, p, 1));
        p.octaves = 3;
        QVERIFY_THROWS_EXCEPTION(Error, fractalNoiseImage(8, 8, 0, p, 1));
        QVERIFY_THROWS_EXCEPTION(Error, fractalNoiseImage(0, 8, 4, p, 1));
        PerlinDensityParams d;
        d.randomness = 2.0f;
        QVERIFY_THROWS_EXCEPTION(Error, perlinDensity(8, 8, d, 1));
    }

    void imageDensityNormalises() {
        Image img(4, 2, {"r", "g"}, 0.0f);
        for (int x = 0; x < 4; ++x) {
            img.at(x, 0, 1) = 2.0f + x;  // 2..5
            img.at(x, 1, 1) = 3.0f;
        }
        const Image d = densityFromImage(img, 1);
        QCOMPARE(d.channelName(0), std::string("density"));
        QCOMPARE(d.at(0, 0), 0.0f);
        QCOMPARE(d.at(3, 0), 1.0f);
        QCOMPARE(d.at(1, 1), 1.0f / 3.0f);
        QCOMPARE(densityFromImage(img, 1, true).at(0, 0), 1.0f);
        const Image flat = densityFromImage(img, 0);  // constant channel
        QCOMPARE(flat.at(2, 1), 0.5f);
        QVERIFY_THROWS_EXCEPTION(Error, densityFromImage(img, 2));
    }

    void nodesEvaluateThroughTheGraph() {
        const NodeRegistry& reg = builtinRegistry();
        Graph g(reg);
        g.addNode("density.perlin", "D");
        g.setParam("D", "size", 64LL);
        g.setParam("D", "mode", std::string("fbm"));
        ValueCache cache;
        Evaluator eval(g, cache);
        const auto d = dataAs<Image>(eval.evaluate(PortRef{"D", "density"}));
        QVERIFY(d);
        QCOMPARE(d->width(), 64);
        QCOMPARE(d->channelName(0), std::string("density"));
        // The node's seed mixes in the graph seed (not reproducible from here): check the
        // density's range and that it tiles.
        const SeamStats s = seamStats(*d);
        QVERIFY(s.seam <= s.interior);
        const auto [lo, hi] = std::minmax_element(d->pixels().begin(), d->pixels().end());
        QVERIFY(*lo >= 0.0f && *hi <= 1.0f && *hi > *lo);
    }
};

QTEST_GUILESS_MAIN(TestDensity)
#include "test_density.moc"

// Baselines of the transfer experiment (nodes/synthesis/baselines.h): the average BRDF, normal
// mapping (flat target = the average everywhere; a tilted texel reads the average in its tilted
// frame; back-lit facets are black), the tilted frame, and the height-only / unconstrained
// syntheses (valid coordinates, what features they use, guidance error against full synthesis).
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <glm/geometric.hpp>

#include "graph/parallel.h"
#include "nodes/btf/acquire.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/sites.h"
#include "nodes/synthesis/baselines.h"

using namespace mg;

namespace {

const double kPi = 3.14159265358979323846;

Image bumps(int w, int h, double phase) {
    Image img = Image::single(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.at(x, y) = float(std::sin(2 * kPi * (2.0 * x / w) + phase) *
                                 std::cos(2 * kPi * (3.0 * y / h)));
    return img;
}

// A small crack heightfield (values in texels, cracks ≈ −2 deep).
Image cracks(int size, uint64_t seed, int count) {
    PolylineSiteParams sp;
    sp.count = count;
    sp.length = 0.08f;
    const SiteSet sites = generatePolylineSites(sp, nullptr, seed);
    CrackParams cp;
    cp.resolution = size;
    cp.crackWidth = 0.25f;
    return computeVoronoiCracks(sites, cp).height;
}

std::shared_ptr<const BtfData> acquire(const Image& height, float depth) {
    AcquireParams p;
    p.depth = depth;
    p.brdf.roughness = 0.4f;
    return std::make_shared<const BtfData>(
        acquireBtf(height, nullptr, p, smallSampling(), smallSampling()));
}

double mean(const Image& img) {
    double s = 0;
    for (float v : img.pixels()) s += v;
    return s / double(img.pixelCount());
}

void checkCoords(const SynthesizedBaseline& b, int w, int h, int sw, int sh) {
    const CoordMap& c = b.btf->coords();
    QCOMPARE(c.width(), w);
    QCOMPARE(c.height(), h);
    QCOMPARE(c.sourceWidth(), sw);
    QCOMPARE(c.sourceHeight(), sh);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float u = c.u(x, y), v = c.v(x, y);
            QVERIFY(u >= 0 && u < sw && v >= 0 && v < sh);
            QCOMPARE(u, std::floor(u));
            QCOMPARE(v, std::floor(v));
            // The view reads the source texel the map names.
            QCOMPARE(b.btf->value(x, y, 3, 5), b.btf->source().value(int(u), int(v), 3, 5));
        }
}

}  // namespace

class TestBaselines : public QObject {
    Q_OBJECT

    QTemporaryDir cacheDir_;

private slots:
    void initTestCase() {
        QVERIFY(cacheDir_.isValid());
        qputenv("XDG_CACHE_HOME", cacheDir_.path().toUtf8());
        setThreadCount(2);
    }

    void averageAbrdfIsTheSpatialMean() {
        const auto btf = acquire(bumps(16, 12, 0.3), 2.0f);
        const AverageAbrdf avg = averageAbrdf(*btf);
        QCOMPARE(avg.values.size(), size_t(13 * 13 * 3));
        for (int v : {0, 4, 12})
            for (int l : {0, 7, 11}) {
                glm::dvec3 s(0.0);
                for (int y = 0; y < 12; ++y)
                    for (int x = 0; x < 16; ++x) s += glm::dvec3(btf->value(x, y, l, v));
                s /= 192.0;
                const glm::vec3 a = avg.value(l, v);
                for (int c = 0; c < 3; ++c) QVERIFY(std::abs(a[c] - s[c]) < 1e-6);
            }
        // The same for any thread count.
        setThreadCount(1);
        const AverageAbrdf one = averageAbrdf(*btf);
        setThreadCount(2);
        QVERIFY(one.values == avg.values);
    }

    void flatTargetGivesTheAverageEverywhere() {
        const auto source = acquire(bumps(16, 16, 0.0), 3.0f);
        const Image flat = Image::single(12, 10, "height", 0.25f);
        const auto nm = normalMappedBtf(*source, flat, 5.0f);
        QCOMPARE(nm->width(), 12);
        QCOMPARE(nm->height(), 10);
        QVERIFY(nm->lights() == source->lights());
        const AverageAbrdf avg = averageAbrdf(*source);
        for (int y = 0; y < 10; ++y)
            for (int x = 0; x < 12; ++x)
                for (int v = 0; v < 13; ++v)
                    for (int l = 0; l < 13; ++l) QCOMPARE(nm->value(x, y, l, v), avg.value(l, v));
        // The average is not trivial: it varies with the light.
        QVERIFY(avg.value(0, 0).x > 1.5f * avg.value(12, 0).x);
    }

    void tiltedFrameIsTheMinimalRotation() {
        const TiltedFrame up(glm::vec3(0, 0, 1));
        QCOMPARE(up.t, glm::vec3(1, 0, 0));
        QCOMPARE(up.b, glm::vec3(0, 1, 0));
        for (const glm::vec3 n0 : {glm::vec3(0.3f, -0.2f, 0.9f), glm::vec3(-0.7f, 0.1f, 0.4f),
                                   glm::vec3(0.0f, 0.6f, 0.5f)}) {
            const glm::vec3 n = glm::normalize(n0);
            const TiltedFrame f(n);
            QVERIFY(std::abs(glm::length(f.t) - 1) < 1e-5f);
            QVERIFY(std::abs(glm::length(f.b) - 1) < 1e-5f);
            QVERIFY(std::abs(glm::dot(f.t, f.b)) < 1e-5f);
            QVERIFY(glm::length(glm::cross(f.t, f.b) - n) < 1e-5f);  // right-handed
            QVERIFY(glm::length(f.toLocal(n) - glm::vec3(0, 0, 1)) < 1e-5f);
            // The rotation axis z × n is left alone.
            const glm::vec3 axis = glm::normalize(glm::cross(glm::vec3(0, 0, 1), n));
            QVERIFY(glm::length(f.toLocal(axis) - axis) < 1e-5f);
        }
    }

    void tiltedTexelReadsTheAverageInItsFrame() {
        const auto source = acquire(bumps(16, 16, 1.0), 3.0f);
        const auto avg = std::make_shared<const AverageAbrdf>(averageAbrdf(*source));
        // One texel tilted 30° towards +x, the others flat.
        Image normals(4, 4, {"normal.x", "normal.y", "normal.z"});
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) normals.at(x, y, 2) = 1.0f;
        const glm::vec3 n = directionFromDegrees(30, 0);
        normals.at(1, 2, 0) = n.x, normals.at(1, 2, 1) = n.y, normals.at(1, 2, 2) = n.z;
        const NormalMappedBtf nm(avg, normals);
        // Light and view along the tilted normal: frontal light and view of the average.
        const glm::vec3 got = nm.evaluate(1, 2, n, n);
        const glm::vec3 want = avg->value(0, 0);
        for (int c = 0; c < 3; ++c) QVERIFY(std::abs(got[c] - want[c]) < 1e-4f * want[c] + 1e-7f);
        // Sampled light (30°, 0°) = n and view frontal: the view is 30° off the facet normal,
        // towards −x in the facet frame: the average at light 0 and view (30°, 180°).
        const AngularSampling& s = nm.views();
        const int l = nearestDirection(nm.lights(), n);
        const int v0 = nearestDirection(s, glm::vec3(0, 0, 1));
        const int v180 = nearestDirection(s, directionFromDegrees(30, 180));
        const glm::vec3 tilted = nm.value(1, 2, l, v0), expect = avg->value(0, v180);
        for (int c = 0; c < 3; ++c)
            QVERIFY(std::abs(tilted[c] - expect[c]) < 1e-4f * expect[c] + 1e-7f);
        // A light below the tilted horizon: black; the flat neighbour is still lit.
        const glm::vec3 back = directionFromDegrees(75, 180);
        QCOMPARE(nm.evaluate(1, 2, back, n), glm::vec3(0.0f));
        QVERIFY(nm.evaluate(0, 0, back, glm::vec3(0, 0, 1)).x > 0.0f);
    }

    void normalsFollowTheAcquisitionConvention() {
        Image ramp = Image::single(8, 8);
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) ramp.at(x, y) = float(std::sin(2 * kPi * x / 8));
        const Image n = heightfieldNormals(ramp, 2.0f);
        // x = 0: slope dh/dx = 2 · (sin(2π/8) − sin(−2π/8)) / 2 = 2 sin(π/4).
        const float s = 2.0f * std::sin(float(kPi) / 4);
        const float len = std::sqrt(s * s + 1);
        QVERIFY(std::abs(n.at(0, 3, 0) + s / len) < 1e-5f);
        QVERIFY(std::abs(n.at(0, 3, 1)) < 1e-6f);
        QVERIFY(std::abs(n.at(0, 3, 2) - 1 / len) < 1e-5f);
        QVERIFY_THROWS_EXCEPTION(Error, heightfieldNormals(Image(), 1.0f));
    }

    void synthesisBaselinesIndexValidSourceTexels() {
        const Image sh = cracks(48, 3, 14), th = cracks(40, 9, 20);
        const auto source = acquire(sh, 1.0f);
        ConstraintSynthesisOptions o;
        o.features = {8, 1.0f};
        const SynthesizedBaseline height = heightOnlySynthesis(source, sh, th, o);
        checkCoords(height, 40, 40, 48, 48);
        // Height only: the appearance space is built from one channel.
        QCOMPARE(height.synthesis.source->appearance.channels, 1);
        const SynthesizedBaseline free = unconstrainedSynthesis(source, sh, th, o);
        checkCoords(free, 40, 40, 48, 48);
        QCOMPARE(free.synthesis.source->appearance.channels, kMesostructureChannels);
        const SynthesizedBaseline full = fullFeatureSynthesis(source, sh, th, o);
        checkCoords(full, 40, 40, 48, 48);
        QVERIFY_THROWS_EXCEPTION(Error, fullFeatureSynthesis(source, th, th, o));  // size
        QVERIFY_THROWS_EXCEPTION(Error, heightOnlySynthesis(nullptr, sh, th, o));
    }

    void unconstrainedHasAMuchLargerGuidanceError() {
        const Image sh = cracks(64, 5, 24), th = cracks(64, 17, 30);
        const auto source = acquire(sh, 1.0f);
        ConstraintSynthesisOptions o;
        o.features = {8, 1.0f};
        const SynthesizedBaseline full = fullFeatureSynthesis(source, sh, th, o);
        const SynthesizedBaseline free = unconstrainedSynthesis(source, sh, th, o);
        const double eFull = mean(full.synthesis.result.guidanceError);
        const double eFree = mean(free.synthesis.result.guidanceError);
        QVERIFY2(eFull < 0.5 * eFree,
                 qPrintable(QString("full %1, unconstrained %2").arg(eFull).arg(eFree)));
        // Both are measured in the same (full-feature) appearance space.
        QCOMPARE(full.synthesis.targetAppearance, free.synthesis.targetAppearance);
    }
};

QTEST_APPLESS_MAIN(TestBaselines)
#include "test_baselines.moc"

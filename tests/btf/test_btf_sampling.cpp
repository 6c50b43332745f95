// Angular samplings, the Delaunay triangulation of the projected hemisphere, barycentric
// weights, and BtfData / BtfInterpolator.
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <map>

#include "graph/error.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/btf/btf_data.h"

using namespace mg;

namespace {

double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }

// Area of the convex hull of the points (gift wrapping; fine for ≤ 200 points).
double hullArea(const std::vector<glm::dvec2>& p) {
    std::vector<glm::dvec2> pts = p;
    std::sort(pts.begin(), pts.end(), [](auto a, auto b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    std::vector<glm::dvec2> hull;
    for (int pass = 0; pass < 2; ++pass) {
        size_t start = hull.size();
        for (const auto& q : pts) {
            while (hull.size() >= start + 2 &&
                   cross2(hull[hull.size() - 1] - hull[hull.size() - 2], q - hull[hull.size() - 2]) <= 1e-12)
                hull.pop_back();
            hull.push_back(q);
        }
        hull.pop_back();
        std::reverse(pts.begin(), pts.end());
    }
    double a = 0;
    for (size_t i = 0; i < hull.size(); ++i) a += cross2(hull[i], hull[(i + 1) % hull.size()]);
    return 0.5 * a;
}

void checkDelaunay(const AngularSampling& s, int expectedTriangles) {
    HemisphereTriangulation tri(s);
    const auto& pts = tri.points();
    QCOMPARE(int(tri.triangles().size()), expectedTriangles);
    double area = 0;
    for (const auto& t : tri.triangles()) {
        glm::dvec2 a = pts[t[0]], b = pts[t[1]], c = pts[t[2]];
        double ar = 0.5 * cross2(b - a, c - a);
        QVERIFY(ar > 1e-6);  // counter-clockwise, non-degenerate
        area += ar;
        // Empty circumcircle: no other point strictly inside (brute force).
        double d = 2 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
        glm::dvec2 o((glm::dot(a, a) * (b.y - c.y) + glm::dot(b, b) * (c.y - a.y) + glm::dot(c, c) * (a.y - b.y)) / d,
                     (glm::dot(a, a) * (c.x - b.x) + glm::dot(b, b) * (a.x - c.x) + glm::dot(c, c) * (b.x - a.x)) / d);
        double r2 = glm::dot(a - o, a - o);
        for (size_t i = 0; i < pts.size(); ++i)
            QVERIFY2(glm::dot(pts[i] - o, pts[i] - o) >= r2 * (1 - 1e-7), "point inside a circumcircle");
    }
    // The triangles tile the convex hull exactly (no gaps, no overlaps).
    QVERIFY(std::abs(area - hullArea(pts)) < 1e-9);
}

}  // namespace

class TestBtfSampling : public QObject {
    Q_OBJECT
private slots:
    void bonnPresetHasRingsAndAzimuths() {
        AngularSampling s = bonn81Sampling();
        QCOMPARE(int(s.directions.size()), 81);
        std::map<int, int> ringCount;
        for (const auto& d : s.directions) {
            QVERIFY(std::abs(glm::length(d) - 1.0f) < 1e-6f);
            glm::dvec2 deg = directionToDegrees(d);
            ringCount[int(std::lround(deg.x))]++;
        }
        QCOMPARE(ringCount, (std::map<int, int>{{0, 1}, {15, 6}, {30, 12}, {45, 18}, {60, 20}, {75, 24}}));
        // Azimuths evenly spaced from 0: direction 1 is (15°, 0°), direction 7 is (30°, 0°),
        // direction 8 is (30°, 30°).
        QVERIFY(glm::length(s.directions[1] - directionFromDegrees(15, 0)) < 1e-7f);
        glm::dvec2 d8 = directionToDegrees(s.directions[8]);
        QVERIFY(std::abs(d8.x - 30) < 1e-4 && std::abs(d8.y - 30) < 1e-4);
        QCOMPARE(s.directions[0], glm::vec3(0, 0, 1));
        QCOMPARE(int(smallSampling().directions.size()), 13);
    }

    void delaunayTriangulationIsValid() {
        // n points, h on the hull: 2n - 2 - h triangles.
        checkDelaunay(bonn81Sampling(), 2 * 81 - 2 - 24);
        checkDelaunay(smallSampling(), 2 * 13 - 2 - 6);
    }

    void weightsAreExactAtSampledDirections() {
        for (const auto& s : {bonn81Sampling(), smallSampling()}) {
            HemisphereTriangulation tri(s);
            for (size_t i = 0; i < s.directions.size(); ++i) {
                DirectionWeights w = tri.weights(s.directions[i]);
                float wi = 0;
                for (int k = 0; k < 3; ++k)
                    if (w.index[k] == int(i)) wi += w.weight[k];
                QCOMPARE(wi, 1.0f);
            }
        }
    }

    void weightsReproduceLinearFunctions() {
        // Barycentric interpolation is exact for functions linear in the projected coordinates.
        AngularSampling s = bonn81Sampling();
        HemisphereTriangulation tri(s);
        auto f = [](glm::dvec2 p) { return 0.3 + 1.7 * p.x - 0.9 * p.y; };
        for (int i = 0; i < 400; ++i) {
            double theta = 74.0 * ((i * 37) % 400) / 400.0, phi = 360.0 * ((i * 91) % 400) / 400.0;
            glm::vec3 dir = directionFromDegrees(theta, phi);
            DirectionWeights w = tri.weights(dir);
            double sum = 0, value = 0;
            for (int k = 0; k < 3; ++k) {
                QVERIFY(w.weight[k] >= 0.0f);
                sum += w.weight[k];
                value += w.weight[k] * f(tri.points()[w.index[k]]);
            }
            QVERIFY(std::abs(sum - 1) < 1e-6);
            QVERIFY2(std::abs(value - f(projectToDisk(dir))) < 1e-5, "linear function not reproduced");
        }
    }

    void outsideTheHullAndBelowTheHorizonClamp() {
        HemisphereTriangulation tri(bonn81Sampling());
        // Beyond the 75° ring at φ = 0: the nearest hull point is the 75°, φ = 0 sample itself.
        DirectionWeights w = tri.weights(directionFromDegrees(85, 0));
        float atSample = 0;
        for (int k = 0; k < 3; ++k)
            if (glm::length(bonn81Sampling().directions[w.index[k]] - directionFromDegrees(75, 0)) < 1e-6f)
                atSample += w.weight[k];
        QCOMPARE(atSample, 1.0f);
        // Below the horizon behaves like the horizon direction with the same azimuth.
        DirectionWeights below = tri.weights(glm::normalize(glm::vec3(0.3f, 0.8f, -0.4f)));
        DirectionWeights horizon = tri.weights(glm::normalize(glm::vec3(0.3f, 0.8f, 0.0f)));
        QCOMPARE(below.index, horizon.index);
        for (int k = 0; k < 3; ++k) QVERIFY(std::abs(below.weight[k] - horizon.weight[k]) < 1e-6f);
    }

    void jsonSamplingFiles() {
        QTemporaryDir dir;
        std::string good = dir.filePath("s.json").toStdString();
        std::ofstream(good) << "[[0, 0], [45, 0], [45, 120], [45, 240]]";
        AngularSampling s = samplingFromJsonFile(good);
        QCOMPARE(int(s.directions.size()), 4);
        QVERIFY(glm::length(s.directions[2] - directionFromDegrees(45, 120)) < 1e-7f);
        std::string obj = dir.filePath("o.json").toStdString();
        std::ofstream(obj) << R"({"directions": [[0, 0], [30, 90], [30, 180]]})";
        QCOMPARE(int(samplingByName(obj).directions.size()), 3);

        auto expectError = [&](const std::string& text, const std::string& needle) {
            std::string bad = dir.filePath("bad.json").toStdString();
            std::ofstream(bad) << text;
            try {
                samplingFromJsonFile(bad);
                QFAIL("no error");
            } catch (const Error& e) {
                std::string m = e.what();
                QVERIFY2(m.find(bad) != std::string::npos, m.c_str());
                QVERIFY2(m.find(needle) != std::string::npos, m.c_str());
            }
        };
        expectError("[[0, 0], [95, 0]]", "entry 1");
        expectError("[[0, 0], [10]]", "entry 1");
        expectError("[[0, 0], [0, 90]]", "coincide");  // θ = 0 for any φ is the same direction
        expectError("{not json", "offset");
    }

    void btfDataStoresHalfRgbContiguously() {
        BtfData btf(3, 2, smallSampling(), bonn81Sampling());
        btf.set(2, 1, 5, 80, {0.25f, 0.5f, 1.5f});
        QCOMPARE(btf.value(2, 1, 5, 80), glm::vec3(0.25f, 0.5f, 1.5f));
        // Texel-major, then view, then light, then RGB.
        const half* texel = btf.abrdf(2, 1);
        QCOMPARE(float(texel[(80 * 13 + 5) * 3 + 2]), 1.5f);
        QCOMPARE(texel - btf.values().data(), ptrdiff_t((1 * 3 + 2) * 13 * 81 * 3));
        QCOMPARE(btf.memoryBytes() >= size_t(6 * 13 * 81 * 3 * 2), true);
    }

    void interpolatorIsExactAtSamplesAndBilinearBetween() {
        AngularSampling s = bonn81Sampling();
        BtfData btf(2, 2, s, s);
        HemisphereTriangulation tri(s);
        // A value linear in the projected light and view coordinates: interpolation reproduces
        // it everywhere inside the hull (up to half rounding of the stored samples).
        auto f = [&](glm::dvec2 pl, glm::dvec2 pv, int x) {
            return glm::vec3(1 + 0.25 * pl.x + 0.5 * pv.y + x, 2 - 0.5 * pl.y, 3 + 0.25 * pv.x);
        };
        for (int x = 0; x < 2; ++x)
            for (int l = 0; l < 81; ++l)
                for (int v = 0; v < 81; ++v)
                    btf.set(x, 0, l, v, f(tri.points()[l], tri.points()[v], x));
        BtfInterpolator interp(btf);
        for (int l = 0; l < 81; l += 7)
            for (int v = 0; v < 81; v += 5)
                QCOMPARE(interp.sample(1, 0, s.directions[l], s.directions[v]), btf.value(1, 0, l, v));
        for (int i = 0; i < 50; ++i) {
            glm::vec3 wi = directionFromDegrees(70.0 * i / 50, 7.3 * i);
            glm::vec3 wo = directionFromDegrees(70.0 * ((i * 17) % 50) / 50, 360 - 11.1 * i);
            glm::vec3 got = interp.sample(3, 2, wi, wo);  // wraps to texel (1, 0)
            glm::vec3 want = f(projectToDisk(wi), projectToDisk(wo), 1);
            QVERIFY2(glm::length(got - want) < 5e-3f, "bilinear angular interpolation wrong");
        }
    }
};

QTEST_MAIN(TestBtfSampling)
#include "test_btf_sampling.moc"

// Sederberg–Greenwood shape distance: identity, reversal, stretch vs bend, the DP against all
// monotone paths on tiny inputs, closed polygons with a rotated start.
#include <QtTest>
#include <cmath>
#include <limits>
#include <random>

#include "graph/error.h"
#include "nodes/morph/shape_blend.h"

using namespace mg;

namespace {

std::vector<glm::vec2> zigzag(int count, float step, float amplitude) {
    std::vector<glm::vec2> v;
    for (int k = 0; k < count; ++k) v.push_back({step * float(k), (k % 2 ? amplitude : 0.0f)});
    return v;
}

// Every monotone path from (0,0) to (m,n) with steps (1,1), (1,0), (0,1).
void allPaths(int i, int j, int m, int n, std::vector<std::pair<int, int>>& path,
              std::vector<std::vector<std::pair<int, int>>>& out) {
    path.push_back({i, j});
    if (i == m && j == n) out.push_back(path);
    if (i < m && j < n) allPaths(i + 1, j + 1, m, n, path, out);
    if (i < m) allPaths(i + 1, j, m, n, path, out);
    if (j < n) allPaths(i, j + 1, m, n, path, out);
    path.pop_back();
}

}  // namespace

class TestShapeBlend : public QObject {
    Q_OBJECT
private slots:
    void workFormulas() {
        QCOMPARE(stretchWork(1.0, 1.0), 0.0);
        QCOMPARE(stretchWork(1.0, 3.0), 4.0 / 2.0);  // (3−1)² / (0.5·1 + 0.5·3)
        QCOMPARE(stretchWork(2.0, 0.0), 4.0);        // collapse: 4 / (0.5·2)
        QCOMPARE(stretchWork(0.0, 0.0), 0.0);
        QCOMPARE(bendWork(0.5, 0.5, 3.0), 0.0);
        QVERIFY(std::abs(bendWork(0.0, 0.5, 2.0) - 0.5) < 1e-12);  // 2 · 0.25
        // Angles wrap: +170° and −170° are 20° apart.
        const double deg = 3.14159265358979 / 180.0;
        QVERIFY(std::abs(bendWork(170 * deg, -170 * deg, 1.0) - std::pow(20 * deg, 2)) < 1e-9);
    }

    void identicalShapesCostNothing() {
        const auto p = zigzag(5, 0.01f, 0.004f);
        const ShapeCorrespondence c = openShapeCorrespondence(p, p);
        QCOMPARE(c.cost, 0.0);
        QVERIFY(!c.reversed);
        QCOMPARE(int(c.pairs.size()), 5);
        for (int k = 0; k < 5; ++k) QCOMPARE(c.pairs[k], std::make_pair(k, k));
        // Translation and rotation do not change the work.
        std::vector<glm::vec2> moved;
        for (auto v : p) moved.push_back({0.3f - v.y, 0.7f + v.x});
        QVERIFY(openShapeCorrespondence(p, moved).cost < 1e-9);
    }

    void reversedPolylineIsDetected() {
        auto p = zigzag(5, 0.01f, 0.004f);
        p[4].y += 0.006f;  // asymmetric, so the two orientations differ
        const std::vector<glm::vec2> q(p.rbegin(), p.rend());
        const ShapeCorrespondence c = openShapeCorrespondence(p, q);
        QVERIFY(c.reversed);
        QVERIFY(c.cost < 1e-9);
        for (int k = 0; k < 5; ++k) QCOMPARE(c.pairs[k], std::make_pair(k, 4 - k));
        QVERIFY(openShapeCorrespondenceOriented(p, q, false).cost > 1e-4);
    }

    void stretchingCostsLessThanBending() {
        const auto p = zigzag(5, 0.01f, 0.0f);  // straight
        std::vector<glm::vec2> stretched, bent;
        for (auto v : p) stretched.push_back(1.3f * v);
        bent = p;  // same lengths, but a 60° kink in the middle
        const float c = std::cos(1.047f), s = std::sin(1.047f);
        for (int k = 3; k < 5; ++k) {
            const glm::vec2 d = p[k] - p[2];
            bent[k] = p[2] + glm::vec2(c * d.x - s * d.y, s * d.x + c * d.y);
        }
        const double toStretched = openShapeCorrespondence(p, stretched).cost;
        const double toBent = openShapeCorrespondence(p, bent).cost;
        QVERIFY(toStretched > 0.0);
        QVERIFY2(toStretched < toBent, qPrintable(QString("%1 vs %2").arg(toStretched).arg(toBent)));
    }

    void dynamicProgrammeMatchesAllPaths() {
        std::mt19937 rng(99);
        std::uniform_real_distribution<float> uni(0.0f, 1.0f);
        for (int m = 1; m <= 5; ++m)
            for (int n = 1; n <= 5; ++n)
                for (int trial = 0; trial < 4; ++trial) {
                    std::vector<glm::vec2> p(m), q(n);
                    for (auto& v : p) v = {uni(rng), uni(rng)};
                    for (auto& v : q) v = {uni(rng), uni(rng)};
                    std::vector<std::vector<std::pair<int, int>>> paths;
                    std::vector<std::pair<int, int>> scratch;
                    allPaths(0, 0, m - 1, n - 1, scratch, paths);
                    double best = std::numeric_limits<double>::infinity();
                    for (const auto& path : paths) best = std::min(best, openPathCost(p, q, path));
                    const ShapeCorrespondence c = openShapeCorrespondenceOriented(p, q, false);
                    QVERIFY2(std::abs(c.cost - best) < 1e-9 * (1.0 + best),
                             qPrintable(QString("%1x%2: %3 vs %4").arg(m).arg(n).arg(c.cost).arg(best)));
                    // The returned path is valid and costs what it claims.
                    QVERIFY(std::abs(openPathCost(p, q, c.pairs) - c.cost) < 1e-9 * (1.0 + best));
                }
    }

    void closedPolygonFindsTheAnchor() {
        // A non-regular hexagon and the same one starting at vertex 2.
        const std::vector<glm::vec2> p{{0, 0}, {2, 0}, {3, 1}, {2, 2.5f}, {0, 2}, {-1, 1}};
        std::vector<glm::vec2> q;
        for (int k = 0; k < 6; ++k) q.push_back(p[(k + 2) % 6] + glm::vec2(5, 5));
        const ShapeCorrespondence c = closedShapeCorrespondence(p, q);
        QVERIFY(c.cost < 1e-9);
        QCOMPARE(c.anchor, 4);  // p[0] = q[4]
        QCOMPARE(int(c.pairs.size()), 6);
        for (int k = 0; k < 6; ++k) QCOMPARE(c.pairs[k], std::make_pair(k, (k + 4) % 6));
        // A different polygon costs more.
        std::vector<glm::vec2> r = q;
        r[1] += glm::vec2(0.8f, -0.5f);
        QVERIFY(closedShapeCorrespondence(p, r).cost > 0.01);
    }

    void pointSitesAndErrors() {
        const std::vector<glm::vec2> point{{0.5f, 0.5f}};
        QCOMPARE(openShapeCorrespondence(point, point).cost, 0.0);
        const auto line = zigzag(3, 0.01f, 0.0f);
        const ShapeCorrespondence c = openShapeCorrespondence(point, line);
        QVERIFY(std::abs(c.cost - 2.0 * stretchWork(0.01, 0.0)) < 1e-9);  // both segments shrink
        QVERIFY_THROWS_EXCEPTION(Error, openShapeCorrespondence({}, line));
    }
};

QTEST_APPLESS_MAIN(TestShapeBlend)
#include "test_shape_blend.moc"

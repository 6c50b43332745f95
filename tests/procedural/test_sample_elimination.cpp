// Weighted sample elimination against a brute-force elimination (all pairs, a linear search
// for the largest weight at every step) on small inputs (issue 3, item 2).
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <vector>

#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/procedural/sample_elimination.h"

using namespace mg;

namespace {

struct Candidates {
    std::vector<glm::vec2> points;
    std::vector<float> radii;
};

// `count` uniform points; radii r0·(1 + spread·u) with u uniform in [0, 1), capped at ¼ tile.
Candidates randomCandidates(int count, float r0, float spread, uint64_t seed) {
    Candidates c;
    uint64_t s = seed * 0x9E3779B97F4A7C15ull + 1;
    auto uniform = [&] {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return float(s >> 40) * 0x1.0p-24f;
    };
    for (int i = 0; i < count; ++i) {
        const float u = uniform(), v = uniform();
        c.points.push_back({u, v});
        c.radii.push_back(std::min(0.25f, r0 * (1.0f + spread * uniform())));
    }
    return c;
}

// The definition, written out directly: every pair tested (shortest toroidal difference), and
// at every step a linear search for the largest weight (ties: the larger index). The weights
// are the implementation's float arithmetic and each candidate's sum runs over its neighbours
// in the order the grid scan meets them (by cell row, then column, of the cells around the
// candidate, then index), so the kept sets must be identical: what is checked is which pairs
// are found and which candidate goes at each step.
std::vector<int> bruteForceElimination(const Candidates& c, int keep) {
    const int n = int(c.points.size());
    const float limit = weightLimitFactor(keep, n);
    const int grid = std::clamp(
        int(1.0f / (0.5f * std::sqrt(2.0f / (std::sqrt(3.0f) * float(keep))))), 1, 2048);
    auto cell = [&](float t) { return std::min(int(t * float(grid)), grid - 1); };
    auto delta = [](float a, float b) {
        const float d = a - b;
        return d > 0.5f ? d - 1.0f : (d < -0.5f ? d + 1.0f : d);
    };
    struct Pair {
        int j;
        float w;
        long order;
    };
    std::vector<std::vector<Pair>> pairs{size_t(n)};
    std::vector<float> weight(size_t(n), 0.0f);
    for (int i = 0; i < n; ++i) {
        const glm::vec2 p = c.points[size_t(i)];
        const float reach = 2.0f * c.radii[size_t(i)];
        const int xa = int(std::floor((p.x - reach) * float(grid)));
        const int ya = int(std::floor((p.y - reach) * float(grid)));
        const bool all = int(std::floor((p.x + reach) * float(grid))) - xa + 1 >= grid ||
                         int(std::floor((p.y + reach) * float(grid))) - ya + 1 >= grid;
        for (int j = 0; j < n; ++j) {
            if (i == j) continue;
            const glm::vec2 q = c.points[size_t(j)];
            const float r = std::min(c.radii[size_t(i)], c.radii[size_t(j)]);
            const float dx = delta(p.x, q.x), dy = delta(p.y, q.y);
            const float d2 = dx * dx + dy * dy;
            if (!(d2 < 4.0f * r * r)) continue;
            const float d = std::max(std::sqrt(d2), 2.0f * r * limit);
            const float t = 1.0f - d / (2.0f * r);
            const float t2 = t * t, t4 = t2 * t2;
            // Scan position: cell row and column counted from the window's first (unwrapped).
            const int row = all ? cell(q.y) : ((cell(q.y) - ya) % grid + grid) % grid;
            const int col = all ? cell(q.x) : ((cell(q.x) - xa) % grid + grid) % grid;
            pairs[size_t(i)].push_back({j, t4 * t4, (long(row) * grid + col) * n + j});
        }
        std::sort(pairs[size_t(i)].begin(), pairs[size_t(i)].end(),
                  [](const Pair& a, const Pair& b) { return a.order < b.order; });
        for (const Pair& pair : pairs[size_t(i)]) weight[size_t(i)] += pair.w;
    }
    std::vector<bool> alive(size_t(n), true);
    for (int remaining = n; remaining > keep; --remaining) {
        int victim = -1;
        for (int i = 0; i < n; ++i)
            if (alive[size_t(i)] && (victim < 0 || weight[size_t(i)] >= weight[size_t(victim)]))
                victim = i;
        alive[size_t(victim)] = false;
        for (const Pair& pair : pairs[size_t(victim)]) weight[size_t(pair.j)] -= pair.w;
    }
    std::vector<int> kept;
    for (int i = 0; i < n; ++i)
        if (alive[size_t(i)]) kept.push_back(i);
    return kept;
}

}  // namespace

class TestSampleElimination : public QObject {
    Q_OBJECT

private slots:
    void cleanup() { setThreadCount(2); }

    void matchesBruteForce() {
        // Uniform and varied radii, a few hundred candidates (several grid chunks and cells
        // across the tile border), and tiny counts whose search squares cover the whole grid
        // (the general toroidal path).
        struct Case {
            int candidates, keep;
            float spread;
        };
        for (const Case& k : {Case{300, 60, 0.0f}, Case{600, 120, 1.5f}, Case{1500, 300, 0.5f},
                              Case{10, 2, 0.0f}, Case{40, 8, 3.0f}}) {
            for (uint64_t seed : {1ull, 2ull, 3ull}) {
                const float r0 = 0.5f * std::sqrt(2.0f / (std::sqrt(3.0f) * float(k.keep)));
                const Candidates c = randomCandidates(k.candidates, r0, k.spread, seed);
                const std::vector<int> kept = eliminateSamples(c.points, c.radii, k.keep);
                QCOMPARE(int(kept.size()), k.keep);
                QVERIFY2(kept == bruteForceElimination(c, k.keep),
                         qPrintable(QString("%1 candidates, keep %2, spread %3, seed %4")
                                        .arg(k.candidates)
                                        .arg(k.keep)
                                        .arg(k.spread)
                                        .arg(seed)));
            }
        }
    }

    void findsPairsAtTheEdgeOfTheirRadius() {
        // 400 isolated pairs whose members are 0.99 · 2r apart, in every direction and across
        // the tile border: a pair's weight is tiny but not zero, so exactly one member of each
        // goes (the larger index: equal weights). A search that missed the far ends of its
        // disc would leave both members of some pairs and remove isolated points instead.
        constexpr int kSide = 20;
        const int pairsCount = kSide * kSide;
        const float r0 = 0.5f * std::sqrt(2.0f / (std::sqrt(3.0f) * float(pairsCount)));
        const float r = 0.3f * r0, spacing = 1.0f / kSide;
        Candidates c;
        uint64_t s = 7;
        auto uniform = [&] {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            return float(s >> 40) * 0x1.0p-24f;
        };
        for (int k = 0; k < pairsCount; ++k) {
            const glm::vec2 a{(float(k % kSide) + 0.5f) * spacing - 0.45f * spacing,
                              (float(k / kSide) + 0.5f) * spacing - 0.45f * spacing};
            const float angle = 6.2831853f * uniform();
            glm::vec2 b = a + 0.99f * 2.0f * r * glm::vec2(std::cos(angle), std::sin(angle));
            b -= glm::floor(b);
            c.points.push_back(a);
            c.points.push_back(b);
        }
        c.radii.assign(c.points.size(), r);
        std::vector<int> expected;
        for (int k = 0; k < pairsCount; ++k) expected.push_back(2 * k);
        QVERIFY(eliminateSamples(c.points, c.radii, pairsCount) == expected);
        QVERIFY(bruteForceElimination(c, pairsCount) == expected);
    }

    void removesTheCrowdedOnes() {
        // A tight pair inside a sparse set: one of the two goes first.
        Candidates c;
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) c.points.push_back({0.125f + 0.25f * i, 0.125f + 0.25f * j});
        c.points.push_back({0.126f, 0.126f});  // index 16, next to index 0
        c.radii.assign(c.points.size(), 0.1f);
        const std::vector<int> kept = eliminateSamples(c.points, c.radii, 16);
        QCOMPARE(int(kept.size()), 16);
        // Equal weights: the larger index (16) is removed, index 0 stays.
        QVERIFY(std::find(kept.begin(), kept.end(), 16) == kept.end());
        QCOMPARE(kept.front(), 0);
    }

    void independentOfThreadCount() {
        const Candidates c = randomCandidates(20000, 0.5f * 0.024f, 1.0f, 9);
        setThreadCount(1);
        const std::vector<int> one = eliminateSamples(c.points, c.radii, 4000);
        setThreadCount(2);
        const std::vector<int> two = eliminateSamples(c.points, c.radii, 4000);
        QCOMPARE(int(one.size()), 4000);
        QVERIFY(one == two);
        QVERIFY(std::is_sorted(one.begin(), one.end()));
    }

    void edgeCases() {
        const Candidates c = randomCandidates(20, 0.1f, 0.0f, 4);
        QVERIFY(eliminateSamples(c.points, c.radii, 0).empty());
        std::vector<int> all(20);
        for (int i = 0; i < 20; ++i) all[size_t(i)] = i;
        QVERIFY(eliminateSamples(c.points, c.radii, 20) == all);
        QVERIFY(eliminateSamples(c.points, c.radii, 25) == all);
        QVERIFY_THROWS_EXCEPTION(
            Error, eliminateSamples(c.points, std::span<const float>(c.radii).first(19), 5));
    }
};

QTEST_APPLESS_MAIN(TestSampleElimination)
#include "test_sample_elimination.moc"

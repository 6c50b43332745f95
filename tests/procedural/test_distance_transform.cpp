// The periodic distance transforms (nodes/procedural/distance_transform.h) against brute force,
// on dense inputs (every texel has a seed or point within a few texels: the short-range window)
// and sparse ones (distances beyond the window's reach: the parabola envelope), square and not,
// for both line axes. Distances must be exact; owners must be among the nearest.
#include <QtTest>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "graph/parallel.h"
#include "nodes/procedural/distance_transform.h"

using namespace mg;

namespace {

int torusDelta(int d, int n) {
    d = std::abs(d) % n;
    return std::min(d, n - d);
}

float torusDeltaF(float d, float n) {
    d = std::fmod(std::abs(d), n);
    return std::min(d, n - d);
}

std::vector<uint8_t> randomSeeds(int width, int height, double density, unsigned seed) {
    std::mt19937 rng(seed);
    std::bernoulli_distribution pick(density);
    std::vector<uint8_t> mask(size_t(width) * height);
    for (auto& m : mask) m = pick(rng);
    return mask;
}

// NaN where a texel owns no point, else the offset in [0, 1].
std::vector<float> randomOffsets(int width, int height, double density, unsigned seed) {
    std::mt19937 rng(seed);
    std::bernoulli_distribution pick(density);
    std::uniform_real_distribution<float> offset(0.0f, 1.0f);
    std::vector<float> offsets(size_t(width) * height, std::numeric_limits<float>::quiet_NaN());
    for (auto& o : offsets)
        if (pick(rng)) o = offset(rng);
    return offsets;
}

void checkNearestSeed(int width, int height, const std::vector<uint8_t>& seeds) {
    std::vector<int32_t> nearest;
    periodicNearestSeed(width, height, seeds.data(), nearest);
    QCOMPARE(nearest.size(), seeds.size());
    std::vector<int> list;
    for (int t = 0; t < width * height; ++t)
        if (seeds[size_t(t)]) list.push_back(t);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            int best = std::numeric_limits<int>::max();
            for (const int t : list) {
                const int dx = torusDelta(t % width - x, width);
                const int dy = torusDelta(t / width - y, height);
                best = std::min(best, dx * dx + dy * dy);
            }
            const int32_t s = nearest[size_t(y) * width + x];
            QVERIFY2(s >= 0 && seeds[size_t(s)], qPrintable(QString("texel %1,%2").arg(x).arg(y)));
            const int dx = torusDelta(s % width - x, width), dy = torusDelta(s / width - y, height);
            QVERIFY2(dx * dx + dy * dy == best,
                     qPrintable(QString("texel %1,%2: %3 vs %4").arg(x).arg(y)
                                    .arg(dx * dx + dy * dy).arg(best)));
        }
}

// Position of the point owned by texel t (texel units, on the torus).
void pointOf(int t, int width, LineAxis axis, const std::vector<float>& offsets, float& px,
             float& py) {
    px = float(t % width) + 0.5f;
    py = float(t / width) + 0.5f;
    (axis == LineAxis::Rows ? px : py) += offsets[size_t(t)];
}

void checkLinePoints(int width, int height, LineAxis axis, const std::vector<float>& offsets) {
    std::vector<float> d2;
    std::vector<int32_t> owner;
    // rowsDone sees every row once, already final: a snapshot taken then equals the result.
    std::vector<int> passes(size_t(height), 0);
    std::vector<float> seenD2(size_t(width) * height);
    std::vector<int32_t> seenOwner(seenD2.size());
    periodicNearestLinePoint(width, height, axis, offsets.data(), d2, owner, nullptr, nullptr,
                             [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            ++passes[size_t(y)];  // rows are disjoint between concurrent calls
            const size_t r = size_t(y) * width;
            std::copy_n(d2.data() + r, width, seenD2.data() + r);
            std::copy_n(owner.data() + r, width, seenOwner.data() + r);
        }
    });
    for (int y = 0; y < height; ++y)
        QVERIFY2(passes[size_t(y)] == 1, qPrintable(QString("row %1 passed %2 times")
                                                        .arg(y).arg(passes[size_t(y)])));
    QVERIFY(std::memcmp(seenD2.data(), d2.data(), d2.size() * sizeof(float)) == 0);
    QVERIFY(seenOwner == owner);
    std::vector<int> list;
    for (int t = 0; t < width * height; ++t)
        if (!std::isnan(offsets[size_t(t)])) list.push_back(t);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float cx = float(x) + 0.5f, cy = float(y) + 0.5f;
            float best = std::numeric_limits<float>::infinity();
            for (const int t : list) {
                float px, py;
                pointOf(t, width, axis, offsets, px, py);
                const float dx = torusDeltaF(px - cx, float(width));
                const float dy = torusDeltaF(py - cy, float(height));
                best = std::min(best, dx * dx + dy * dy);
            }
            const size_t i = size_t(y) * width + x;
            const QString where = QString("texel %1,%2").arg(x).arg(y);
            QVERIFY2(std::abs(d2[i] - best) <= 1e-3f * std::max(1.0f, best),
                     qPrintable(where + QString(": %1 vs %2").arg(d2[i]).arg(best)));
            QVERIFY2(owner[i] >= 0 && !std::isnan(offsets[size_t(owner[i])]), qPrintable(where));
            float px, py;
            pointOf(owner[i], width, axis, offsets, px, py);
            const float dx = torusDeltaF(px - cx, float(width));
            const float dy = torusDeltaF(py - cy, float(height));
            QVERIFY2(std::abs(dx * dx + dy * dy - best) <= 1e-3f * std::max(1.0f, best),
                     qPrintable(where + ": owner is not among the nearest"));
        }
}

}  // namespace

class TestDistanceTransform : public QObject {
    Q_OBJECT
private slots:
    void nearestSeedDense() {
        // Seeds a few texels apart: every row takes the short-range window.
        checkNearestSeed(96, 96, randomSeeds(96, 96, 0.05, 1));
        checkNearestSeed(120, 72, randomSeeds(120, 72, 0.2, 2));
    }
    void nearestSeedSparse() {
        // A handful of seeds: distances far beyond the window's reach, the envelope decides.
        checkNearestSeed(160, 130, randomSeeds(160, 130, 0.0003, 3));
        std::vector<uint8_t> one(size_t(130) * 140, 0);
        one[size_t(77) * 130 + 5] = 1;
        checkNearestSeed(130, 140, one);
    }
    void nearestSeedMixed() {
        // Dense on the left, empty columns on the right: rows fall back where the window fails.
        std::vector<uint8_t> seeds = randomSeeds(200, 64, 0.1, 4);
        for (int y = 0; y < 64; ++y)
            for (int x = 60; x < 200; ++x) seeds[size_t(y) * 200 + x] = 0;
        checkNearestSeed(200, 64, seeds);
    }
    void nearestSeedNoSeed() {
        std::vector<uint8_t> none(64 * 32, 0);
        std::vector<int32_t> nearest;
        periodicNearestSeed(64, 32, none.data(), nearest);
        QVERIFY(std::all_of(nearest.begin(), nearest.end(), [](int32_t s) { return s == -1; }));
    }
    void linePointsDense() {
        for (LineAxis axis : {LineAxis::Rows, LineAxis::Columns}) {
            checkLinePoints(96, 96, axis, randomOffsets(96, 96, 0.1, 5));
            checkLinePoints(136, 70, axis, randomOffsets(136, 70, 0.3, 6));
        }
    }
    void linePointsSparse() {
        for (LineAxis axis : {LineAxis::Rows, LineAxis::Columns}) {
            checkLinePoints(150, 120, axis, randomOffsets(150, 120, 0.0004, 7));
            checkLinePoints(64, 200, axis, randomOffsets(64, 200, 0.002, 8));
        }
    }
    void sameForAnyThreadCount() {
        const std::vector<float> offsets = randomOffsets(256, 192, 0.05, 9);
        const std::vector<uint8_t> seeds = randomSeeds(256, 192, 0.02, 10);
        std::vector<float> d2[2];
        std::vector<int32_t> owner[2], nearest[2];
        const int before = threadCount();
        for (int run = 0; run < 2; ++run) {
            setThreadCount(run == 0 ? 1 : 3);
            periodicNearestLinePoint(256, 192, LineAxis::Columns, offsets.data(), d2[run],
                                     owner[run]);
            periodicNearestSeed(256, 192, seeds.data(), nearest[run]);
        }
        setThreadCount(before);
        QVERIFY(d2[0] == d2[1]);
        QVERIFY(owner[0] == owner[1]);
        QVERIFY(nearest[0] == nearest[1]);
    }
};

QTEST_APPLESS_MAIN(TestDistanceTransform)
#include "test_distance_transform.moc"

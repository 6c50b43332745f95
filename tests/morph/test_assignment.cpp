// Rectangular assignment: exact optimum against brute force over all injective maps, for
// small random matrices of both shapes, with many ties, plus degenerate and bad inputs.
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "graph/error.h"
#include "nodes/morph/assignment.h"

using namespace mg;

namespace {

// Minimum over all injective maps of the smaller side into the larger one.
double bruteForce(const std::vector<double>& cost, int rows, int cols) {
    const bool wide = rows <= cols;
    const int small = wide ? rows : cols, large = wide ? cols : rows;
    auto at = [&](int s, int l) { return wide ? cost[size_t(s) * cols + l] : cost[size_t(l) * cols + s]; };
    double best = std::numeric_limits<double>::infinity();
    std::vector<int> chosen(small);
    std::vector<char> used(large, 0);
    auto recurse = [&](auto&& self, int s, double sum) -> void {
        if (s == small) {
            best = std::min(best, sum);
            return;
        }
        for (int l = 0; l < large; ++l) {
            if (used[l]) continue;
            used[l] = 1;
            self(self, s + 1, sum + at(s, l));
            used[l] = 0;
        }
    };
    recurse(recurse, 0, 0.0);
    return small == 0 ? 0.0 : best;
}

// The matching is a valid injective map covering the smaller side, and its cost adds up.
void checkValid(const Assignment& a, const std::vector<double>& cost, int rows, int cols) {
    QCOMPARE(int(a.columnOfRow.size()), rows);
    std::vector<char> used(cols, 0);
    int assigned = 0;
    double sum = 0.0;
    for (int r = 0; r < rows; ++r) {
        const int c = a.columnOfRow[r];
        if (c < 0) continue;
        QVERIFY(c < cols);
        QVERIFY(!used[c]);
        used[c] = 1;
        ++assigned;
        sum += cost[size_t(r) * cols + c];
    }
    QCOMPARE(assigned, std::min(rows, cols));
    QVERIFY(std::abs(sum - a.cost) <= 1e-9 * (1.0 + std::abs(sum)));
}

}  // namespace

class TestAssignment : public QObject {
    Q_OBJECT
private slots:
    void matchesBruteForceOnRandomMatrices() {
        std::mt19937 rng(12345);
        std::uniform_real_distribution<double> uni(-5.0, 10.0);
        int checked = 0;
        for (int rows = 1; rows <= 7; ++rows)
            for (int cols = 1; cols <= 8; ++cols)
                for (int seed = 0; seed < 12; ++seed) {
                    std::vector<double> cost(size_t(rows) * cols);
                    for (double& c : cost) c = uni(rng);
                    const Assignment a = solveAssignment(cost, rows, cols);
                    checkValid(a, cost, rows, cols);
                    const double expected = bruteForce(cost, rows, cols);
                    QVERIFY2(std::abs(a.cost - expected) < 1e-9,
                             qPrintable(QString("%1x%2 seed %3: %4 vs %5")
                                            .arg(rows).arg(cols).arg(seed).arg(a.cost).arg(expected)));
                    ++checked;
                }
        QCOMPARE(checked, 7 * 8 * 12);
    }

    void tiesAreOptimalAndDeterministic() {
        std::mt19937 rng(7);
        std::uniform_int_distribution<int> small(0, 2);  // few values: many equal-cost optima
        for (int trial = 0; trial < 300; ++trial) {
            const int rows = 1 + trial % 7, cols = 1 + (trial / 7) % 8;
            std::vector<double> cost(size_t(rows) * cols);
            for (double& c : cost) c = small(rng);
            const Assignment a = solveAssignment(cost, rows, cols);
            checkValid(a, cost, rows, cols);
            QCOMPARE(a.cost, bruteForce(cost, rows, cols));
            QCOMPARE(solveAssignment(cost, rows, cols).columnOfRow, a.columnOfRow);
        }
        // All equal: any perfect matching, cost rows·value.
        const std::vector<double> flat(6 * 6, 2.5);
        QCOMPARE(solveAssignment(flat, 6, 6).cost, 15.0);
    }

    void handComputedCases() {
        // Classic 3×3: optimum 5 (rows → 1, 0, 2).
        const std::vector<double> cost{4, 1, 3, 2, 0, 5, 3, 2, 2};
        const Assignment a = solveAssignment(cost, 3, 3);
        QCOMPARE(a.cost, 5.0);
        QCOMPARE(a.columnOfRow, (std::vector<int>{1, 0, 2}));
        // Tall 3×2: the row with no column is the one whose best use loses most.
        const std::vector<double> tall{1, 10, 10, 1, 2, 2};
        const Assignment b = solveAssignment(tall, 3, 2);
        QCOMPARE(b.cost, 2.0);
        QCOMPARE(b.columnOfRow, (std::vector<int>{0, 1, -1}));
    }

    void degenerateAndBadInput() {
        QCOMPARE(solveAssignment({}, 0, 5).cost, 0.0);
        QCOMPARE(solveAssignment({}, 3, 0).columnOfRow, (std::vector<int>{-1, -1, -1}));
        QVERIFY_THROWS_EXCEPTION(Error, solveAssignment({1.0, 2.0}, 2, 2));
        const double inf = std::numeric_limits<double>::infinity();
        QVERIFY_THROWS_EXCEPTION(Error, solveAssignment({1.0, inf}, 1, 2));
        QVERIFY_THROWS_EXCEPTION(Error, solveAssignment({1.0, std::nan("")}, 1, 2));
    }
};

QTEST_APPLESS_MAIN(TestAssignment)
#include "test_assignment.moc"

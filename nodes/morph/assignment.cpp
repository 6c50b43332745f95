#include "assignment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "graph/error.h"

namespace mg {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Rows ≤ columns. Crouse 2016, Algorithm 1 with the shortest path of step 2 as his Algorithm 2;
// `remaining` lists the columns not yet in the search tree (scanned in reverse index order, as
// SciPy does, so that ties go the same way).
void solveWide(const double* cost, int rows, int cols, std::vector<int>& columnOfRow) {
    std::vector<double> u(rows, 0.0), v(cols, 0.0), shortest(cols);
    std::vector<int> path(cols, -1), rowOfColumn(cols, -1), remaining(cols);
    std::vector<char> rowInTree(rows), columnInTree(cols);
    columnOfRow.assign(rows, -1);

    // Square problems: column reduction (Jonker & Volgenant's initialisation). v_j = min_i c_ij
    // is dual feasible and each column's cheapest row, if still free, is matched at reduced
    // cost 0, so the augmentations below only run for the rows left over. (Rectangular ones
    // need v ≤ 0 for unmatched columns, so they start from v = 0.)
    if (rows == cols) {
        for (int j = cols - 1; j >= 0; --j) {
            int best = 0;
            for (int i = 1; i < rows; ++i)
                if (cost[size_t(i) * cols + j] < cost[size_t(best) * cols + j]) best = i;
            v[j] = cost[size_t(best) * cols + j];
            if (columnOfRow[best] < 0) {
                columnOfRow[best] = j;
                rowOfColumn[j] = best;
            }
        }
    }

    for (int currentRow = 0; currentRow < rows; ++currentRow) {
        if (columnOfRow[currentRow] >= 0) continue;
        // Shortest augmenting path from currentRow to a free column (reduced costs ≥ 0).
        double minValue = 0.0;
        int remainingCount = cols;
        for (int k = 0; k < cols; ++k) remaining[k] = cols - k - 1;
        std::fill(rowInTree.begin(), rowInTree.end(), 0);
        std::fill(columnInTree.begin(), columnInTree.end(), 0);
        std::fill(shortest.begin(), shortest.end(), kInf);
        int sink = -1;
        int i = currentRow;
        while (sink < 0) {
            rowInTree[i] = 1;
            const double* costRow = cost + size_t(i) * cols;
            const double base = minValue - u[i];
            int best = -1;
            double lowest = kInf;
            for (int k = 0; k < remainingCount; ++k) {
                const int j = remaining[k];
                const double reduced = base + costRow[j] - v[j];
                if (reduced < shortest[j]) {
                    path[j] = i;
                    shortest[j] = reduced;
                }
                // Prefer a free column among equals: the path ends sooner.
                if (shortest[j] < lowest || (shortest[j] == lowest && rowOfColumn[j] < 0)) {
                    lowest = shortest[j];
                    best = k;
                }
            }
            minValue = lowest;
            if (!(minValue < kInf)) throw Error("assignment: no feasible matching");
            const int j = remaining[best];
            columnInTree[j] = 1;
            remaining[best] = remaining[--remainingCount];
            if (rowOfColumn[j] < 0) sink = j;
            else i = rowOfColumn[j];
        }

        // Dual update keeps reduced costs ≥ 0 and zero along the matching.
        u[currentRow] += minValue;
        for (int r = 0; r < rows; ++r)
            if (rowInTree[r] && r != currentRow) u[r] += minValue - shortest[columnOfRow[r]];
        for (int c = 0; c < cols; ++c)
            if (columnInTree[c]) v[c] -= minValue - shortest[c];

        // Augment along the path back to currentRow.
        for (int j = sink;;) {
            const int r = path[j];
            rowOfColumn[j] = r;
            std::swap(columnOfRow[r], j);
            if (r == currentRow) break;
        }
    }
}

}  // namespace

Assignment solveAssignment(const std::vector<double>& cost, int rows, int cols) {
    if (rows < 0 || cols < 0 || cost.size() != size_t(rows) * size_t(cols))
        throw Error("assignment: cost matrix size " + std::to_string(cost.size()) +
                    " does not match " + std::to_string(rows) + "×" + std::to_string(cols));
    for (double c : cost)
        if (!std::isfinite(c)) throw Error("assignment: the cost matrix has a non-finite entry");
    Assignment result;
    result.columnOfRow.assign(rows, -1);
    if (rows == 0 || cols == 0) return result;
    if (rows <= cols) {
        solveWide(cost.data(), rows, cols, result.columnOfRow);
    } else {
        std::vector<double> transposed(cost.size());
        for (int r = 0; r < rows; ++r)
            for (int c = 0; c < cols; ++c)
                transposed[size_t(c) * rows + r] = cost[size_t(r) * cols + c];
        std::vector<int> rowOfColumn;
        solveWide(transposed.data(), cols, rows, rowOfColumn);
        for (int c = 0; c < cols; ++c) result.columnOfRow[rowOfColumn[c]] = c;
    }
    for (int r = 0; r < rows; ++r)
        if (result.columnOfRow[r] >= 0) result.cost += cost[size_t(r) * cols + result.columnOfRow[r]];
    return result;
}

}  // namespace mg

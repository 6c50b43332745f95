#pragma once
// Rectangular linear assignment: the exact minimum-cost matching of the rows of an M×N cost
// matrix to distinct columns (every row when M ≤ N, every column when M > N). Shortest
// augmenting paths with dual potentials (Jonker & Volgenant 1987, the rectangular variant of
// Crouse 2016, "On implementing 2D rectangular assignment algorithms", as in SciPy's
// linear_sum_assignment): one Dijkstra-like search per row, O(M²N) worst case.
#include <vector>

namespace mg {

struct Assignment {
    std::vector<int> columnOfRow;  // per row: its column, or −1 for a row left over (M > N)
    double cost = 0.0;             // sum of the chosen entries
};

// `cost` is row-major rows×cols; every entry must be finite (mg::Error otherwise). M > N is
// solved on the transpose. Ties are broken deterministically (same input → same matching).
Assignment solveAssignment(const std::vector<double>& cost, int rows, int cols);

}  // namespace mg

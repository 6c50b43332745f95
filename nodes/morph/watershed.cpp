#include "watershed.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "graph/error.h"

namespace mg {
namespace {

int32_t findRoot(std::vector<int32_t>& parent, int32_t p) {
    int32_t root = p;
    while (parent[root] != root) root = parent[root];
    while (parent[p] != root) {  // path compression
        const int32_t next = parent[p];
        parent[p] = root;
        p = next;
    }
    return root;
}

}  // namespace

WatershedLabels watershedTorus(int width, int height, const float* relief, float minDynamic,
                               const CancelToken* cancel) {
    if (width <= 0 || height <= 0) throw Error("watershed: empty image");
    const int32_t count = width * height;
    std::vector<float> level(relief, relief + count);
    for (float& v : level)
        if (std::isnan(v)) v = std::numeric_limits<float>::infinity();
    std::vector<int32_t> order(count);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
        return level[a] < level[b] || (level[a] == level[b] && a < b);
    });

    std::vector<int32_t> parent(count, -1);  // −1: not flooded yet
    std::vector<float> basinMinimum(count);  // valid at roots
    for (int32_t k = 0; k < count; ++k) {
        if ((k & 0xFFFF) == 0 && cancel) cancel->checkCancelled();
        const int32_t p = order[k];
        const int x = p % width, y = p / width;
        const int32_t neighbours[4] = {
            y * width + (x + 1 == width ? 0 : x + 1), y * width + (x == 0 ? width - 1 : x - 1),
            (y + 1 == height ? 0 : y + 1) * width + x, (y == 0 ? height - 1 : y - 1) * width + x};
        const float here = level[p];
        int32_t root = -1;
        // Join the deepest neighbouring basin first (a fresh texel always joins one)...
        for (int32_t q : neighbours) {
            if (parent[q] < 0) continue;
            const int32_t r = findRoot(parent, q);
            if (root < 0 || basinMinimum[r] < basinMinimum[root] ||
                (basinMinimum[r] == basinMinimum[root] && r < root))
                root = r;
        }
        if (root < 0) {  // a new regional minimum
            parent[p] = p;
            basinMinimum[p] = here;
            continue;
        }
        parent[p] = root;
        // ...then merge the other basins met here unless both are deep enough to be kept.
        for (int32_t q : neighbours) {
            if (parent[q] < 0) continue;
            const int32_t r = findRoot(parent, q);
            const int32_t current = findRoot(parent, p);
            if (r == current) continue;
            const float shallow = here - std::max(basinMinimum[r], basinMinimum[current]);
            if (shallow <= minDynamic) {  // also joins the parts of one plateau
                const bool keepCurrent = basinMinimum[current] < basinMinimum[r] ||
                                         (basinMinimum[current] == basinMinimum[r] && current < r);
                if (keepCurrent) parent[r] = current;
                else parent[current] = r;
            }
        }
    }

    WatershedLabels result;
    result.label.assign(count, 0);
    std::vector<int32_t> labelOfRoot(count, 0);
    for (int32_t p = 0; p < count; ++p) {
        const int32_t r = findRoot(parent, p);
        if (labelOfRoot[r] == 0) labelOfRoot[r] = ++result.count;
        result.label[p] = labelOfRoot[r];
    }
    return result;
}

std::vector<uint8_t> watershedLines(int width, int height, const std::vector<int32_t>& label) {
    std::vector<uint8_t> line(size_t(width) * height, 0);
    for (int y = 0; y < height; ++y) {
        const int yd = y + 1 == height ? 0 : y + 1;
        for (int x = 0; x < width; ++x) {
            const int xr = x + 1 == width ? 0 : x + 1;
            const int32_t here = label[size_t(y) * width + x];
            line[size_t(y) * width + x] =
                here != label[size_t(y) * width + xr] || here != label[size_t(yd) * width + x];
        }
    }
    return line;
}

}  // namespace mg

#include "nodes/synthesis/k_coherence.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

namespace {

constexpr int kLeafSize = 12;

// A kd-tree over point indices, split at the median of the widest dimension. Built
// deterministically (ties broken by index).
struct KdTree {
    struct Node {
        int begin, end;       // range in `order` (leaves)
        int left = -1, right = -1;
        int splitDim = -1;
        float splitValue = 0;
    };
    const float* points;
    int dims;
    std::vector<int32_t> order;
    std::vector<Node> nodes;

    KdTree(const float* p, int d, std::vector<int32_t> members)
        : points(p), dims(d), order(std::move(members)) {
        nodes.reserve(2 * order.size() / kLeafSize + 2);
        build(0, int(order.size()));
    }

    int build(int begin, int end) {
        const int id = int(nodes.size());
        nodes.push_back({begin, end});
        if (end - begin <= kLeafSize) return id;
        int bestDim = 0;
        float bestSpread = -1;
        for (int d = 0; d < dims; ++d) {
            float lo = points[size_t(order[begin]) * dims + d], hi = lo;
            for (int i = begin + 1; i < end; ++i) {
                const float v = points[size_t(order[i]) * dims + d];
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
            if (hi - lo > bestSpread) {
                bestSpread = hi - lo;
                bestDim = d;
            }
        }
        if (bestSpread <= 0) return id;  // all points equal: keep as a leaf
        const int mid = (begin + end) / 2;
        auto less = [&](int32_t a, int32_t b) {
            const float va = points[size_t(a) * dims + bestDim];
            const float vb = points[size_t(b) * dims + bestDim];
            return va < vb || (va == vb && a < b);
        };
        std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, less);
        const float split = points[size_t(order[mid]) * dims + bestDim];
        nodes[id].splitDim = bestDim;
        nodes[id].splitValue = split;
        const int l = build(begin, mid);
        const int r = build(mid, end);
        nodes[id].left = l;
        nodes[id].right = r;
        return id;
    }
};

struct Best {
    float dist;
    int32_t index;
    bool operator<(const Best& o) const {
        return dist < o.dist || (dist == o.dist && index < o.index);
    }
};

// A sorted list of the m best (distance, index) pairs seen so far.
struct BestList {
    Best items[64];
    int count = 0, capacity = 0;
    float worst() const { return count < capacity ? INFINITY : items[count - 1].dist; }
    void offer(Best b) {
        if (count == capacity && !(b < items[count - 1])) return;
        int i = count < capacity ? count++ : count - 1;
        while (i > 0 && b < items[i - 1]) {
            items[i] = items[i - 1];
            --i;
        }
        items[i] = b;
    }
};

void search(const KdTree& tree, int nodeId, const float* query, int32_t self, int width,
            int height, int radius, BestList& best) {
    const KdTree::Node& node = tree.nodes[nodeId];
    if (node.splitDim < 0) {
        for (int i = node.begin; i < node.end; ++i) {
            const int32_t idx = tree.order[i];
            if (withinTorusRadius(idx, self, width, height, radius)) continue;
            best.offer({squaredDistance(query, tree.points + size_t(idx) * tree.dims, tree.dims),
                        idx});
        }
        return;
    }
    const float diff = query[node.splitDim] - node.splitValue;
    // Points equal to the split value can be on either side, so the near side is the one the
    // query's sign picks and the far side is pruned only when strictly farther than the worst.
    const int nearSide = diff < 0 ? node.left : node.right;
    const int farSide = diff < 0 ? node.right : node.left;
    search(tree, nearSide, query, self, width, height, radius, best);
    if (diff * diff <= best.worst())
        search(tree, farSide, query, self, width, height, radius, best);
}

}  // namespace

std::vector<int32_t> computeKCoherence(const float* vectors, int dims, int width, int height,
                                       int k, int exclusionRadius, int candidateStride,
                                       const CancelToken* cancel) {
    if (width <= 0 || height <= 0 || dims <= 0)
        throw Error("k-coherence: empty source");
    if (k < 1 || k > 64) throw Error("k-coherence: k must be in 1..64, got " + std::to_string(k));
    const int n = width * height;
    std::vector<int32_t> result(size_t(n) * k);
    if (k == 1) {
        for (int i = 0; i < n; ++i) result[i] = i;
        return result;
    }
    if (candidateStride < 1) throw Error("k-coherence: candidate stride must be ≥ 1");
    std::vector<int32_t> members;
    for (int y = 0; y < height; y += candidateStride)
        for (int x = 0; x < width; x += candidateStride) members.push_back(y * width + x);
    const KdTree tree(vectors, dims, std::move(members));
    parallelFor(
        0, n, 256,
        [&](int64_t b, int64_t e) {
            BestList best;
            for (int64_t i = b; i < e; ++i) {
                best.count = 0;
                best.capacity = k - 1;
                search(tree, 0, vectors + size_t(i) * dims, int32_t(i), width, height,
                       exclusionRadius, best);
                int32_t* out = result.data() + size_t(i) * k;
                out[0] = int32_t(i);
                for (int j = 1; j < k; ++j)
                    out[j] = j - 1 < best.count ? best.items[j - 1].index : int32_t(i);
            }
        },
        cancel);
    return result;
}

}  // namespace mg

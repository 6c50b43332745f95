#include "nodes/procedural/sample_elimination.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>

#include "graph/error.h"
#include "graph/image.h"
#include "graph/parallel.h"
#include "nodes/procedural/sites.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define MG_ELIMINATION_AVX2 1
#endif

namespace mg {

namespace {

// Shortest toroidal difference of coordinates in [0,1); symmetric: delta(a,b) == -delta(b,a).
float torusDelta(float a, float b) {
    const float d = a - b;
    return d > 0.5f ? d - 1.0f : (d < -0.5f ? d + 1.0f : d);
}

constexpr int kLanes = 8;  // the AVX2 scan's width

// Toroidal grid of square cells; the candidates are copied in cell order, so a row of cells is
// one contiguous range (cache friendly, no per-cell indirection).
struct CellGrid {
    int size = 1;
    float sizeF = 1.0f;
    std::vector<int> cellStart;  // candidates of cell c: [cellStart[c], cellStart[c + 1])
    std::vector<float> x, y, radius;
    std::vector<int> index;  // the candidate's index in the caller's order

    CellGrid(std::span<const glm::vec2> points, std::span<const float> radii, int cellsPerSide)
        : size(cellsPerSide), sizeF(float(cellsPerSide)) {
        const size_t n = points.size();
        cellStart.assign(size_t(size) * size + 1, 0);
        std::vector<int> cellOf(n);
        for (size_t i = 0; i < n; ++i) {
            cellOf[i] = coord(points[i].y) * size + coord(points[i].x);
            ++cellStart[size_t(cellOf[i]) + 1];
        }
        for (size_t c = 1; c < cellStart.size(); ++c) cellStart[c] += cellStart[c - 1];
        // kLanes zero entries after the last candidate: the lane scan may load past its range.
        x.assign(n + kLanes, 0.0f), y.assign(n + kLanes, 0.0f), radius.assign(n + kLanes, 0.0f);
        index.assign(n + kLanes, -1);
        std::vector<int> fill(cellStart.begin(), cellStart.end() - 1);
        for (size_t i = 0; i < n; ++i) {
            const int k = fill[size_t(cellOf[i])]++;
            x[size_t(k)] = points[i].x;
            y[size_t(k)] = points[i].y;
            radius[size_t(k)] = radii[i];
            index[size_t(k)] = int(i);
        }
    }
    int coord(float t) const { return std::min(int(t * sizeF), size - 1); }
};

struct Neighbour {
    int index;
    float weight;
};

// Every candidate's neighbours (j, w_ij) in the order the grid scan finds them (cell order),
// built per chunk of candidates in parallel and used in place: candidate i's list is
// chunks[i / kChunk][begin[i], begin[i] + count[i]).
struct NeighbourLists {
    static constexpr int kChunk = 512;
    std::vector<std::vector<Neighbour, DefaultInitAllocator<Neighbour>>> chunks;
    std::vector<int> begin, count;
    std::vector<float> weightSum;  // Σ_j w_ij over the list, in list order

    std::span<const Neighbour> of(int i) const {
        return {chunks[size_t(i / kChunk)].data() + begin[size_t(i)], size_t(count[size_t(i)])};
    }
};

// A run of grid candidates [begin, end) scanned with one tile offset.
struct ScanRange {
    int begin, end;
    float offX, offY;
};

constexpr float kSlack = 1e-6f;  // tile units: widens the scanned disc against rounding

// The ranges of grid candidates in the cells that reach into the disc of radius `reach` around
// p (row by row, within [p − reach, p + reach]²), wrapped. A range crossing the tile border
// carries the whole-tile shift (offX, offY) that brings its candidates next to p: (p − q) + off
// negates exactly when the pair swaps, so both members compute the same distance. Returns true
// when the square covers the whole grid along an axis: then every cell is listed once and
// distances need the general toroidal difference.
bool rangesAround(const CellGrid& grid, float px, float py, float reach,
                  std::vector<ScanRange>& ranges) {
    const int n = grid.size;
    const int xa = floorToInt((px - reach) * grid.sizeF);
    const int xb = floorToInt((px + reach) * grid.sizeF);
    const int ya = floorToInt((py - reach) * grid.sizeF);
    const int yb = floorToInt((py + reach) * grid.sizeF);
    const bool allX = xb - xa + 1 >= n, allY = yb - ya + 1 >= n;
    ranges.clear();
    for (int gy = allY ? 0 : ya; gy <= (allY ? n - 1 : yb); ++gy) {
        const int wy = wrapIndex(gy, n);
        const float offY = gy < 0 ? 1.0f : (gy >= n ? -1.0f : 0.0f);
        const int* rowStart = grid.cellStart.data() + size_t(wy) * size_t(n);
        auto add = [&](int x0, int x1, float offX) {  // columns [x0, x1]
            ranges.push_back({rowStart[x0], rowStart[x1 + 1], offX, offY});
        };
        if (allX || allY) {
            add(0, n - 1, 0.0f);
            continue;
        }
        // Only the cells of this row that reach into the disc of radius `reach` around p
        // (slightly widened so rounding never drops a candidate): 13 % fewer visits than the
        // square.
        const float below = float(gy) / grid.sizeF - py, above = py - float(gy + 1) / grid.sizeF;
        const float dy = std::max(0.0f, std::max(below, above) - kSlack);
        const float halfWidth = std::sqrt(std::max(0.0f, reach * reach - dy * dy)) + kSlack;
        const int x0 = std::max(xa, floorToInt((px - halfWidth) * grid.sizeF));
        const int x1 = std::min(xb, floorToInt((px + halfWidth) * grid.sizeF));
        if (x0 < 0) {
            add(x0 + n, n - 1, 1.0f);
            add(0, x1, 0.0f);
        } else if (x1 >= n) {
            add(x0, n - 1, 0.0f);
            add(0, x1 - n, -1.0f);
        } else {
            add(x0, x1, 0.0f);
        }
    }
    return allX || allY;
}

// Writes every grid candidate k of `range` to out{J,D2,R}[n] (its index, squared distance to
// p, pair radius min(r_i, r_k)) and advances n only for neighbours: d² < 4·r² and k ≠ self.
// No branch per candidate (about half of them are neighbours). Returns the count written;
// the outputs need room for the range's length (+ kLanes for the lane version).
template <bool kGeneral>
size_t collectNeighbours(const CellGrid& grid, const ScanRange& range, float px, float py,
                         float ri, int self, int* outJ, float* outD2, float* outR) {
    size_t n = 0;
    for (int k = range.begin; k < range.end; ++k) {
        const float r = std::min(ri, grid.radius[size_t(k)]);
        const float dx = kGeneral ? torusDelta(px, grid.x[size_t(k)])
                                  : (px - grid.x[size_t(k)]) + range.offX;
        const float dy = kGeneral ? torusDelta(py, grid.y[size_t(k)])
                                  : (py - grid.y[size_t(k)]) + range.offY;
        const float d2 = dx * dx + dy * dy;
        const int j = grid.index[size_t(k)];
        outJ[n] = j;
        outD2[n] = d2;
        outR[n] = r;
        n += size_t((d2 < 4.0f * r * r) & (j != self));
    }
    return n;
}

#ifdef MG_ELIMINATION_AVX2
// For each 8-bit lane mask, the lanes set, in order, as byte indices (the compaction's permute).
constexpr std::array<uint64_t, 256> kCompactLanes = [] {
    std::array<uint64_t, 256> table{};
    for (int mask = 0; mask < 256; ++mask) {
        int n = 0;
        for (int lane = 0; lane < 8; ++lane)
            if (mask >> lane & 1) table[size_t(mask)] |= uint64_t(lane) << (8 * n++);
    }
    return table;
}();

// collectNeighbours<false> eight candidates at a time, the neighbours packed to the front of
// each group by a permute: the same arithmetic in the same order, so the same bits.
__attribute__((target("avx2,popcnt"))) size_t collectNeighboursAvx2(
    const CellGrid& grid, const ScanRange& range, float px, float py, float ri, int self,
    int* outJ, float* outD2, float* outR) {
    const __m256 vpx = _mm256_set1_ps(px), vpy = _mm256_set1_ps(py);
    const __m256 offX = _mm256_set1_ps(range.offX), offY = _mm256_set1_ps(range.offY);
    const __m256 vri = _mm256_set1_ps(ri), four = _mm256_set1_ps(4.0f);
    const __m256i vself = _mm256_set1_epi32(self);
    const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    size_t n = 0;
    for (int k = range.begin; k < range.end; k += kLanes) {
        const __m256 x = _mm256_loadu_ps(grid.x.data() + k);
        const __m256 y = _mm256_loadu_ps(grid.y.data() + k);
        const __m256 r = _mm256_min_ps(_mm256_loadu_ps(grid.radius.data() + k), vri);
        const __m256i j =
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(grid.index.data() + k));
        const __m256 dx = _mm256_add_ps(_mm256_sub_ps(vpx, x), offX);
        const __m256 dy = _mm256_add_ps(_mm256_sub_ps(vpy, y), offY);
        const __m256 d2 = _mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy));
        const __m256 near = _mm256_cmp_ps(d2, _mm256_mul_ps(_mm256_mul_ps(four, r), r), _CMP_LT_OQ);
        const __m256i inRange = _mm256_cmpgt_epi32(_mm256_set1_epi32(range.end - k), lanes);
        const __m256i valid = _mm256_andnot_si256(_mm256_cmpeq_epi32(j, vself), inRange);
        const int mask = _mm256_movemask_ps(_mm256_and_ps(near, _mm256_castsi256_ps(valid)));
        const __m256i order = _mm256_cvtepu8_epi32(
            _mm_cvtsi64_si128(static_cast<long long>(kCompactLanes[size_t(mask)])));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(outJ + n),
                            _mm256_permutevar8x32_epi32(j, order));
        _mm256_storeu_ps(outD2 + n, _mm256_permutevar8x32_ps(d2, order));
        _mm256_storeu_ps(outR + n, _mm256_permutevar8x32_ps(r, order));
        n += size_t(__builtin_popcount(unsigned(mask)));
    }
    return n;
}
#endif

using CollectFunction = size_t (*)(const CellGrid&, const ScanRange&, float, float, float, int,
                                   int*, float*, float*);

// The scan of ranges that need no general toroidal difference (nearly all): the lane version
// where the processor has AVX2.
CollectFunction nearCollector() {
#ifdef MG_ELIMINATION_AVX2
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt"))
        return collectNeighboursAvx2;
#endif
    return collectNeighbours<false>;
}

NeighbourLists buildNeighbourLists(std::span<const glm::vec2> points,
                                   std::span<const float> radii, const CellGrid& grid,
                                   float limitFactor, const CancelToken* cancel) {
    const int candidates = int(points.size());
    NeighbourLists lists;
    const int chunks = (candidates + NeighbourLists::kChunk - 1) / NeighbourLists::kChunk;
    lists.chunks.resize(size_t(chunks));
    lists.begin.resize(size_t(candidates));
    lists.count.resize(size_t(candidates));
    lists.weightSum.resize(size_t(candidates));
    const CollectFunction collectNear = nearCollector();
    parallelFor(
        0, chunks, 1,
        [&](int64_t c0, int64_t c1) {
            // Per-thread scratch, grown but never shrunk: the scan writes every candidate it
            // visits (collectNeighbours), so it needs room for all of them.
            thread_local std::vector<ScanRange> ranges;
            thread_local std::vector<int> found;
            thread_local std::vector<float> foundD2, foundR;
            for (int64_t c = c0; c < c1; ++c) {
                // Built in a local vector and moved in when done: the vector objects of
                // neighbouring chunks share a cache line, and growing them in place from two
                // threads made every append a cache-line transfer (2.3× slower chunks).
                std::vector<Neighbour, DefaultInitAllocator<Neighbour>> list;
                list.reserve(size_t(NeighbourLists::kChunk) * 20);
                const int i0 = int(c) * NeighbourLists::kChunk;
                const int i1 = std::min(candidates, i0 + NeighbourLists::kChunk);
                for (int i = i0; i < i1; ++i) {
                    const float px = points[size_t(i)].x, py = points[size_t(i)].y;
                    const float ri = radii[size_t(i)];
                    const bool general = rangesAround(grid, px, py, 2.0f * ri, ranges);
                    size_t visited = 0;
                    for (const ScanRange& s : ranges) visited += size_t(s.end - s.begin);
                    if (found.size() < visited + kLanes) {
                        found.resize(visited + kLanes), foundD2.resize(visited + kLanes);
                        foundR.resize(visited + kLanes);
                    }
                    int* const foundJ = found.data();
                    float* const d2Of = foundD2.data();
                    float* const rOf = foundR.data();
                    size_t n = 0;
                    for (const ScanRange& range : ranges)
                        n += (general ? collectNeighbours<true> : collectNear)(
                            grid, range, px, py, ri, i, foundJ + n, d2Of + n, rOf + n);
                    // The weights in a loop of their own, where the square root and divide
                    // vectorise (-fno-math-errno; correctly rounded either way: same bits).
                    for (size_t q = 0; q < n; ++q) {
                        const float r = rOf[q];
                        const float d = std::max(std::sqrt(d2Of[q]), 2.0f * r * limitFactor);
                        const float t = 1.0f - d / (2.0f * r);
                        const float t2 = t * t, t4 = t2 * t2;
                        d2Of[q] = t4 * t4;  // t^8
                    }
                    const size_t start = list.size();
                    list.resize(start + n);
                    float sum = 0.0f;
                    for (size_t q = 0; q < n; ++q) {
                        list[start + q] = {foundJ[q], d2Of[q]};
                        sum += d2Of[q];
                    }
                    lists.begin[size_t(i)] = int(start);
                    lists.count[size_t(i)] = int(n);
                    lists.weightSum[size_t(i)] = sum;
                }
                lists.chunks[size_t(c)] = std::move(list);
            }
        },
        cancel);
    return lists;
}

// Indexed 4-ary max-heap of (weight, index) held as single 64-bit keys: the weight's bits
// made order-preserving above the index, so one unsigned compare orders two entries (ties:
// the larger index) and choosing the largest of four children needs no branch; four siblings
// share a cache line. Weights only decrease, so a changed entry only sifts down.
class EliminationHeap {
public:
    explicit EliminationHeap(std::span<const float> weights)
        : heap_(weights.size() + 1),
          slotOf_(weights.size()),
          weight_(weights.begin(), weights.end()),
          size_(int(weights.size())),
          removedSlot_(int(weights.size())) {
        for (int i = 0; i < size_; ++i) heap_[size_t(i)] = key(weight_[size_t(i)], i), slotOf_[size_t(i)] = i;
        for (int slot = (size_ - 2) / 4; slot >= 0; --slot) siftDown(slot);
    }

    int size() const { return size_; }
    bool contains(int index) const { return slotOf_[size_t(index)] != removedSlot_; }

    // Removes and returns the index with the largest weight.
    int pop() {
        const int top = indexOf(heap_[0]);
        slotOf_[size_t(top)] = removedSlot_;
        heap_[0] = heap_[size_t(--size_)];
        if (size_ > 0) siftDown(0);
        return top;
    }

    // Subtracts `amount` (≥ 0) from the weight of `index`. A removed index is updated in a
    // spare slot past the heap, where it sifts nowhere: no test whether it is contained
    // (40 % of the updates are not, in no predictable pattern).
    void decrease(int index, float amount) {
        const int slot = slotOf_[size_t(index)];
        const float weight = weight_[size_t(index)] - amount;
        weight_[size_t(index)] = weight;
        heap_[size_t(slot)] = key(weight, index);
        siftDown(slot);
    }

private:
    static uint64_t key(float weight, int index) {
        const uint32_t bits = std::bit_cast<uint32_t>(weight);
        // Negative: all bits flipped; positive: sign bit set (order-preserving as unsigned).
        const uint32_t ordered = bits ^ (uint32_t(int32_t(bits) >> 31) | 0x80000000u);
        return uint64_t(ordered) << 32 | uint32_t(index);
    }
    static int indexOf(uint64_t k) { return int(uint32_t(k)); }

    void siftDown(int slot) {
        const uint64_t item = heap_[size_t(slot)];
        for (;;) {
            const int first = 4 * slot + 1;
            if (first >= size_) break;
            int best = first;
            uint64_t bestKey = heap_[size_t(first)];
            if (first + 3 < size_) {
                for (int c = first + 1; c < first + 4; ++c) {
                    const uint64_t k = heap_[size_t(c)];
                    const bool larger = k > bestKey;
                    best = larger ? c : best;
                    bestKey = larger ? k : bestKey;
                }
            } else {
                for (int c = first + 1; c < size_; ++c)
                    if (heap_[size_t(c)] > bestKey) best = c, bestKey = heap_[size_t(c)];
            }
            if (bestKey <= item) break;
            heap_[size_t(slot)] = bestKey;
            slotOf_[size_t(indexOf(bestKey))] = slot;
            slot = best;
        }
        heap_[size_t(slot)] = item;
        slotOf_[size_t(indexOf(item))] = slot;
    }

    std::vector<uint64_t> heap_;  // [0, size_): the heap; [removedSlot_]: the spare slot
    std::vector<int> slotOf_;     // removedSlot_ once removed
    std::vector<float> weight_;
    int size_;
    int removedSlot_;  // past every slot the heap reaches: a removed index sifts nowhere
};

}  // namespace

float weightLimitFactor(int keep, int candidates) {
    constexpr float kBeta = 0.65f, kGamma = 1.5f;
    return kBeta * (1.0f - std::pow(float(keep) / float(candidates), kGamma));
}

std::vector<int> eliminateSamples(std::span<const glm::vec2> points, std::span<const float> radii,
                                  int keep, const CancelToken* cancel) {
    if (points.size() != radii.size())
        throw Error("sample elimination: " + std::to_string(points.size()) + " points but " +
                    std::to_string(radii.size()) + " radii");
    const int candidates = int(points.size());
    std::vector<int> kept;
    if (keep >= candidates) {
        for (int i = 0; i < candidates; ++i) kept.push_back(i);
        return kept;
    }
    if (keep <= 0) return kept;

    // Cells about half the hexagonal spacing of `keep` points wide: a typical search square
    // (±2r) spans five cells per side.
    const float r0 = 0.5f * hexagonalSpacing(keep);
    const CellGrid grid(points, radii, std::clamp(int(1.0f / r0), 1, 2048));
    const NeighbourLists lists =
        buildNeighbourLists(points, radii, grid, weightLimitFactor(keep, candidates), cancel);

    EliminationHeap heap(lists.weightSum);
    while (heap.size() > keep) {
        for (const Neighbour& n : lists.of(heap.pop())) heap.decrease(n.index, n.weight);
    }
    if (cancel) cancel->checkCancelled();
    kept.reserve(size_t(keep));
    for (int i = 0; i < candidates; ++i)
        if (heap.contains(i)) kept.push_back(i);
    return kept;
}

}  // namespace mg

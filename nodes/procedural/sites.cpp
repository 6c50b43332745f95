#include "nodes/procedural/sites.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

namespace {

class SplitMix {
public:
    explicit SplitMix(uint64_t seed) : state_(seed) {}
    uint64_t next() {
        uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    float uniform() { return float(next() >> 40) * 0x1.0p-24f; }         // [0,1)
    double uniformDouble() { return double(next() >> 11) * 0x1.0p-53; }  // [0,1)
    float symmetric() { return 2.0f * uniform() - 1.0f; }                // [-1,1)

private:
    uint64_t state_;
};

float wrapUnit(float t) {
    const float w = t - std::floor(t);
    return w >= 1.0f ? 0.0f : w;
}

// Shortest toroidal difference of coordinates in [0,1); symmetric: delta(a,b) == -delta(b,a).
float torusDelta(float a, float b) {
    const float d = a - b;
    return d > 0.5f ? d - 1.0f : (d < -0.5f ? d + 1.0f : d);
}

// Densities ≤ 0, NaN and infinities count as 0 (written with compares only, so it vectorises).
float densityValue(float v) {
    return v > 0.0f && v <= std::numeric_limits<float>::max() ? v : 0.0f;
}

// Candidate generation following a density image: a coarse grid of blocks is chosen in
// proportion to block max × area, then a texel of the block is accepted with probability
// d / blockMax. Exact (rejection sampling) yet efficient where the density varies a lot.
struct DensitySampler {
    const Image* image = nullptr;
    int blocksX = 1, blocksY = 1;
    std::vector<float> blockMax;
    std::vector<double> blockCdf;  // inclusive prefix of blockMax × texel count
    // guide[g]: the first block whose prefix exceeds g / kGuideSize of the total, so a search
    // starts next to its answer (Chen & Asau's guide table; same block as a binary search).
    static constexpr int kGuideSize = 4096;
    std::vector<int> guide;
    double meanDensity = 1.0;

    int blockX0(int bx) const { return int(int64_t(bx) * image->width() / blocksX); }
    int blockY0(int by) const { return int(int64_t(by) * image->height() / blocksY); }

    // Returns false when the density is zero everywhere.
    bool init(const Image& img, const CancelToken* cancel) {
        image = &img;
        const int w = img.width(), h = img.height();
        blocksX = std::min(w, 64);
        blocksY = std::min(h, 64);
        blockMax.assign(size_t(blocksX) * blocksY, 0.0f);
        std::vector<double> rowSum(size_t(blocksY), 0.0);
        // Per block row: max is order independent and row sums are combined in a fixed order.
        parallelFor(
            0, blocksY, 1,
            [&](int64_t b0, int64_t b1) {
                for (int by = int(b0); by < int(b1); ++by) {
                    double sum = 0.0;
                    for (int y = blockY0(by); y < blockY0(by + 1); ++y) {
                        const float* row = img.row(0, y);
                        for (int bx = 0; bx < blocksX; ++bx) {
                            float m = blockMax[size_t(by) * blocksX + bx], partial = 0.0f;
                            for (int x = blockX0(bx); x < blockX0(bx + 1); ++x) {
                                const float d = densityValue(row[x]);
                                m = std::max(m, d);
                                partial += d;
                            }
                            sum += partial;
                            blockMax[size_t(by) * blocksX + bx] = m;
                        }
                    }
                    rowSum[size_t(by)] = sum;
                }
            },
            cancel);
        double total = 0.0;
        for (double s : rowSum) total += s;
        meanDensity = total / double(img.pixelCount());
        blockCdf.resize(blockMax.size());
        double acc = 0.0;
        for (int by = 0; by < blocksY; ++by)
            for (int bx = 0; bx < blocksX; ++bx) {
                const size_t b = size_t(by) * blocksX + bx;
                acc += double(blockMax[b]) * double(blockX0(bx + 1) - blockX0(bx)) *
                       double(blockY0(by + 1) - blockY0(by));
                blockCdf[b] = acc;
            }
        guide.resize(kGuideSize);
        size_t b = 0;
        for (int g = 0; g < kGuideSize; ++g) {
            while (b + 1 < blockCdf.size() && blockCdf[b] <= guideStart(g)) ++b;
            guide[size_t(g)] = int(b);
        }
        return acc > 0.0 && meanDensity > 0.0;
    }

    double guideStart(int g) const { return blockCdf.back() * double(g) / kGuideSize; }

    // The first block whose prefix exceeds `target` (the last block if none does).
    size_t findBlock(double target) const {
        int g = std::min(int(target / blockCdf.back() * kGuideSize), kGuideSize - 1);
        while (g > 0 && guideStart(g) > target) --g;  // rounding: start at or below target
        size_t b = size_t(guide[size_t(g)]);
        while (b + 1 < blockCdf.size() && blockCdf[b] <= target) ++b;
        return b;
    }

    // A point distributed with probability ∝ density; also returns the density there.
    glm::vec2 sample(SplitMix& rng, float& densityAt) const {
        const int w = image->width(), h = image->height();
        for (;;) {
            const double target = rng.uniformDouble() * blockCdf.back();
            const size_t b = findBlock(target);
            const int bx = int(b % size_t(blocksX)), by = int(b / size_t(blocksX));
            const int x0 = blockX0(bx), y0 = blockY0(by);
            const int x = std::min(x0 + int(rng.uniform() * float(blockX0(bx + 1) - x0)), w - 1);
            const int y = std::min(y0 + int(rng.uniform() * float(blockY0(by + 1) - y0)), h - 1);
            const float d = densityValue(image->at(x, y));
            const float accept = rng.uniform() * blockMax[b];
            const float fx = rng.uniform(), fy = rng.uniform();
            if (accept < d) {
                densityAt = d;
                return {wrapUnit((float(x) + fx) / float(w)), wrapUnit((float(y) + fy) / float(h))};
            }
        }
    }
};

struct Neighbour {
    int index;
    float weight;
};

}  // namespace

float hexagonalSpacing(int count) {
    return count > 0 ? float(std::sqrt(2.0 / (std::sqrt(3.0) * double(count)))) : 1.0f;
}

std::vector<glm::vec2> blueNoiseSamples(int count, const Image* density, uint64_t seed,
                                        const CancelToken* cancel) {
    if (count < 0) throw Error("sites: count must be >= 0, got " + std::to_string(count));
    if (density && density->empty()) throw Error("sites: the density image is empty");
    if (count == 0) return {};
    const int candidates = count * kSiteCandidateFactor;

    // 1. Candidates following the density, each with its elimination radius r = half the
    //    local hexagonal spacing, r(x) = r0 · sqrt(mean / d(x)) (capped to a quarter tile).
    DensitySampler sampler;
    const bool useDensity = density && sampler.init(*density, cancel);
    SplitMix rng(seed ^ 0xC2B2AE3D27D4EB4Full);
    std::vector<glm::vec2> pos(static_cast<size_t>(candidates));
    std::vector<float> radius(static_cast<size_t>(candidates));
    const float r0 = 0.5f * hexagonalSpacing(count);
    for (int i = 0; i < candidates; ++i) {
        if (useDensity) {
            float d = 1.0f;
            pos[size_t(i)] = sampler.sample(rng, d);
            radius[size_t(i)] =
                std::min(0.25f, r0 * float(std::sqrt(sampler.meanDensity / double(d))));
        } else {
            const float u = rng.uniform(), v = rng.uniform();
            pos[size_t(i)] = {u, v};
            radius[size_t(i)] = std::min(0.25f, r0);
        }
    }
    if (cancel) cancel->checkCancelled();
    if (count >= candidates) return pos;

    // 2. Toroidal grid of cells about r0 wide; the candidates are copied in cell order so a
    //    row of cells is one contiguous range (cache friendly, no per-cell indirection).
    const int grid = std::clamp(int(1.0f / r0), 1, 2048);
    const float gridF = float(grid);
    std::vector<int> cellStart(size_t(grid) * grid + 1, 0);
    auto cellCoord = [&](float t) { return std::min(int(t * gridF), grid - 1); };
    std::vector<int> cellOfCandidate(static_cast<size_t>(candidates));
    for (int i = 0; i < candidates; ++i) {
        const glm::vec2 p = pos[size_t(i)];
        cellOfCandidate[size_t(i)] = cellCoord(p.y) * grid + cellCoord(p.x);
        ++cellStart[size_t(cellOfCandidate[size_t(i)]) + 1];
    }
    for (size_t c = 1; c < cellStart.size(); ++c) cellStart[c] += cellStart[c - 1];
    std::vector<float> sortedX(static_cast<size_t>(candidates)), sortedY(sortedX.size()),
        sortedR(sortedX.size());
    std::vector<int> sortedIndex(sortedX.size());
    {
        std::vector<int> fill(cellStart.begin(), cellStart.end() - 1);
        for (int i = 0; i < candidates; ++i) {
            const int k = fill[size_t(cellOfCandidate[size_t(i)])]++;
            sortedX[size_t(k)] = pos[size_t(i)].x;
            sortedY[size_t(k)] = pos[size_t(i)].y;
            sortedR[size_t(k)] = radius[size_t(i)];
            sortedIndex[size_t(k)] = i;
        }
    }

    // 3. Pair weights w_ij = (1 − d̂/(2r))^8 for d < 2r, r = min(r_i, r_j) (so both members
    //    of a pair find it within their own radius: symmetric and bounded search), with
    //    Yuksel's weight limiting d̂ = max(d, 2·r_min), r_min = r·β·(1 − (N/M)^γ).
    constexpr float kBeta = 0.65f, kGamma = 1.5f;  // kAlpha = 8, unrolled below
    const float limitFactor = kBeta * (1.0f - std::pow(float(count) / float(candidates), kGamma));
    // Neighbour lists are built per chunk of candidates in parallel and used in place: candidate
    // i's neighbours are chunkLists[i / kChunk][begin[i], begin[i] + its count). Its weight is
    // the sum over its list in list order (cell order of the neighbours): fixed, so identical
    // for any thread count.
    constexpr int kChunk = 512;
    const int chunks = (candidates + kChunk - 1) / kChunk;
    std::vector<std::vector<Neighbour>> chunkLists(static_cast<size_t>(chunks));
    std::vector<std::vector<int>> chunkCounts(static_cast<size_t>(chunks));
    std::vector<int> begin(static_cast<size_t>(candidates), 0);
    std::vector<float> weights(size_t(candidates), 0.0f);
    parallelFor(
        0, chunks, 1,
        [&](int64_t c0, int64_t c1) {
            for (int64_t c = c0; c < c1; ++c) {
                auto& list = chunkLists[size_t(c)];
                auto& counts = chunkCounts[size_t(c)];
                list.reserve(size_t(kChunk) * 24);
                thread_local std::vector<float> pairRadius;  // r of each pair found
                pairRadius.clear();
                const int i0 = int(c) * kChunk, i1 = std::min(candidates, i0 + kChunk);
                for (int i = i0; i < i1; ++i) {
                    const float px = pos[size_t(i)].x, py = pos[size_t(i)].y;
                    const float ri = radius[size_t(i)];
                    const size_t before = list.size();
                    // Cells overlapping [p − 2r_i, p + 2r_i], wrapped; a range as wide as the
                    // grid visits every column/row once.
                    const int xa = int(std::floor((px - 2.0f * ri) * gridF));
                    const int xb = int(std::floor((px + 2.0f * ri) * gridF));
                    const int ya = int(std::floor((py - 2.0f * ri) * gridF));
                    const int yb = int(std::floor((py + 2.0f * ri) * gridF));
                    const bool allX = xb - xa + 1 >= grid, allY = yb - ya + 1 >= grid;
                    // offX/offY shift the scanned cells by a whole tile where the range
                    // crossed the border; (p − q) + off negates exactly when i and j swap, so
                    // both members of a pair compute the same distance. A range covering the
                    // whole grid uses the general shortest toroidal difference instead.
                    // Every scanned candidate is written and kept only if it is a neighbour
                    // (the count advances by the test): no branch to mispredict.
                    auto scan = [&](int begin, int end, float offX, float offY, bool general) {
                        size_t n = list.size();
                        list.resize(n + size_t(end - begin));
                        pairRadius.resize(list.size());
                        for (int k = begin; k < end; ++k) {
                            const float r = std::min(ri, sortedR[size_t(k)]);
                            const float dx = general ? torusDelta(px, sortedX[size_t(k)])
                                                     : (px - sortedX[size_t(k)]) + offX;
                            const float dy = general ? torusDelta(py, sortedY[size_t(k)])
                                                     : (py - sortedY[size_t(k)]) + offY;
                            const float d2 = dx * dx + dy * dy;
                            const int j = sortedIndex[size_t(k)];
                            list[n] = {j, d2};  // the weight follows below
                            pairRadius[n] = r;
                            n += size_t((d2 < 4.0f * r * r) & (j != i));
                        }
                        list.resize(n);
                        pairRadius.resize(n);
                    };
                    const bool general = allX || allY;
                    for (int gy = allY ? 0 : ya; gy <= (allY ? grid - 1 : yb); ++gy) {
                        const int wy = wrapIndex(gy, grid);
                        const float offY = gy < 0 ? 1.0f : (gy >= grid ? -1.0f : 0.0f);
                        const size_t rowBase = size_t(wy) * size_t(grid);
                        auto rowRange = [&](int x0, int x1, float offX) {  // columns [x0, x1]
                            scan(cellStart[rowBase + size_t(x0)],
                                 cellStart[rowBase + size_t(x1) + 1], offX, offY, general);
                        };
                        if (allX) {
                            rowRange(0, grid - 1, 0.0f);
                        } else if (xa < 0) {
                            rowRange(xa + grid, grid - 1, 1.0f);
                            rowRange(0, xb, 0.0f);
                        } else if (xb >= grid) {
                            rowRange(xa, grid - 1, 0.0f);
                            rowRange(0, xb - grid, -1.0f);
                        } else {
                            rowRange(xa, xb, 0.0f);
                        }
                    }
                    counts.push_back(int(list.size() - before));
                }
                // The weights in a pass of their own: square root and divide vectorise there.
                for (size_t k = 0; k < list.size(); ++k) {
                    const float r = pairRadius[k];
                    const float d = std::max(std::sqrt(list[k].weight), 2.0f * r * limitFactor);
                    const float t = 1.0f - d / (2.0f * r);
                    const float t2 = t * t, t4 = t2 * t2;
                    list[k].weight = t4 * t4;  // t^kAlpha
                }
                int offset = 0;
                for (size_t local = 0; local < counts.size(); ++local) {
                    const int i = i0 + int(local);
                    begin[size_t(i)] = offset;
                    float sum = 0.0f;
                    for (int k = offset; k < offset + counts[local]; ++k) sum += list[size_t(k)].weight;
                    weights[size_t(i)] = sum;
                    offset += counts[local];
                }
            }
        },
        cancel);

    auto neighboursOf = [&](int i) {
        const auto& list = chunkLists[size_t(i / kChunk)];
        const int b = begin[size_t(i)], n = chunkCounts[size_t(i / kChunk)][size_t(i % kChunk)];
        return std::span<const Neighbour>(list.data() + b, size_t(n));
    };

    // 4. Eliminate the most crowded sample until `count` remain: an indexed max-heap on
    //    (weight, index), so the sample eliminated is always the one with the largest current
    //    weight (ties: the larger index). Weights only decrease: a neighbour's entry sifts down.
    //    Each entry is one 64-bit key, the weight's bits made order-preserving above the
    //    index, so one unsigned compare orders (weight, index) and the child choice needs no
    //    branch; siblings share a cache line.
    auto key = [](float weight, int index) {
        const uint32_t bits = std::bit_cast<uint32_t>(weight);
        const uint32_t ordered = bits & 0x80000000u ? ~bits : bits | 0x80000000u;
        return uint64_t(ordered) << 32 | uint32_t(index);
    };
    auto weightOf = [](uint64_t k) {
        const uint32_t ordered = uint32_t(k >> 32);
        return std::bit_cast<float>(ordered & 0x80000000u ? ordered & 0x7FFFFFFFu : ~ordered);
    };
    auto indexOf = [](uint64_t k) { return int(uint32_t(k)); };
    std::vector<uint64_t> heap(static_cast<size_t>(candidates));
    std::vector<int> slotOf(heap.size());  // −1 once eliminated
    int heapSize = candidates;
    // Four children per node (half the depth); the largest of four is chosen with selects.
    auto siftDown = [&](int slot) {
        const uint64_t item = heap[size_t(slot)];
        for (;;) {
            const int first = 4 * slot + 1;
            if (first >= heapSize) break;
            int best = first;
            uint64_t bestKey = heap[size_t(first)];
            if (first + 3 < heapSize) {
                for (int c = first + 1; c < first + 4; ++c) {
                    const uint64_t k = heap[size_t(c)];
                    const bool larger = k > bestKey;
                    best = larger ? c : best;
                    bestKey = larger ? k : bestKey;
                }
            } else {
                for (int c = first + 1; c < heapSize; ++c)
                    if (heap[size_t(c)] > bestKey) best = c, bestKey = heap[size_t(c)];
            }
            if (bestKey <= item) break;
            heap[size_t(slot)] = bestKey;
            slotOf[size_t(indexOf(bestKey))] = slot;
            slot = best;
        }
        heap[size_t(slot)] = item;
        slotOf[size_t(indexOf(item))] = slot;
    };
    for (int i = 0; i < candidates; ++i) heap[size_t(i)] = key(weights[size_t(i)], i), slotOf[size_t(i)] = i;
    for (int slot = (candidates - 2) / 4; slot >= 0; --slot) siftDown(slot);
    while (heapSize > count) {
        const int victim = indexOf(heap[0]);
        slotOf[size_t(victim)] = -1;
        heap[0] = heap[size_t(--heapSize)];
        siftDown(0);
        for (const Neighbour& n : neighboursOf(victim)) {
            const int slot = slotOf[size_t(n.index)];
            if (slot < 0) continue;
            heap[size_t(slot)] = key(weightOf(heap[size_t(slot)]) - n.weight, n.index);
            siftDown(slot);
        }
    }
    if (cancel) cancel->checkCancelled();

    std::vector<glm::vec2> kept;
    kept.reserve(static_cast<size_t>(count));
    for (int i = 0; i < candidates; ++i)
        if (slotOf[size_t(i)] >= 0) kept.push_back(pos[size_t(i)]);
    return kept;
}

SiteSet generatePolylineSites(const PolylineSiteParams& params, const Image* density, uint64_t seed,
                              const CancelToken* cancel) {
    auto check = [](bool ok, const std::string& what) {
        if (!ok) throw Error("sites: " + what);
    };
    check(params.count >= 0 && params.count <= 200000, "count must be in 0..200000");
    check(params.length >= 0.0f && params.length <= 1.0f, "length must be in [0, 1]");
    check(params.lengthVariation >= 0.0f && params.lengthVariation <= 1.0f,
          "length_variation must be in [0, 1]");
    check(std::isfinite(params.orientationDeg), "orientation must be finite");
    check(params.orientationSpreadDeg >= 0.0f && params.orientationSpreadDeg <= 90.0f,
          "orientation_spread must be in [0, 90] degrees");
    check(params.regularity >= 0.0f && params.regularity <= 1.0f, "regularity must be in [0, 1]");
    check(params.vertices >= 1 && params.vertices <= 64, "vertices must be in 1..64");

    const std::vector<glm::vec2> centres = blueNoiseSamples(params.count, density, seed, cancel);
    std::vector<Site> sites(centres.size());
    const float degToRad = float(std::numbers::pi / 180.0);
    constexpr float kMaxTurnDeg = 50.0f;       // heading change per vertex at regularity 0
    constexpr float kMaxSegmentJitter = 0.6f;  // relative segment-length jitter at regularity 0
    const int segments = params.vertices - 1;
    parallelFor(
        0, int64_t(centres.size()), 256,
        [&](int64_t a, int64_t b) {
            std::vector<float> headings(size_t(std::max(segments, 1)));
            std::vector<float> lengths(size_t(std::max(segments, 1)));
            for (int64_t i = a; i < b; ++i) {
                Site& site = sites[size_t(i)];
                site.id = int(i) + 1;
                const glm::vec2 c = centres[size_t(i)];
                // Per-site stream: a site's shape depends only on the seed and its id.
                SplitMix rng(seed * 0x9E3779B97F4A7C15ull + uint64_t(i) * 0xD1B54A32D192ED03ull +
                             1);
                const float len = params.length * (1.0f + params.lengthVariation * rng.symmetric());
                if (segments == 0 || !(len > 0.0f)) {
                    site.vertices = {c};
                    continue;
                }
                const float theta =
                    (params.orientationDeg + params.orientationSpreadDeg * rng.symmetric()) *
                    degToRad;
                const float jitter = 1.0f - params.regularity;
                // Random-walk headings, centred so the mean heading is theta.
                float h = 0.0f, meanHeading = 0.0f, totalWeight = 0.0f;
                for (int k = 0; k < segments; ++k) {
                    if (k > 0) h += jitter * kMaxTurnDeg * degToRad * rng.symmetric();
                    headings[size_t(k)] = h;
                    meanHeading += h;
                    lengths[size_t(k)] = 1.0f + jitter * kMaxSegmentJitter * rng.symmetric();
                    totalWeight += lengths[size_t(k)];
                }
                meanHeading /= float(segments);
                site.vertices.resize(size_t(params.vertices));
                glm::vec2 p(0.0f), weighted(0.0f);
                float total = 0.0f;
                site.vertices[0] = p;
                for (int k = 0; k < segments; ++k) {
                    const float segLen = len * lengths[size_t(k)] / totalWeight;
                    const float phi = theta + headings[size_t(k)] - meanHeading;
                    const glm::vec2 q = p + segLen * glm::vec2(std::cos(phi), std::sin(phi));
                    weighted += 0.5f * (p + q) * segLen;
                    total += segLen;
                    site.vertices[size_t(k) + 1] = q;
                    p = q;
                }
                // Place the length-weighted centroid on the blue-noise centre.
                const glm::vec2 shift = c - weighted / total;
                for (glm::vec2& v : site.vertices) v += shift;
            }
        },
        cancel);
    return SiteSet(std::move(sites));
}

}  // namespace mg

#include "nodes/procedural/sites.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>

#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/procedural/sample_elimination.h"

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

    // 2. Eliminate the most crowded candidates until `count` remain.
    std::vector<glm::vec2> kept;
    kept.reserve(static_cast<size_t>(count));
    for (int i : eliminateSamples(pos, radius, count, cancel)) kept.push_back(pos[size_t(i)]);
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

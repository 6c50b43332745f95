#include "fit_crack.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <string>

#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/edit/blur.h"
#include "nodes/morph/watershed.h"
#include "nodes/procedural/distance_transform.h"

namespace mg {
namespace {

void simplifyRange(const std::vector<glm::dvec2>& line, size_t first, size_t last, double tol2,
                   std::vector<char>& keep) {
    if (last <= first + 1) return;
    const glm::dvec2 a = line[first], e = line[last] - a;
    const double len2 = e.x * e.x + e.y * e.y;
    double worst = -1.0;
    size_t worstIndex = first;
    for (size_t k = first + 1; k < last; ++k) {
        const glm::dvec2 d = line[k] - a;
        double d2;
        if (len2 > 0.0) {
            const double s = std::clamp((d.x * e.x + d.y * e.y) / len2, 0.0, 1.0);
            const glm::dvec2 r = d - s * e;
            d2 = r.x * r.x + r.y * r.y;
        } else {
            d2 = d.x * d.x + d.y * d.y;
        }
        if (d2 > worst) worst = d2, worstIndex = k;
    }
    if (worst > tol2) {
        keep[worstIndex] = 1;
        simplifyRange(line, first, worstIndex, tol2, keep);
        simplifyRange(line, worstIndex, last, tol2, keep);
    }
}

// The medial polyline of one cell, in texel coordinates unwrapped around its deepest texel.
std::vector<glm::dvec2> medialPolyline(int width, int height, const std::vector<int32_t>& texels,
                                       const std::vector<float>& distance, float coreFraction) {
    // Cell frame: offsets from the texel farthest from the border.
    int32_t centre = texels.front();
    for (int32_t t : texels)
        if (distance[t] > distance[centre]) centre = t;
    const int cx = centre % width, cy = centre / width;
    const float maxD = distance[centre];
    int minX = 0, maxX = 0, minY = 0, maxY = 0;
    std::vector<std::pair<int, int>> offset(texels.size());
    for (size_t k = 0; k < texels.size(); ++k) {
        const int ox = wrapOffset(cx, texels[k] % width, width);
        const int oy = wrapOffset(cy, texels[k] / width, height);
        offset[k] = {ox, oy};
        minX = std::min(minX, ox), maxX = std::max(maxX, ox);
        minY = std::min(minY, oy), maxY = std::max(maxY, oy);
    }
    const int w = maxX - minX + 1, h = maxY - minY + 1;
    std::vector<float> core(size_t(w) * h, -1.0f);  // D inside the core, −1 elsewhere
    for (size_t k = 0; k < texels.size(); ++k)
        if (distance[texels[k]] >= coreFraction * maxD)
            core[size_t(offset[k].second - minY) * w + (offset[k].first - minX)] = distance[texels[k]];
    const int start = (0 - minY) * w + (0 - minX);

    // Dijkstra over the 8-connected core; a step costs its length × (maxD / D)², so paths keep
    // to the ridge. Two sweeps: the farthest texel from the centre, then the farthest from it.
    std::vector<double> cost(core.size());
    std::vector<int> previous(core.size());
    auto sweep = [&](int from) {
        std::fill(cost.begin(), cost.end(), std::numeric_limits<double>::infinity());
        std::fill(previous.begin(), previous.end(), -1);
        using Entry = std::pair<double, int>;
        std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
        cost[from] = 0.0;
        queue.push({0.0, from});
        int farthest = from;
        while (!queue.empty()) {
            const auto [c, i] = queue.top();
            queue.pop();
            if (c > cost[i]) continue;
            if (c > cost[farthest] || (c == cost[farthest] && i < farthest)) farthest = i;
            const int x = i % w, y = i / w;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int nx = x + dx, ny = y + dy;
                    if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
                    const int j = ny * w + nx;
                    if (core[j] <= 0.0f) continue;
                    const double ratio = maxD / core[j];
                    const double step = (dx && dy ? std::sqrt(2.0) : 1.0) * ratio * ratio;
                    if (c + step < cost[j]) {
                        cost[j] = c + step;
                        previous[j] = i;
                        queue.push({cost[j], j});
                    }
                }
        }
        return farthest;
    };
    const int endA = sweep(start);
    const int endB = sweep(endA);
    std::vector<glm::dvec2> line;
    for (int i = endB; i >= 0; i = previous[i])
        line.push_back({double(cx + i % w + minX) + 0.5, double(cy + i / w + minY) + 0.5});
    return line;
}

}  // namespace

std::vector<glm::dvec2> simplifyPolyline(const std::vector<glm::dvec2>& line, double tolerance) {
    if (line.size() <= 2) return line;
    std::vector<char> keep(line.size(), 0);
    keep.front() = keep.back() = 1;
    simplifyRange(line, 0, line.size() - 1, tolerance * tolerance, keep);
    std::vector<glm::dvec2> out;
    for (size_t k = 0; k < line.size(); ++k)
        if (keep[k]) out.push_back(line[k]);
    return out;
}

FitCrackResult fitCrackSites(const Image& height, const FitCrackParams& params,
                             const CancelToken* cancel) {
    if (height.empty() || height.channelCount() < 1) throw Error("fit: the heightfield is empty");
    if (!(params.smoothing >= 0.0f)) throw Error("fit: 'smoothing' must be ≥ 0");
    if (!(params.minDepth >= 0.0f)) throw Error("fit: 'min_depth' must be ≥ 0");
    if (!(params.coreFraction > 0.0f && params.coreFraction <= 1.0f))
        throw Error("fit: 'core' must lie in (0, 1]");
    if (!(params.tolerance >= 0.0f)) throw Error("fit: 'tolerance' must be ≥ 0");
    const int width = height.width(), rows = height.height();
    const size_t count = height.pixelCount();

    // 1. Relief: the negated, smoothed height (cracks become ridges between basins).
    Image first = Image::single(width, rows, "height");
    std::copy_n(height.channel(0), count, first.channel(0));
    const Image smooth = gaussianBlur(first, params.smoothing, cancel);
    std::vector<float> relief(count);
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (size_t i = 0; i < count; ++i) {
        relief[i] = -smooth.channel(0)[i];
        if (std::isfinite(relief[i])) lo = std::min(lo, relief[i]), hi = std::max(hi, relief[i]);
    }
    const float range = hi > lo ? hi - lo : 0.0f;

    // 2. Watershed cells and their one-texel border lines.
    const WatershedLabels cells =
        watershedTorus(width, rows, relief.data(), params.minDepth * range, cancel);
    const std::vector<uint8_t> lines = watershedLines(width, rows, cells.label);

    // 3. Distance to the cell border: seeds on both sides of every label change, + ½ texel.
    std::vector<uint8_t> border(count, 0);
    for (int y = 0; y < rows; ++y)
        for (int x = 0; x < width; ++x) {
            const int32_t here = cells.label[size_t(y) * width + x];
            const int32_t r = cells.label[size_t(y) * width + wrapNear(x + 1, width)];
            const int32_t d = cells.label[size_t(wrapNear(y + 1, rows)) * width + x];
            if (here != r) border[size_t(y) * width + x] = border[size_t(y) * width + wrapNear(x + 1, width)] = 1;
            if (here != d) border[size_t(y) * width + x] = border[size_t(wrapNear(y + 1, rows)) * width + x] = 1;
        }
    std::vector<int32_t> nearest;
    periodicNearestSeed(width, rows, border.data(), nearest, cancel);
    std::vector<float> distance(count);
    for (size_t i = 0; i < count; ++i) {
        if (nearest[i] < 0) {  // one cell only: the whole tile is its interior
            distance[i] = float(std::max(width, rows));
            continue;
        }
        const int dx = wrapOffset(int(i % width), nearest[i] % width, width);
        const int dy = wrapOffset(int(i / width), nearest[i] / width, rows);
        distance[i] = std::sqrt(float(dx * dx + dy * dy)) + 0.5f;
    }

    // 4. Texels grouped by cell (counting sort), then one medial polyline per cell.
    std::vector<int32_t> firstTexel(cells.count + 2, 0), texels(count);
    for (int32_t l : cells.label) ++firstTexel[l + 1];
    for (int l = 0; l <= cells.count; ++l) firstTexel[l + 1] += firstTexel[l];
    {
        std::vector<int32_t> fill(firstTexel.begin(), firstTexel.end() - 1);
        for (size_t i = 0; i < count; ++i) texels[fill[cells.label[i]]++] = int32_t(i);
    }
    std::vector<Site> sites(cells.count);
    parallelFor(
        0, cells.count, 8,
        [&](int64_t c0, int64_t c1) {
            for (int64_t c = c0; c < c1; ++c) {
                const int label = int(c) + 1;
                const std::vector<int32_t> own(texels.begin() + firstTexel[label],
                                               texels.begin() + firstTexel[label + 1]);
                const auto line = simplifyPolyline(
                    medialPolyline(width, rows, own, distance, params.coreFraction),
                    params.tolerance);
                Site& site = sites[c];
                site.id = label;
                for (const auto& v : line)
                    site.vertices.emplace_back(float(v.x / width), float(v.y / rows));
                // Whole-tile shift: the first vertex in [0,1)², the rest unwrapped from it.
                const glm::vec2 raw = site.vertices.front();
                const glm::vec2 shift(-std::floor(raw.x), -std::floor(raw.y));
                for (auto& v : site.vertices) v += shift;
            }
        },
        cancel);

    FitCrackResult result;
    result.sites = SiteSet(std::move(sites));
    result.cells = Image::single(width, rows, "cell_id");
    float* out = result.cells.channel(0);
    for (size_t i = 0; i < count; ++i) out[i] = lines[i] ? 0.0f : float(cells.label[i]);
    return result;
}

}  // namespace mg

namespace mg {

namespace {
std::vector<uint8_t> dilateMask(const Image& mask, float radius) {
    const int w = mask.width(), h = mask.height();
    std::vector<uint8_t> seed(mask.pixelCount());
    for (size_t i = 0; i < seed.size(); ++i) seed[i] = mask.channel(0)[i] > 0.5f;
    std::vector<int32_t> nearest;
    periodicNearestSeed(w, h, seed.data(), nearest);
    std::vector<uint8_t> out(seed.size(), 0);
    const float r2 = radius * radius;
    for (size_t i = 0; i < seed.size(); ++i) {
        if (nearest[i] < 0) continue;
        const int dx = wrapOffset(int(i % w), nearest[i] % w, w);
        const int dy = wrapOffset(int(i / w), nearest[i] / w, h);
        out[i] = float(dx * dx + dy * dy) <= r2;
    }
    return out;
}
}  // namespace

double dilatedMaskIoU(const Image& a, const Image& b, float radius) {
    if (a.width() != b.width() || a.height() != b.height() || a.empty())
        throw Error("mask IoU: the masks differ in size or are empty");
    const auto da = dilateMask(a, radius), db = dilateMask(b, radius);
    size_t both = 0, either = 0;
    for (size_t i = 0; i < da.size(); ++i) {
        both += da[i] & db[i];
        either += da[i] | db[i];
    }
    return either == 0 ? 1.0 : double(both) / double(either);
}

}  // namespace mg

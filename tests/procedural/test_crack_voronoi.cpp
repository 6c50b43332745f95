// crack.voronoi: cell ids and crack distances against brute force, Worley cells, tiling, the
// depth rule, occlusion, determinism and the node through Graph + Evaluator.
#include <QtTest>
#include <glm/geometric.hpp>
#include <algorithm>
#include <cmath>
#include <random>

#include "graph/cache.h"
#include "graph/evaluator.h"
#include "graph/graph.h"
#include "graph/parallel.h"
#include "nodes/io/image_file.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/sites.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

// Jittered-grid polylines (so sites do not intersect), shifted by `offset` so cells straddle
// the tile border; `pointEvery` > 0 makes every n-th site a point. Vertices are unwrapped
// around the first one, which lies in [0,1)².
SiteSet makeSites(int grid, int vertices, unsigned seed, glm::vec2 offset, int pointEvery = 0) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    std::vector<Site> sites;
    const float cell = 1.0f / float(grid);
    for (int j = 0; j < grid; ++j)
        for (int i = 0; i < grid; ++i) {
            Site s;
            s.id = 100 + int(sites.size()) * 3;  // ids differ from indices on purpose
            const glm::vec2 centre((float(i) + 0.3f + 0.4f * uni(rng)) * cell,
                                   (float(j) + 0.3f + 0.4f * uni(rng)) * cell);
            const bool point = pointEvery > 0 && int(sites.size()) % pointEvery == 0;
            const int count = point ? 1 : vertices;
            float angle = 6.2831853f * uni(rng);
            const float step = 0.5f * cell / float(std::max(1, count - 1)) * (0.6f + 0.4f * uni(rng));
            std::vector<glm::vec2> v{glm::vec2(0.0f)};
            for (int k = 1; k < count; ++k) {
                angle += 0.9f * (uni(rng) - 0.5f);
                v.push_back(v.back() + step * glm::vec2(std::cos(angle), std::sin(angle)));
            }
            glm::vec2 mid(0.0f);
            for (auto p : v) mid += p;
            mid /= float(v.size());
            glm::vec2 first = centre + offset + v[0] - mid;
            const glm::vec2 wrapped(first.x - std::floor(first.x), first.y - std::floor(first.y));
            const glm::vec2 shift = wrapped - v[0];
            for (auto& p : v) p += shift;
            s.vertices = v;
            sites.push_back(s);
        }
    return SiteSet(std::move(sites));
}

// Brute-force distance (texels) on the torus: every segment against all 9 periodic images.
double bruteSiteDistance(const Site& s, double px, double py, int n, bool point) {
    double best = 1e300;
    std::vector<glm::dvec2> v;
    if (point) {
        const glm::vec2 c = s.centroid();
        v.push_back(glm::dvec2(c) * double(n));
    } else {
        for (auto p : s.vertices) v.push_back(glm::dvec2(p) * double(n));
    }
    for (int oy = -1; oy <= 1; ++oy)
        for (int ox = -1; ox <= 1; ++ox) {
            const glm::dvec2 q(px + ox * n, py + oy * n);
            for (size_t k = 0; k < v.size(); ++k) {
                const glm::dvec2 a = v[k], b = k + 1 < v.size() ? v[k + 1] : v[k];
                const glm::dvec2 ab = b - a;
                const double len2 = glm::dot(ab, ab);
                const double t = len2 > 0 ? std::clamp(glm::dot(q - a, ab) / len2, 0.0, 1.0) : 0.0;
                const glm::dvec2 e = q - (a + t * ab);
                best = std::min(best, std::sqrt(glm::dot(e, e)));
            }
        }
    return best;
}

struct Nearest {
    int index;
    double d1, d2;
};
// Nearest and second-nearest site over all sites. A site is measured exactly unless a lower
// bound already rules it out for both places: the distance to its first vertex (or centroid)
// minus the farthest vertex from it (segments lie within that radius).
Nearest bruteNearest(const SiteSet& sites, double px, double py, int n, bool point) {
    Nearest r{-1, 1e300, 1e300};
    for (int i = 0; i < int(sites.size()); ++i) {
        const Site& site = sites.sites()[i];
        const glm::dvec2 anchor = glm::dvec2(point ? site.centroid() : site.vertices[0]) * double(n);
        double radius = 0.0;
        if (!point)
            for (const glm::vec2& v : site.vertices)
                radius = std::max(radius, glm::length(glm::dvec2(v) * double(n) - anchor));
        double dx = std::fmod(std::abs(anchor.x - px), double(n));
        double dy = std::fmod(std::abs(anchor.y - py), double(n));
        dx = std::min(dx, n - dx);
        dy = std::min(dy, n - dy);
        if (std::sqrt(dx * dx + dy * dy) - radius > r.d2) continue;
        const double d = bruteSiteDistance(site, px, py, n, point);
        if (d < r.d1) {
            r.d2 = r.d1;
            r.d1 = d;
            r.index = i;
        } else if (d < r.d2) {
            r.d2 = d;
        }
    }
    return r;
}

// Reference crack distance, as documented: the distance from each texel centre to the nearest
// point where the nearest site changes. Those points are located by bisection (30 steps) on
// every edge of a 4× supersampled grid whose ends have different nearest sites.
std::vector<double> bruteCrackDistance(const SiteSet& sites, int n, bool point) {
    const int ss = 4, m = n * ss;
    std::vector<int> label(size_t(m) * m);
    auto at = [&](double x, double y) { return bruteNearest(sites, x, y, n, point).index; };
    for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) label[size_t(j) * m + i] = at((i + 0.5) / ss, (j + 0.5) / ss);
    std::vector<glm::dvec2> border;
    for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) {
            const int a = label[size_t(j) * m + i];
            for (int dir = 0; dir < 2; ++dir) {
                const int i2 = dir == 0 ? (i + 1) % m : i, j2 = dir == 1 ? (j + 1) % m : j;
                if (label[size_t(j2) * m + i2] == a) continue;
                glm::dvec2 lo((i + 0.5) / ss, (j + 0.5) / ss);
                glm::dvec2 hi = lo + glm::dvec2(dir == 0 ? 1.0 / ss : 0.0, dir == 1 ? 1.0 / ss : 0.0);
                for (int it = 0; it < 30; ++it) {
                    const glm::dvec2 mid = 0.5 * (lo + hi);
                    (at(mid.x, mid.y) == a ? lo : hi) = mid;
                }
                border.push_back(0.5 * (lo + hi));
            }
        }
    std::vector<double> dist(size_t(n) * n, double(n));
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            double best = double(n);
            for (const auto& b : border) {
                double dx = std::abs(b.x - (x + 0.5)), dy = std::abs(b.y - (y + 0.5));
                dx = std::min(dx, n - dx);
                dy = std::min(dy, n - dy);
                best = std::min(best, std::sqrt(dx * dx + dy * dy));
            }
            dist[size_t(y) * n + x] = best;
        }
    return dist;
}

CrackParams paramsFor(int n, bool point = false) {
    CrackParams p;
    p.resolution = n;
    p.pointSites = point;
    return p;
}

// A leather-like site set for the documentation pictures: a jittered grid with a density
// gradient of cell sizes, bent polylines with random length and orientation.
SiteSet leatherSites(int grid, unsigned seed, float lengthScale, int vertices) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    std::vector<Site> sites;
    for (int j = 0; j < grid; ++j)
        for (int i = 0; i < grid; ++i) {
            Site s;
            s.id = int(sites.size());
            glm::vec2 p((float(i) + uni(rng)) / grid, (float(j) + uni(rng)) / grid);
            float angle = 6.2831853f * uni(rng);
            const float length = lengthScale / float(grid) * (0.3f + 1.0f * uni(rng));
            const float step = length / float(std::max(1, vertices - 1));
            s.vertices.push_back(p);
            for (int k = 1; k < vertices; ++k) {
                angle += 1.2f * (uni(rng) - 0.5f);
                p += step * glm::vec2(std::cos(angle), std::sin(angle));
                s.vertices.push_back(p);
            }
            sites.push_back(s);
        }
    return SiteSet(std::move(sites));
}

Image normalised(const Image& in) {
    Image out = in;
    auto [lo, hi] = std::minmax_element(out.pixels().begin(), out.pixels().end());
    const float a = *lo, b = *hi;
    for (float& v : out.pixels()) v = b > a ? (v - a) / (b - a) : 0.0f;
    return out;
}

Image falseColour(const Image& ids) {
    Image out(ids.width(), ids.height(), {"R", "G", "B"});
    for (int y = 0; y < ids.height(); ++y)
        for (int x = 0; x < ids.width(); ++x) {
            uint32_t h = uint32_t(int(ids.at(x, y)) + 1) * 2654435761u;
            h ^= h >> 15;
            h *= 2246822519u;
            h ^= h >> 13;
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = 0.25f + 0.75f * float((h >> (8 * c)) & 255) / 255.0f;
        }
    return out;
}

// Cell ids identical to brute force except at ties (|d1 − d2| < 1e-3 texel), and ties rare.
void checkCellIdsAgainstBruteForce(const SiteSet& sites, const CrackMaps& maps, int size,
                                   bool pointSites) {
    QCOMPARE(maps.cellId.width(), size);
    int idMismatch = 0, ties = 0;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const Nearest r = bruteNearest(sites, x + 0.5, y + 0.5, size, pointSites);
            if (r.d2 - r.d1 < 1e-3) {
                ++ties;
                continue;
            }
            if (maps.cellId.at(x, y) == float(sites.sites()[r.index].id) || ++idMismatch >= 5)
                continue;
            int got = -1;
            for (int i = 0; i < int(sites.size()); ++i)
                if (float(sites.sites()[i].id) == maps.cellId.at(x, y)) got = i;
            qInfo("mismatch at %d %d: want %d (d1 %.4f d2 %.4f) got %d (d %.4f)", x, y, r.index,
                  r.d1, r.d2, got,
                  got >= 0 ? bruteSiteDistance(sites.sites()[got], x + 0.5, y + 0.5, size, pointSites)
                           : -1.0);
        }
    QCOMPARE(idMismatch, 0);
    QVERIFY(ties < size * size / 100);
}

}  // namespace

class TestCrackVoronoi : public QObject {
    Q_OBJECT

private slots:
    void matchesBruteForce_data() {
        QTest::addColumn<int>("size");
        QTest::addColumn<int>("grid");
        QTest::addColumn<int>("vertices");
        QTest::addColumn<int>("pointEvery");
        QTest::addColumn<bool>("pointSites");
        QTest::addColumn<uint>("seed");
        QTest::newRow("48² 16 polylines") << 48 << 4 << 5 << 0 << false << 1u;
        QTest::newRow("64² 25 polylines + points") << 64 << 5 << 6 << 4 << false << 2u;
        QTest::newRow("64² 30 polylines") << 64 << 6 << 6 << 0 << false << 3u;  // 36 sites
        QTest::newRow("48² 9 long polylines") << 48 << 3 << 6 << 0 << false << 4u;
        QTest::newRow("64² 25 point sites (Worley)") << 64 << 5 << 6 << 0 << true << 5u;
        QTest::newRow("48² 12 point-site polylines") << 48 << 4 << 1 << 0 << false << 6u;
    }
    // Cell ids identical to brute force except at ties (|d1 − d2| < 1e-3 texel); crack distance
    // within 0.5 texel of the brute-force reference everywhere.
    void matchesBruteForce() {
        QFETCH(int, size);
        QFETCH(int, grid);
        QFETCH(int, vertices);
        QFETCH(int, pointEvery);
        QFETCH(bool, pointSites);
        QFETCH(uint, seed);
        const SiteSet sites = makeSites(grid, vertices, seed, {0.37f, 0.81f}, pointEvery);
        const CrackMaps maps = computeVoronoiCracks(sites, paramsFor(size, pointSites));
        QCOMPARE(maps.cellId.width(), size);
        checkCellIdsAgainstBruteForce(sites, maps, size, pointSites);

        const std::vector<double> ref = bruteCrackDistance(sites, size, pointSites);
        double maxError = 0.0, sumError = 0.0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const double e = std::abs(maps.crackDistance.at(x, y) - ref[size_t(y) * size + x]);
                maxError = std::max(maxError, e);
                sumError += e;
            }
        qInfo("crack distance vs brute force: max error %.3f texel, mean %.4f", maxError,
              sumError / (size * size));
        QVERIFY2(maxError <= 0.5, qPrintable(QString("max error %1").arg(maxError)));
    }

    // Long, nearly parallel and crossing polylines (the leather-elongated preset's sites at
    // low resolution): seed labels can be off by more than a texel there, which a 3×3
    // refinement missed (240 wrong texels in the first row before the block refinement and
    // the exact insertion of sites that lost seed texels).
    void elongatedSitesMatchBruteForce_data() {
        QTest::addColumn<int>("size");
        QTest::addColumn<int>("count");
        QTest::addColumn<float>("spread");
        QTest::addColumn<uint>("seed");
        QTest::newRow("elongated preset, 192²") << 192 << 600 << 12.0f << 21u;
        QTest::newRow("crossing, 128²") << 128 << 300 << 60.0f << 5u;
    }
    void elongatedSitesMatchBruteForce() {
        QFETCH(int, size);
        QFETCH(int, count);
        QFETCH(float, spread);
        QFETCH(uint, seed);
        PolylineSiteParams p;
        p.count = count;
        p.length = 0.07f;
        p.orientationDeg = 0.0f;
        p.orientationSpreadDeg = spread;
        p.regularity = 0.85f;
        p.vertices = 6;
        const SiteSet sites = generatePolylineSites(p, nullptr, seed);
        const CrackMaps maps = computeVoronoiCracks(sites, paramsFor(size, false));
        checkCellIdsAgainstBruteForce(sites, maps, size, false);
    }

    // Cell ids at a larger scale (160², 144 polyline and point sites): identical except at ties.
    void cellIdsAtScale() {
        const int n = 160;
        for (bool point : {false, true}) {
            const SiteSet sites = makeSites(12, 6, 77, {0.61f, 0.27f}, point ? 0 : 7);
            const CrackMaps maps = computeVoronoiCracks(sites, paramsFor(n, point));
            int mismatch = 0;
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    const Nearest r = bruteNearest(sites, x + 0.5, y + 0.5, n, point);
                    if (r.d2 - r.d1 < 1e-3) continue;
                    if (maps.cellId.at(x, y) != float(sites.sites()[r.index].id)) ++mismatch;
                }
            QCOMPARE(mismatch, 0);
        }
    }

    // Point-site mode equals Worley F1 cells (nearest centroid, brute force).
    void pointSitesAreWorleyCells() {
        const int n = 64;
        const SiteSet sites = makeSites(5, 6, 11, {0.1f, 0.6f});
        const CrackMaps maps = computeVoronoiCracks(sites, paramsFor(n, true));
        int mismatch = 0, polylineDiffers = 0;
        const CrackMaps poly = computeVoronoiCracks(sites, paramsFor(n, false));
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                double best = 1e300, second = 1e300;
                int index = -1;
                for (int i = 0; i < int(sites.size()); ++i) {
                    const glm::vec2 c = sites.sites()[i].centroid();
                    double dx = std::abs(c.x * n - (x + 0.5)), dy = std::abs(c.y * n - (y + 0.5));
                    dx = std::min(dx, n - dx);
                    dy = std::min(dy, n - dy);
                    const double d = std::hypot(dx, dy);
                    if (d < best) second = best, best = d, index = i;
                    else second = std::min(second, d);
                }
                if (second - best < 1e-3) continue;
                if (maps.cellId.at(x, y) != float(sites.sites()[index].id)) ++mismatch;
                if (poly.cellId.at(x, y) != maps.cellId.at(x, y)) ++polylineDiffers;
            }
        QCOMPARE(mismatch, 0);
        QVERIFY(polylineDiffers > n * n / 50);  // the polylines really change the cells
    }

    // The height is continuous across the wrap-around edges: the largest difference across the
    // seam is no larger than the largest difference between interior neighbours.
    void heightTiles() {
        const int n = 96;
        const SiteSet sites = makeSites(7, 6, 21, {0.5f, 0.5f});
        const Image h = computeVoronoiCracks(sites, paramsFor(n)).height;
        float interior = 0.0f, seam = 0.0f;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x + 1 < n; ++x) {
                interior = std::max({interior, std::abs(h.at(x + 1, y) - h.at(x, y)),
                                     std::abs(h.at(y, x + 1) - h.at(y, x))});
            }
        for (int i = 0; i < n; ++i)
            seam = std::max({seam, std::abs(h.at(0, i) - h.at(n - 1, i)),
                             std::abs(h.at(i, 0) - h.at(i, n - 1))});
        QVERIFY(interior > 0.0f);
        QVERIFY2(seam <= interior, qPrintable(QString("seam %1 interior %2").arg(seam).arg(interior)));
    }

    // Depth rule: three point sites on one row make vertical strip cells; the crack between the
    // close pair (centres 0.15 apart) is shallower than between the distant pair (0.35 apart),
    // by the documented factor.
    void crackDepthFollowsCentreDistance() {
        const int n = 128;
        std::vector<Site> s(3);
        s[0].id = 1;
        s[0].vertices = {{0.25f, 0.5f}};
        s[1].id = 2;
        s[1].vertices = {{0.40f, 0.5f}};
        s[2].id = 3;
        s[2].vertices = {{0.75f, 0.5f}};
        const SiteSet sites(std::move(s));
        CrackParams p = paramsFor(n);
        p.depthVariation = 1.0f;
        p.bulge = 0.0f;
        const CrackMaps maps = computeVoronoiCracks(sites, p);
        auto minHeightNear = [&](float u) {
            float m = 0.0f;
            for (int x = int(u * n) - 3; x <= int(u * n) + 3; ++x)
                m = std::min(m, maps.height.at(wrapIndex(x, n), n / 2));
            return m;
        };
        const float close = -minHeightNear(0.325f), distant = -minHeightNear(0.575f);
        QVERIFY(close > 0.0f);
        QVERIFY(distant > 1.5f * close);
        // F = r² / s² with s = n / sqrt(3): the depth ratio is (0.35 / 0.15)².
        const float spacing = float(n) / std::sqrt(3.0f);
        const float h0 = p.crackWidth * spacing * 0.5f;
        const float fClose = crackDepthFactor(0.15f * n, spacing, 1.0f, 1.0f, 1.0f);
        const float fDistant = crackDepthFactor(0.35f * n, spacing, 1.0f, 1.0f, 1.0f);
        QVERIFY(std::abs(close - p.depth * h0 * fClose) < 0.1f * p.depth * h0 * fClose);
        QVERIFY(std::abs(distant - p.depth * h0 * fDistant) < 0.1f * p.depth * h0 * fDistant);
        // Cells are vertical strips: the distance to the crack is |x − border| exactly.
        for (int x = 0; x < n; ++x) {
            const float cx = x + 0.5f;
            const float borders[] = {0.325f * n, 0.575f * n, 0.0f, float(n)};
            float d = 1e9f;
            for (float b : borders) d = std::min(d, std::abs(cx - b));
            QVERIFY(std::abs(maps.crackDistance.at(x, 17) - d) < 0.05f);
        }
    }

    // Occlusion lies in [0,1], is 1 far from cracks and darker in deeper cracks.
    void occlusion() {
        const int n = 128;
        std::vector<Site> s(3);
        s[0].vertices = {{0.25f, 0.5f}};
        s[1].id = 1;
        s[1].vertices = {{0.40f, 0.5f}};
        s[2].id = 2;
        s[2].vertices = {{0.75f, 0.5f}};
        CrackParams p = paramsFor(n);
        p.depthVariation = 1.0f;
        const CrackMaps maps = computeVoronoiCracks(SiteSet(std::move(s)), p);
        const Image& o = maps.occlusion;
        for (size_t i = 0; i < o.pixelCount(); ++i) {
            QVERIFY(o.pixels()[i] >= 0.0f && o.pixels()[i] <= 1.0f);
            if (maps.crackDistance.pixels()[i] > 20.0f) QVERIFY(o.pixels()[i] > 0.999f);
        }
        auto darkest = [&](float u) {
            float m = 1.0f;
            for (int x = int(u * n) - 3; x <= int(u * n) + 3; ++x) m = std::min(m, o.at(x, 40));
            return m;
        };
        QVERIFY(darkest(0.575f) < darkest(0.325f));
        QVERIFY(darkest(0.325f) < 1.0f);

        const SiteSet many = makeSites(8, 6, 5, {0.2f, 0.3f});
        const CrackMaps m2 = computeVoronoiCracks(many, paramsFor(128));
        float lo = 1.0f, hi = 0.0f;
        for (float v : m2.occlusion.pixels()) lo = std::min(lo, v), hi = std::max(hi, v);
        QVERIFY(lo >= 0.0f && lo < 0.8f && hi <= 1.0f);
    }

    // Weak sites (depth < 1): the cells are the multiplicatively weighted Voronoi diagram,
    // cell of s where d_s / w_s is least with w = min(depth, 1) / max; brute force, away from
    // ties. Depth 0 removes a site.
    void weightedCellsMatchBruteForce() {
        const int n = 96;
        SiteSet sites = makeSites(6, 5, 31, {0.2f, 0.7f}, 5);
        const float depths[] = {0.0f, 0.05f, 0.3f, 0.6f, 0.95f, 1.0f, 1.7f};
        for (size_t i = 0; i < sites.size(); ++i) sites.sites()[i].depth = depths[(i * 5) % 7];
        const CrackMaps maps = computeVoronoiCracks(sites, paramsFor(n));
        int mismatch = 0, weakTexels = 0;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                double best = 1e300, second = 1e300;
                int index = -1;
                for (int i = 0; i < int(sites.size()); ++i) {
                    const double w = std::min(1.0f, sites.sites()[i].depth);
                    if (!(w > 0.0)) continue;
                    const double d =
                        bruteSiteDistance(sites.sites()[i], x + 0.5, y + 0.5, n, false) / w;
                    if (d < best) second = best, best = d, index = i;
                    else second = std::min(second, d);
                }
                if (second - best < 1e-3) continue;
                if (sites.sites()[index].depth < 1.0f) ++weakTexels;
                if (maps.cellId.at(x, y) != float(sites.sites()[index].id)) ++mismatch;
            }
        QCOMPARE(mismatch, 0);
        QVERIFY(weakTexels > n * n / 20);  // the weak cells are there, only smaller
    }

    // Issue 7: a site fading in through its depth changes the heightfield continuously: at
    // depth 0 it equals the one without the site; the first step (0 → 0.01) changes it by under
    // 1 % of the height range (deepest crack to highest dome), and the mean change per step of
    // 0.01 stays below 0.1 % of the range. The largest per-texel change per step is bounded by
    // the raster, not by the step: when the growing (weighted) cell takes a texel that a full
    // crack passes, that crack's sampled end moves by a texel edge at once (measured up to
    // about a third of the range on one texel), so it is only checked to stay below half.
    void fadingInSiteIsContinuous() {
        const int n = 128;
        const SiteSet base = makeSites(6, 5, 41, {0.1f, 0.3f});
        const CrackMaps without = computeVoronoiCracks(base, paramsFor(n));
        auto [lo, hi] = std::minmax_element(without.height.pixels().begin(),
                                            without.height.pixels().end());
        const double range = *hi - *lo;
        // Sites inside cells, clear of the cracks (where morph.crack spawns them). One that
        // starts on a crack (e.g. at (0.71, 0.12)) takes crack texels at once: its first step
        // moves the crack's sampled end by a texel edge, like any later step.
        for (glm::vec2 at : {glm::vec2(0.5139f, 0.7237f), glm::vec2(0.4107f, 0.5224f)}) {
            SiteSet sites = base;
            Site extra;
            extra.id = 999;
            extra.vertices = {at, at + glm::vec2(0.03f, 0.01f), at + glm::vec2(0.05f, 0.03f)};
            sites.sites().push_back(extra);
            sites.sites().back().depth = 0.0f;
            Image previous = computeVoronoiCracks(sites, paramsFor(n)).height;
            double atZero = 0.0;
            for (size_t i = 0; i < previous.pixels().size(); ++i)
                atZero = std::max(atZero, double(std::abs(previous.pixels()[i] -
                                                          without.height.pixels()[i])));
            QVERIFY2(atZero <= 1e-5, qPrintable(QString("depth 0 differs by %1").arg(atZero)));
            double maxStep = 0.0, meanStep = 0.0, firstStep = 0.0;
            for (int step = 1; step <= 100; ++step) {
                sites.sites().back().depth = float(step) / 100.0f;
                Image h = computeVoronoiCracks(sites, paramsFor(n)).height;
                double m = 0.0, sum = 0.0;
                for (size_t i = 0; i < h.pixels().size(); ++i) {
                    const double e = std::abs(h.pixels()[i] - previous.pixels()[i]);
                    m = std::max(m, e);
                    sum += e;
                }
                if (step == 1) firstStep = m;
                maxStep = std::max(maxStep, m);
                meanStep = std::max(meanStep, sum / double(h.pixels().size()));
                previous = std::move(h);
            }
            qInfo("site at (%.2f, %.2f), height range %.2f: change per 0.01 of depth: first step "
                  "%.4f, largest %.3f, largest mean %.5f", at.x, at.y, range, firstStep, maxStep,
                  meanStep);
            QVERIFY(firstStep < 0.01 * range);
            QVERIFY(meanStep < 0.001 * range);
            QVERIFY(maxStep < 0.5 * range);
        }
    }

    // Bit-identical results for 1 and 2 threads (all five outputs), with and without weak sites.
    void deterministicAcrossThreadCounts() {
        const SiteSet sites = makeSites(12, 6, 9, {0.3f, 0.1f}, 5);
        const int before = threadCount();
        setThreadCount(1);
        const CrackMaps a = computeVoronoiCracks(sites, paramsFor(200));
        setThreadCount(2);
        const CrackMaps b = computeVoronoiCracks(sites, paramsFor(200));
        setThreadCount(before);
        QVERIFY(a.height == b.height);
        QVERIFY(a.cellId == b.cellId);
        QVERIFY(a.crackDistance == b.crackDistance);
        QVERIFY(a.crackMask == b.crackMask);
        QVERIFY(a.occlusion == b.occlusion);
        // Also with weak sites (grown one by one, weak cracks accumulated per texel).
        SiteSet weak = sites;
        for (size_t i = 0; i < weak.size(); i += 3)
            weak.sites()[i].depth = 0.1f + 0.08f * float(i % 10);
        setThreadCount(1);
        const CrackMaps c = computeVoronoiCracks(weak, paramsFor(200));
        setThreadCount(2);
        const CrackMaps d = computeVoronoiCracks(weak, paramsFor(200));
        setThreadCount(before);
        QVERIFY(c.height == d.height && c.cellId == d.cellId && c.occlusion == d.occlusion);
        QVERIFY(c.crackDistance == d.crackDistance && c.crackMask == d.crackMask);
        QVERIFY(!(c.height == a.height));
    }

    // Mask: 1 on the border, 0 in cell interiors, in [0,1] everywhere.
    void maskCoversCracks() {
        const CrackMaps m = computeVoronoiCracks(makeSites(6, 6, 4, {0.f, 0.f}), paramsFor(96));
        for (size_t i = 0; i < m.crackMask.pixelCount(); ++i) {
            const float v = m.crackMask.pixels()[i], d = m.crackDistance.pixels()[i];
            QVERIFY(v >= 0.0f && v <= 1.0f);
            if (d < 0.25f) QCOMPARE(v, 1.0f);
            if (d > 8.0f) QCOMPARE(v, 0.0f);
        }
    }

    void degenerateInputs() {
        const CrackMaps none = computeVoronoiCracks(SiteSet(), paramsFor(16));
        QCOMPARE(none.cellId.at(3, 3), -1.0f);
        QCOMPARE(none.occlusion.at(3, 3), 1.0f);
        std::vector<Site> one(1);
        one[0].id = 5;
        one[0].vertices = {{0.5f, 0.5f}, {0.6f, 0.55f}};
        const CrackMaps single = computeVoronoiCracks(SiteSet(one), paramsFor(32));
        QCOMPARE(single.cellId.at(0, 31), 5.0f);
        QCOMPARE(single.crackDistance.at(7, 7), 32.0f);  // no border at all
        std::vector<Site> bad(1);
        bad[0].id = 9;
        QVERIFY_THROWS_EXCEPTION(Error, computeVoronoiCracks(SiteSet(bad), paramsFor(16)));
        QVERIFY_THROWS_EXCEPTION(Error, computeVoronoiCracks(SiteSet(one), paramsFor(0)));
    }

    // The node through Graph + Evaluator: outputs match the algorithm; the working size is used
    // for resolution 0; a missing input is an error naming the node.
    void nodeThroughEvaluator() {
        NodeRegistry registry = builtinRegistry();
        QVERIFY(registry.find("crack.voronoi"));
        const SiteSet sites = makeSites(5, 6, 3, {0.f, 0.f});
        NodeDef source;
        source.type = "test.fixed_sites";
        source.label = "Fixed sites";
        source.outputs = {PortSpec{"sites", PortType::SiteSet, false, {}}};
        source.compute = [sites](ComputeContext& ctx) {
            ctx.setOutput("sites", std::make_shared<const SiteSet>(sites));
        };
        registry.add(source);

        Graph graph(registry);
        graph.settings().workingSize = 40;
        graph.addNode("test.fixed_sites", "src");
        graph.addNode("crack.voronoi", "cracks");
        ValueCache cache;
        {
            Evaluator eval(graph, cache);
            const NodeResult r = eval.evaluate("cracks");
            QVERIFY(!r.ok());
            QVERIFY2(r.error.find("cracks") != std::string::npos, r.error.c_str());
            QVERIFY2(r.error.find("sites") != std::string::npos, r.error.c_str());
        }
        graph.connect({"src", "sites"}, {"cracks", "sites"});
        graph.setParam("cracks", "depth", 3.0);
        Evaluator eval(graph, cache);
        auto height = dataAs<Image>(eval.evaluate(PortRef{"cracks", "height"}));
        auto ids = dataAs<Image>(eval.evaluate(PortRef{"cracks", "cell_id"}));
        QVERIFY(height && ids);
        QCOMPARE(height->width(), 40);
        CrackParams p = paramsFor(40);
        p.depth = 3.0f;
        const CrackMaps direct = computeVoronoiCracks(sites, p);
        QVERIFY(*height == direct.height);
        QVERIFY(*ids == direct.cellId);
        for (const char* port : {"crack_distance", "crack_mask", "occlusion"})
            QVERIFY(dataAs<Image>(eval.evaluate(PortRef{"cracks", port})));
    }
    // The documentation pictures (docs/images/crack_*.png, written when MG_WRITE_DOC_IMAGES is
    // set): 512², 400 polyline sites. Checks the pattern's value ranges either way.
    void leatherPattern() {
        const SiteSet sites = leatherSites(20, 7, 0.6f, 6);
        CrackParams p = paramsFor(512);
        const CrackMaps maps = computeVoronoiCracks(sites, p);
        auto [lo, hi] = std::minmax_element(maps.height.pixels().begin(), maps.height.pixels().end());
        QVERIFY(*lo < 0.0f && *hi > 0.0f);
        float coverage = 0.0f;
        for (float v : maps.crackMask.pixels()) coverage += v;
        coverage /= float(maps.crackMask.pixelCount());
        qInfo("mask coverage %.3f, height [%.2f, %.2f]", coverage, *lo, *hi);
        QVERIFY(coverage > 0.03f && coverage < 0.4f);
        if (!qEnvironmentVariableIsSet("MG_WRITE_DOC_IMAGES")) return;
        const std::string dir = std::string(MG_SOURCE_DIR) + "/docs/images/";
        writeImageFile(normalised(maps.height), dir + "crack_height.png");
        writeImageFile(falseColour(maps.cellId), dir + "crack_cell_id.png");
        writeImageFile(maps.crackMask, dir + "crack_mask.png");
        writeImageFile(maps.occlusion, dir + "crack_occlusion.png");
        CrackParams worley = p;
        worley.pointSites = true;
        worley.depthVariation = 0.0f;
        writeImageFile(normalised(computeVoronoiCracks(sites, worley).height),
                       dir + "crack_height_worley.png");
    }
};

QTEST_GUILESS_MAIN(TestCrackVoronoi)
#include "test_crack_voronoi.moc"

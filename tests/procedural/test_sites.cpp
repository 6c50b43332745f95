// Blue-noise polyline sites on the torus, their JSON and SVG files, and the site nodes
// (issue 3, items 2 and 4).
#include <QXmlStreamReader>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>
#include <numbers>

#include "graph/atomic_file.h"
#include "graph/evaluator.h"
#include "graph/graph.h"
#include "graph/parallel.h"
#include "nodes/procedural/density.h"
#include "nodes/procedural/site_file.h"
#include "nodes/procedural/site_svg.h"
#include "nodes/procedural/sites.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

float torusDistance(glm::vec2 a, glm::vec2 b) {
    float dx = a.x - b.x, dy = a.y - b.y;
    dx -= std::round(dx);
    dy -= std::round(dy);
    return std::sqrt(dx * dx + dy * dy);
}

// Brute-force minimum toroidal distance over all pairs.
float minimumSpacing(const std::vector<glm::vec2>& p) {
    float best = 2.0f;
    for (size_t i = 0; i < p.size(); ++i)
        for (size_t j = i + 1; j < p.size(); ++j) best = std::min(best, torusDistance(p[i], p[j]));
    return best;
}

// Mean principal-axis angle (degrees, in (-90, 90]) and mean anisotropy (1 − λmin/λmax)
// of the sites' vertex second moments.
struct AxisStats {
    double angleDeg = 0, anisotropy = 0;
};
AxisStats principalAxes(const SiteSet& sites) {
    double c2 = 0, s2 = 0, aniso = 0;
    int n = 0;
    for (const Site& s : sites.sites()) {
        if (s.vertices.size() < 2) continue;
        glm::dvec2 mean(0.0);
        for (auto v : s.vertices) mean += glm::dvec2(v);
        mean /= double(s.vertices.size());
        double sxx = 0, syy = 0, sxy = 0;
        for (auto v : s.vertices) {
            const glm::dvec2 d = glm::dvec2(v) - mean;
            sxx += d.x * d.x;
            syy += d.y * d.y;
            sxy += d.x * d.y;
        }
        const double theta2 = std::atan2(2 * sxy, sxx - syy);
        c2 += std::cos(theta2);
        s2 += std::sin(theta2);
        const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
        const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
        const double l1 = tr / 2 + disc, l2 = tr / 2 - disc;
        aniso += l1 > 0 ? 1.0 - l2 / l1 : 0.0;
        ++n;
    }
    AxisStats a;
    a.angleDeg = 0.5 * std::atan2(s2, c2) * 180.0 / std::numbers::pi;
    a.anisotropy = aniso / std::max(n, 1);
    // Circular concentration of the doubled angles: 1 = all aligned, 0 = isotropic.
    return a;
}
double axisConcentration(const SiteSet& sites) {
    double c2 = 0, s2 = 0;
    int n = 0;
    for (const Site& s : sites.sites()) {
        if (s.vertices.size() < 2) continue;
        const glm::vec2 d = s.vertices.back() - s.vertices.front();
        const double a = 2.0 * std::atan2(d.y, d.x);
        c2 += std::cos(a);
        s2 += std::sin(a);
        ++n;
    }
    return std::hypot(c2, s2) / std::max(n, 1);
}

std::filesystem::path tempDir() {
    auto dir =
        std::filesystem::temp_directory_path() / ("mg_test_sites_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace

class TestSites : public QObject {
    Q_OBJECT

private slots:
    void cleanup() { setThreadCount(2); }
    void cleanupTestCase() { std::filesystem::remove_all(tempDir()); }

    void exactCountInsideTheTile() {
        for (int n : {0, 1, 7, 300, 1000}) {
            const auto p = blueNoiseSamples(n, nullptr, 5);
            QCOMPARE(int(p.size()), n);
            for (auto v : p) QVERIFY(v.x >= 0.0f && v.x < 1.0f && v.y >= 0.0f && v.y < 1.0f);
        }
        QVERIFY_THROWS_EXCEPTION(Error, blueNoiseSamples(-1, nullptr, 5));
    }

    void uniformSpacingIsBlueNoise() {
        // Documented: minimum toroidal spacing ≥ 0.65 · hexagonal spacing for a uniform density.
        for (uint64_t seed : {1ull, 2ull, 3ull}) {
            for (int n : {200, 1000}) {
                const auto p = blueNoiseSamples(n, nullptr, seed);
                const float spacing = minimumSpacing(p), hex = hexagonalSpacing(n);
                QVERIFY2(spacing >= 0.65f * hex,
                         qPrintable(QString("n=%1 seed=%2: min spacing %3 = %4 of hexagonal")
                                        .arg(n)
                                        .arg(seed)
                                        .arg(spacing)
                                        .arg(spacing / hex)));
            }
        }
        // Control: plain uniform random points are far closer (the test can fail).
        std::vector<glm::vec2> white;
        uint64_t s = 99;
        for (int i = 0; i < 1000; ++i) {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            const float u = float(s >> 40) * 0x1.0p-24f;
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            white.push_back({u, float(s >> 40) * 0x1.0p-24f});
        }
        QVERIFY(minimumSpacing(white) < 0.2f * hexagonalSpacing(1000));
    }

    void spacingHoldsAcrossTheWrap() {
        // Points near opposite borders are neighbours on the torus: no pair closer than the
        // bound even when measured through the seam.
        const auto p = blueNoiseSamples(500, nullptr, 17);
        int nearBorder = 0;
        for (auto v : p) nearBorder += v.x < 0.02f || v.x > 0.98f;
        QVERIFY(nearBorder > 5);
        QVERIFY(minimumSpacing(p) >= 0.65f * hexagonalSpacing(500));
    }

    void followsTheDensity() {
        // Density 1 on the left half, 0.25 on the right: site counts per half in ratio 4 ± 15 %.
        Image density = Image::single(64, 32, "density", 1.0f);
        for (int y = 0; y < 32; ++y)
            for (int x = 32; x < 64; ++x) density.at(x, y) = 0.25f;
        for (uint64_t seed : {1ull, 2ull}) {
            for (int n : {500, 2000}) {
                const auto p = blueNoiseSamples(n, &density, seed);
                QCOMPARE(int(p.size()), n);
                int left = 0;
                for (auto v : p) left += v.x < 0.5f;
                const double ratio = double(left) / double(n - left);
                QVERIFY2(std::abs(ratio / 4.0 - 1.0) <= 0.15,
                         qPrintable(QString("n=%1 ratio %2").arg(n).arg(ratio)));
            }
        }
        // Zero density: no sites there at all.
        Image half = Image::single(16, 16, "density", 0.0f);
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 8; ++x) half.at(x, y) = 1.0f;
        for (auto v : blueNoiseSamples(300, &half, 4)) QVERIFY(v.x < 0.5f);
        // All-zero density falls back to uniform (documented).
        const Image zero = Image::single(8, 8, "density", 0.0f);
        QVERIFY(blueNoiseSamples(100, &zero, 4) == blueNoiseSamples(100, nullptr, 4));
    }

    void deterministicAcrossThreadsAndSeeds() {
        PerlinDensityParams dp;
        const Image density = perlinDensity(128, 128, dp, 3);
        PolylineSiteParams p;
        p.count = 3000;
        setThreadCount(1);
        const SiteSet one = generatePolylineSites(p, &density, 42);
        setThreadCount(2);
        const SiteSet two = generatePolylineSites(p, &density, 42);
        QVERIFY(one == two);
        const SiteSet other = generatePolylineSites(p, &density, 43);
        QCOMPARE(other.size(), one.size());
        int same = 0;
        for (size_t i = 0; i < one.size(); ++i) same += one.sites()[i] == other.sites()[i];
        QCOMPARE(same, 0);
        for (size_t i = 0; i < one.size(); ++i) QCOMPARE(one.sites()[i].id, int(i) + 1);
    }

    void centresAreTheBlueNoiseSamples() {
        PolylineSiteParams p;
        p.count = 200;
        p.length = 0.05f;
        const SiteSet sites = generatePolylineSites(p, nullptr, 8);
        const auto centres = blueNoiseSamples(200, nullptr, 8);
        for (size_t i = 0; i < centres.size(); ++i) {
            const Site& s = sites.sites()[i];
            QCOMPARE(int(s.vertices.size()), 4);
            QVERIFY(torusDistance(s.centroid(), centres[i]) < 1e-5f);
            // Unwrapped: consecutive vertices are close even across the border.
            for (size_t k = 1; k < s.vertices.size(); ++k)
                QVERIFY(glm::length(s.vertices[k] - s.vertices[k - 1]) < 0.1f);
            // Polyline length within [L(1−v), L(1+v)].
            float len = 0;
            for (size_t k = 1; k < s.vertices.size(); ++k)
                len += glm::length(s.vertices[k] - s.vertices[k - 1]);
            QVERIFY(len >= 0.05f * 0.7f - 1e-5f && len <= 0.05f * 1.3f + 1e-5f);
        }
        p.vertices = 1;
        const SiteSet points = generatePolylineSites(p, nullptr, 8);
        for (const Site& s : points.sites()) QCOMPARE(int(s.vertices.size()), 1);
        p.vertices = 5;
        p.length = 0.0f;
        const SiteSet zeroLength = generatePolylineSites(p, nullptr, 8);
        for (const Site& s : zeroLength.sites()) QCOMPARE(int(s.vertices.size()), 1);
    }

    void orientationRotatesThePrincipalAxis() {
        PolylineSiteParams p;
        p.count = 400;
        p.length = 0.04f;
        p.orientationSpreadDeg = 20.0f;
        p.regularity = 0.3f;
        for (float angle : {0.0f, 30.0f, 75.0f, -45.0f, 120.0f}) {
            p.orientationDeg = angle;
            const AxisStats a = principalAxes(generatePolylineSites(p, nullptr, 2));
            double expected = std::fmod(angle + 90.0 + 360.0, 180.0) - 90.0;  // axis in (-90, 90]
            double diff = std::abs(a.angleDeg - expected);
            diff = std::min(diff, 180.0 - diff);
            QVERIFY2(diff < 3.0,
                     qPrintable(QString("orientation %1 -> axis %2").arg(angle).arg(a.angleDeg)));
        }
    }

    void spreadControlsAnisotropy() {
        PolylineSiteParams p;
        p.count = 400;
        p.length = 0.04f;
        p.regularity = 1.0f;
        p.orientationSpreadDeg = 0.0f;
        const double aligned = axisConcentration(generatePolylineSites(p, nullptr, 3));
        p.orientationSpreadDeg = 45.0f;
        const double medium = axisConcentration(generatePolylineSites(p, nullptr, 3));
        p.orientationSpreadDeg = 90.0f;
        const double isotropic = axisConcentration(generatePolylineSites(p, nullptr, 3));
        QVERIFY(aligned > 0.999);
        // Uniform in ±45°: E[cos 2θ] = sin(π/2)/(π/2) ≈ 0.64; ±90°: 0 (sampling noise ~ 0.05).
        QVERIFY2(std::abs(medium - 2.0 / std::numbers::pi) < 0.08,
                 qPrintable(QString::number(medium)));
        QVERIFY2(isotropic < 0.12, qPrintable(QString::number(isotropic)));
    }

    void regularityStraightens() {
        PolylineSiteParams p;
        p.count = 200;
        p.length = 0.06f;
        p.vertices = 6;
        p.regularity = 1.0f;
        auto maxDeviation = [](const SiteSet& s) {
            // Largest distance of a vertex from the chord, relative to the chord length.
            double worst = 0;
            for (const Site& site : s.sites()) {
                const glm::dvec2 a(site.vertices.front()), b(site.vertices.back());
                const glm::dvec2 d = b - a;
                const double L = glm::length(d);
                for (auto v : site.vertices) {
                    const glm::dvec2 r = glm::dvec2(v) - a;
                    worst = std::max(worst, std::abs(r.x * d.y - r.y * d.x) / (L * L));
                }
            }
            return worst;
        };
        QVERIFY(maxDeviation(generatePolylineSites(p, nullptr, 6)) < 1e-4);
        p.regularity = 0.0f;
        QVERIFY(maxDeviation(generatePolylineSites(p, nullptr, 6)) > 0.05);
    }

    void invalidParametersAreErrors() {
        PolylineSiteParams p;
        p.orientationSpreadDeg = 120.0f;
        QVERIFY_THROWS_EXCEPTION(Error, generatePolylineSites(p, nullptr, 1));
        p = {};
        p.vertices = 0;
        QVERIFY_THROWS_EXCEPTION(Error, generatePolylineSites(p, nullptr, 1));
        p = {};
        const Image empty;
        QVERIFY_THROWS_EXCEPTION(Error, generatePolylineSites(p, &empty, 1));
    }

    void jsonRoundTripIsExact() {
        PolylineSiteParams p;
        p.count = 150;
        SiteSet sites = generatePolylineSites(p, nullptr, 12);
        sites.sites()[3].depth = 0.37f;
        const auto path = (tempDir() / "round.json").string();
        writeSiteSetJson(sites, path);
        const SiteSet back = readSiteSetJson(path);
        QVERIFY(back == sites);
        QCOMPARE(back.contentHash(), sites.contentHash());
    }

    void malformedJsonNamesThePath() {
        auto message = [](const std::string& json) -> std::string {
            try {
                siteSetFromJson(json, "f.json");
            } catch (const Error& e) {
                return e.what();
            }
            return "no error";
        };
        QCOMPARE(
            message(
                R"({"sites": [{"id": 1, "vertices": [[0.1, 0.2]]}, {"id": 2, "vertices": [[0.1]]}]})"),
            std::string("f.json: sites[1].vertices[0]: expected [u, v] numbers"));
        QCOMPARE(message(R"({"sites": [{"id": "x", "vertices": [[0.1, 0.2]]}]})"),
                 std::string("f.json: sites[0].id: expected an integer"));
        QCOMPARE(
            message(
                R"({"sites": [{"id": 1, "vertices": [[0, 0]]}, {"id": 1, "vertices": [[0, 0]]}]})"),
            std::string("f.json: sites[1].id: duplicate id 1"));
        QCOMPARE(message(R"({"sites": [{"id": 1, "vertices": []}]})"),
                 std::string("f.json: sites[0].vertices: expected a non-empty array of [u, v]"));
        QCOMPARE(message(R"({"sites": [{"id": 1, "vertices": [[0, 0]], "depth": "deep"}]})"),
                 std::string("f.json: sites[0].depth: expected a number"));
        QCOMPARE(message(R"({"nosites": 1})"), std::string("f.json: sites: expected an array"));
        QVERIFY(message("{\"sites\": [").find("malformed JSON") != std::string::npos);
    }

    void svgIsWellFormedWithOnePolylinePerSite() {
        PolylineSiteParams p;
        p.count = 120;
        p.length = 0.08f;
        const SiteSet sites = generatePolylineSites(p, nullptr, 21);
        // A small cell-id map: two vertical stripes → cracks at x = 0 (wrap), 4, 8.
        Image ids = Image::single(8, 4, "cell_id", 1.0f);
        for (int y = 0; y < 4; ++y)
            for (int x = 4; x < 8; ++x) ids.at(x, y) = 2.0f;
        const std::string svg = siteSetToSvg(sites, 512, &ids);
        QXmlStreamReader xml(QByteArray::fromStdString(svg));
        int polylines = 0, uses = 0, paths = 0;
        QString crackD;
        while (!xml.atEnd()) {
            if (xml.readNext() != QXmlStreamReader::StartElement) continue;
            if (xml.name() == u"polyline") {
                ++polylines;
                const QStringList pts = xml.attributes().value("points").toString().split(' ');
                QVERIFY(pts.size() >= 2);
            }
            if (xml.name() == u"use") ++uses;
            if (xml.name() == u"path") {
                ++paths;
                crackD = xml.attributes().value("d").toString();
            }
        }
        QVERIFY2(!xml.hasError(), qPrintable(xml.errorString()));
        QCOMPARE(polylines, int(sites.size()));
        QVERIFY(uses > 0);  // some polylines of length 0.08 cross the border
        QCOMPARE(paths, 1);
        // Vertical edges at texel x = 4 and x = 8 (wrap, also drawn at 0), 64 px per texel.
        QCOMPARE(crackD, QString("M256,0L256,512M512,0L512,512M0,0L0,512"));

        const auto path = (tempDir() / "sites.svg").string();
        writeSiteSetSvg(sites, path, 256);
        QCOMPARE(readFile(path), siteSetToSvg(sites, 256));
        QCOMPARE(siteSvgPathFor("out/a_b.json"), std::string("out/a_b.svg"));
    }

    void nodesEvaluateThroughTheGraph() {
        const NodeRegistry& reg = builtinRegistry();
        QVERIFY(reg.find("io.sites_write")->isOutput);
        Graph g(reg);
        g.addNode("density.perlin", "D");
        g.setParam("D", "size", 64LL);
        g.addNode("sites.polyline", "S");
        g.setParam("S", "count", 250LL);
        g.connect({"D", "density"}, {"S", "density"});
        g.addNode("io.sites_write", "W");
        g.connect({"S", "sites"}, {"W", "sites"});
        ValueCache cache;
        Evaluator eval(g, cache);
        const auto sites = dataAs<SiteSet>(eval.evaluate(PortRef{"W", "sites"}));
        QVERIFY(sites);
        QCOMPARE(int(sites->size()), 250);
        const auto path = (tempDir() / "node.json").string();
        writeSiteSetJson(*sites, path);
        Graph r(reg);
        r.addNode("io.sites_read", "R");
        r.setParam("R", "file", path);
        ValueCache cache2;
        Evaluator eval2(r, cache2);
        const auto back = dataAs<SiteSet>(eval2.evaluate(PortRef{"R", "sites"}));
        QVERIFY(back && *back == *sites);
    }
};

QTEST_GUILESS_MAIN(TestSites)
#include "test_sites.moc"

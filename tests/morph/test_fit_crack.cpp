// fit.crack: RDP and the watershed on hand-made reliefs, then fitting procedural crack
// heightfields with known sites (fine, coarse, anisotropic): the site count within 10 % and
// the regenerated crack mask's dilated IoU ≥ 0.7. With MG_MORPH_DOC_DIR set it also writes the
// Fig. 9-style pictures of docs/results.md there.
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "graph/cache.h"
#include "graph/evaluator.h"
#include "graph/graph.h"
#include "graph/parallel.h"
#include "nodes/io/image_file.h"
#include "nodes/morph/fit_crack.h"
#include "nodes/morph/watershed.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/sites.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

struct FitCase {
    const char* name;
    PolylineSiteParams sites;
    CrackParams cracks;
};

std::vector<FitCase> fitCases() {
    std::vector<FitCase> cases(3);
    cases[0].name = "fine";
    cases[0].sites.count = 400;
    cases[0].sites.length = 0.025f;
    cases[0].cracks.resolution = 512;
    cases[1].name = "coarse";
    cases[1].sites.count = 80;
    cases[1].sites.length = 0.06f;
    cases[1].sites.vertices = 5;
    cases[1].sites.regularity = 0.3f;
    cases[1].cracks.resolution = 512;
    cases[1].cracks.crackWidth = 0.08f;
    cases[2].name = "anisotropic";
    cases[2].sites.count = 200;
    cases[2].sites.length = 0.07f;
    cases[2].sites.orientationDeg = 30.0f;
    cases[2].sites.orientationSpreadDeg = 10.0f;
    cases[2].sites.regularity = 0.8f;
    cases[2].cracks.resolution = 512;
    return cases;
}

struct FitScore {
    int truth = 0, fitted = 0;
    double iou = 0.0, radius = 0.0;
};

// The dilation radius: the crack's full width at depth factor 1, in texels of the original.
FitScore score(const SiteSet& truth, const CrackMaps& original, const FitCrackResult& fit,
               const CrackParams& cp, CrackMaps* regeneratedOut = nullptr) {
    FitScore s;
    s.truth = int(truth.size());
    s.fitted = int(fit.sites.size());
    CrackMaps regenerated = computeVoronoiCracks(fit.sites, cp);
    s.radius = cp.crackWidth * float(cp.resolution) / std::sqrt(float(truth.size()));
    s.iou = dilatedMaskIoU(original.crackMask, regenerated.crackMask, float(s.radius));
    if (regeneratedOut) *regeneratedOut = std::move(regenerated);
    return s;
}

// Fig. 9 style: the height in grey, detected watershed lines in green (left); the regenerated
// crack mask in the same frame, original cracks in red beneath (right).
void writePictures(const std::string& dir, const std::string& name, const CrackMaps& original,
                   const FitCrackResult& fit, const CrackMaps& regenerated) {
    const int n = original.height.width();
    Image left(n, n, {"R", "G", "B"}), right(n, n, {"R", "G", "B"});
    const auto [lo, hi] = std::minmax_element(original.height.pixels().begin(),
                                              original.height.pixels().end());
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const float g = (original.height.at(x, y) - *lo) / std::max(1e-6f, *hi - *lo);
            const bool line = fit.cells.at(x, y) == 0.0f;
            left.at(x, y, 0) = line ? 0.1f : g;
            left.at(x, y, 1) = line ? 0.9f : g;
            left.at(x, y, 2) = line ? 0.1f : g;
            const float orig = original.crackMask.at(x, y), regen = regenerated.crackMask.at(x, y);
            right.at(x, y, 0) = 1.0f - 0.8f * regen;
            right.at(x, y, 1) = 1.0f - 0.8f * regen - 0.5f * orig * (1.0f - regen);
            right.at(x, y, 2) = 1.0f - 0.8f * regen - 0.5f * orig * (1.0f - regen);
        }
    ImageWriteOptions options;
    options.depth = ImageWriteOptions::Depth::U8;
    writeImageFile(left, dir + "/fit_" + name + "_detected.png", options);
    writeImageFile(right, dir + "/fit_" + name + "_regenerated.png", options);
}

}  // namespace

class TestFitCrack : public QObject {
    Q_OBJECT
private slots:
    void ramerDouglasPeucker() {
        const std::vector<glm::dvec2> line{{0, 0}, {1, 0.1}, {2, -0.1}, {3, 5}, {4, 6}, {5, 7}};
        const auto simplified = simplifyPolyline(line, 0.5);
        // Chord (0,0)–(5,7): (2,−0.1) is farthest (1.69) and stays; (1,0.1) is 0.15 from
        // (0,0)–(2,−0.1) and goes; (3,5) is 1.06 from (2,−0.1)–(5,7) and stays; (4,6) lies on
        // (3,5)–(5,7) and goes.
        QCOMPARE(simplified, (std::vector<glm::dvec2>{{0, 0}, {2, -0.1}, {3, 5}, {5, 7}}));
        QCOMPARE(simplifyPolyline(line, 100.0), (std::vector<glm::dvec2>{{0, 0}, {5, 7}}));
        // Tolerance 0 drops only the exactly collinear (4,6).
        QCOMPARE(simplifyPolyline(line, 0.0).size(), line.size() - 1);
    }

    // Four square basins on a 16×16 torus separated by a ridge cross (rows/columns 0 and 8),
    // each with noise minima shallower than the threshold.
    void watershedFindsBasinsAndIgnoresShallowMinima() {
        const int n = 16;
        std::vector<float> relief(n * n);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const bool ridge = x % 8 == 0 || y % 8 == 0;
                const float dx = float(x % 8) - 4.0f, dy = float(y % 8) - 4.0f;
                relief[y * n + x] = ridge ? 10.0f : 0.1f * (dx * dx + dy * dy) +
                                                    ((x * 7 + y * 3) % 5 == 0 ? -0.3f : 0.0f);
            }
        const WatershedLabels kept = watershedTorus(n, n, relief.data(), 1.0f);
        QCOMPARE(kept.count, 4);
        // The four quadrant interiors carry different labels; each interior is one label.
        for (int qy = 0; qy < 2; ++qy)
            for (int qx = 0; qx < 2; ++qx) {
                const int l = kept.label[(qy * 8 + 4) * n + qx * 8 + 4];
                for (int y = 1; y < 8; ++y)
                    for (int x = 1; x < 8; ++x) QCOMPARE(kept.label[(qy * 8 + y) * n + qx * 8 + x], l);
            }
        QVERIFY(kept.label[4 * n + 4] != kept.label[4 * n + 12]);
        QVERIFY(kept.label[4 * n + 4] != kept.label[12 * n + 4]);
        // Every noise minimum is a basin of its own without the dynamic threshold.
        QVERIFY(watershedTorus(n, n, relief.data(), 0.0f).count > 4);
        // Above the ridge height everything merges.
        QCOMPARE(watershedTorus(n, n, relief.data(), 100.0f).count, 1);
        const auto lines = watershedLines(n, n, kept.label);
        int lineCount = 0;
        for (auto l : lines) lineCount += l;
        QVERIFY(lineCount > 0 && lineCount < n * n / 2);
    }

    // A single straight segment site among a regular lattice of points: the longest part of its
    // cell's medial axis lies along the segment (the axis also runs a little way into the
    // cell's corners), and it spans the segment's length.
    void medialAxisFollowsASegmentSite() {
        std::vector<Site> sites;
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 4; ++i) {
                Site s;
                s.id = int(sites.size()) + 1;
                const glm::vec2 c((float(i) + 0.5f) / 4.0f, (float(j) + 0.5f) / 4.0f);
                if (i == 1 && j == 1) s.vertices = {c - glm::vec2(0.06f, 0.0f), c + glm::vec2(0.06f, 0.0f)};
                else s.vertices = {c};
                sites.push_back(s);
            }
        CrackParams cp;
        cp.resolution = 256;
        const CrackMaps maps = computeVoronoiCracks(SiteSet(sites), cp);
        const FitCrackResult fit = fitCrackSites(maps.height, {});
        QCOMPARE(int(fit.sites.size()), 16);
        // The fitted site in the segment's cell: horizontal, through the cell centre.
        const int label = int(fit.cells.at(96, 96));
        QVERIFY(label > 0);
        const Site& s = fit.sites.sites()[label - 1];
        QVERIFY(s.vertices.size() >= 2);
        // Centred on the segment, longer across than along y, with a horizontal middle piece
        // on the segment's line.
        const glm::vec2 front = s.vertices.front(), back = s.vertices.back();
        const glm::vec2 middle = 0.5f * (front + back);
        QVERIFY(std::abs(middle.x - 0.375f) < 0.01f && std::abs(middle.y - 0.375f) < 0.01f);
        QVERIFY(std::abs(front.x - back.x) > 0.1f);
        QVERIFY(std::abs(front.y - back.y) < std::abs(front.x - back.x));
        float onLine = 0.0f;
        for (size_t k = 0; k + 1 < s.vertices.size(); ++k) {
            const glm::vec2 a = s.vertices[k], b = s.vertices[k + 1];
            if (std::abs(a.y - 0.375f) < 0.01f && std::abs(b.y - 0.375f) < 0.01f)
                onLine += std::abs(b.x - a.x);
        }
        QVERIFY2(onLine > 0.03f, qPrintable(QString::number(onLine)));
        // A point site's square cell: a short axis through the cell centre.
        const Site& p = fit.sites.sites()[int(fit.cells.at(32, 32)) - 1];
        const glm::vec2 mid = 0.5f * (p.vertices.front() + p.vertices.back());
        QVERIFY(std::abs(mid.x - 0.125f) < 0.01f && std::abs(mid.y - 0.125f) < 0.01f);
    }

    void fitsProceduralCrackPatterns() {
        const char* docDir = std::getenv("MG_MORPH_DOC_DIR");
        for (const FitCase& c : fitCases()) {
            const SiteSet truth = generatePolylineSites(c.sites, nullptr, 42);
            const CrackMaps original = computeVoronoiCracks(truth, c.cracks);
            const FitCrackResult fit = fitCrackSites(original.height, {});
            CrackMaps regenerated;
            const FitScore s = score(truth, original, fit, c.cracks, &regenerated);
            qInfo("%s: %d sites, fitted %d (%.1f %%), dilated IoU %.3f (radius %.2f texels)",
                  c.name, s.truth, s.fitted, 100.0 * (s.fitted - s.truth) / s.truth, s.iou,
                  s.radius);
            QVERIFY2(std::abs(s.fitted - s.truth) <= 0.1 * s.truth, c.name);
            QVERIFY2(s.iou >= 0.7, c.name);
            if (docDir) writePictures(docDir, c.name, original, fit, regenerated);
        }
    }

    void deterministicAndTiling() {
        PolylineSiteParams sp;
        sp.count = 60;
        CrackParams cp;
        cp.resolution = 128;
        const CrackMaps maps = computeVoronoiCracks(generatePolylineSites(sp, nullptr, 3), cp);
        setThreadCount(1);
        const FitCrackResult one = fitCrackSites(maps.height, {});
        setThreadCount(2);
        const FitCrackResult two = fitCrackSites(maps.height, {});
        setThreadCount(0);
        QVERIFY(one.sites == two.sites);
        QVERIFY(one.cells == two.cells);
        // Shifting the tile by a whole number of texels shifts the cells: same count.
        Image shifted = maps.height;
        for (int y = 0; y < 128; ++y)
            for (int x = 0; x < 128; ++x) shifted.at(x, y) = maps.height.atWrapped(x + 50, y + 77);
        QCOMPARE(fitCrackSites(shifted, {}).sites.size(), one.sites.size());
    }

    void nodeThroughEvaluatorAndErrors() {
        Graph graph(builtinRegistry());
        graph.settings().workingSize = 128;
        graph.addNode("sites.polyline", "sites");
        graph.setParam("sites", "count", 50LL);
        graph.addNode("crack.voronoi", "crack");
        graph.addNode("fit.crack", "fit");
        graph.connect({"sites", "sites"}, {"crack", "sites"});
        graph.connect({"crack", "height"}, {"fit", "height"});
        ValueCache cache;
        Evaluator eval(graph, cache);
        auto fitted = dataAs<SiteSet>(eval.evaluate(PortRef{"fit", "sites"}));
        auto cells = dataAs<Image>(eval.evaluate(PortRef{"fit", "cells"}));
        auto height = dataAs<Image>(eval.evaluate(PortRef{"crack", "height"}));
        QVERIFY(fitted && cells && height);
        QVERIFY(fitCrackSites(*height, {}).sites == *fitted);
        QCOMPARE(cells->channelName(0), std::string("cell_id"));
        FitCrackParams bad;
        bad.coreFraction = 0.0f;
        QVERIFY_THROWS_EXCEPTION(Error, fitCrackSites(*height, bad));
        QVERIFY_THROWS_EXCEPTION(Error, fitCrackSites(Image(), {}));
    }
};

QTEST_APPLESS_MAIN(TestFitCrack)
#include "test_fit_crack.moc"

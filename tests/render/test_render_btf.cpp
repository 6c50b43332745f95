// render.btf: renders of a hand-made BtfData at sampled directions equal the stored values,
// in-between directions give the barycentric blend computed by hand, contact sheets are laid out
// as documented and their cells equal single renders; synthesized views, threads, node binding.
#include <QtTest>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "graph/coord_map.h"
#include "graph/evaluator.h"
#include "graph/parallel.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/btf/btf_data.h"
#include "nodes/register_all.h"
#include "nodes/render/render_btf.h"
#include "nodes/synthesis/synthesized_btf.h"

using namespace mg;

namespace {

constexpr int kW = 5, kH = 4;

// Values k/64 are exact in half precision; every (texel, light, view, channel) differs.
float storedValue(int x, int y, int l, int v, int c) {
    return float((x * 7 + y * 11 + l * 5 + v * 3 + c * 13) % 64) / 64.0f;
}

std::shared_ptr<BtfData> handMadeBtf() {
    auto btf = std::make_shared<BtfData>(kW, kH, smallSampling(), smallSampling());
    const int n = int(btf->lights().directions.size());
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (int v = 0; v < n; ++v)
                for (int l = 0; l < n; ++l)
                    btf->set(x, y, l, v,
                             {storedValue(x, y, l, v, 0), storedValue(x, y, l, v, 1),
                              storedValue(x, y, l, v, 2)});
    return btf;
}

// Index of the sampled direction (θ, φ) in the 13-direction set, found by angle.
int indexOf(const AngularSampling& s, double theta, double phi) {
    const glm::vec3 d = directionFromDegrees(theta, phi);
    for (size_t i = 0; i < s.directions.size(); ++i)
        if (glm::dot(s.directions[i], d) > 0.99999f) return int(i);
    return -1;
}

// The documented projection (angular_sampling.h): r = θ / 90°, (x, y) = r (cos φ, sin φ).
glm::dvec2 disk(double theta, double phi) {
    const double r = theta / 90.0, p = glm::radians(phi);
    return {r * std::cos(p), r * std::sin(p)};
}

// Barycentric coordinates of p in triangle (a, b, c), by Cramer's rule.
glm::dvec3 barycentric(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
    const double det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    const double wb = ((p.x - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y - a.y)) / det;
    const double wc = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / det;
    return {1.0 - wb - wc, wb, wc};
}

BtfRenderSettings unitSettings() {
    BtfRenderSettings s;
    s.intensity = 1.0f;
    s.exposure = 0.0f;
    return s;
}

bool sameImage(const Image& a, const Image& b) {
    return a == b;
}

}  // namespace

class TestRenderBtf : public QObject {
    Q_OBJECT
private slots:
    void sampledPairGivesStoredValues() {
        auto btf = handMadeBtf();
        const double angles[][4] = {{0, 0, 0, 0},      {30, 0, 0, 0},    {30, 120, 60, 240},
                                    {60, 300, 30, 60}, {60, 180, 60, 0}, {0, 0, 30, 300}};
        for (const auto& a : angles) {
            BtfRenderDirections d;
            d.lightTheta = float(a[0]), d.lightPhi = float(a[1]);
            d.viewTheta = float(a[2]), d.viewPhi = float(a[3]);
            const int l = indexOf(btf->lights(), a[0], a[1]);
            const int v = indexOf(btf->views(), a[2], a[3]);
            QVERIFY(l >= 0 && v >= 0);
            const Image img = renderBtf(*btf, d, unitSettings());
            QCOMPARE(img.width(), kW);
            QCOMPARE(img.height(), kH);
            QCOMPARE(img.channelNames(), (std::vector<std::string>{"R", "G", "B"}));
            for (int y = 0; y < kH; ++y)
                for (int x = 0; x < kW; ++x)
                    for (int c = 0; c < 3; ++c)
                        QCOMPARE(img.at(x, y, c), storedValue(x, y, l, v, c));
        }
    }

    void inBetweenLightIsBarycentricBlend() {
        // Light θ 20°, φ 30°: inside the triangle (normal, θ 30° φ 0°, θ 30° φ 60°) of the
        // fan around the pole; the view is sampled (θ 0).
        auto btf = handMadeBtf();
        const AngularSampling& s = btf->lights();
        const int i0 = indexOf(s, 0, 0), i1 = indexOf(s, 30, 0), i2 = indexOf(s, 30, 60);
        const glm::dvec3 w = barycentric(disk(20, 30), disk(0, 0), disk(30, 0), disk(30, 60));
        QVERIFY(w.x > 0 && w.y > 0 && w.z > 0);
        QVERIFY(std::abs(w.y - w.z) < 1e-12);  // symmetric about φ = 30°
        BtfRenderDirections d;
        d.lightTheta = 20, d.lightPhi = 30, d.viewTheta = 0, d.viewPhi = 0;
        const int v = indexOf(s, 0, 0);
        const Image img = renderBtf(*btf, d, unitSettings());
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x)
                for (int c = 0; c < 3; ++c) {
                    const double expected = w.x * storedValue(x, y, i0, v, c) +
                                            w.y * storedValue(x, y, i1, v, c) +
                                            w.z * storedValue(x, y, i2, v, c);
                    QVERIFY2(std::abs(img.at(x, y, c) - expected) < 2e-6,
                             qPrintable(QString("texel %1,%2 channel %3: %4 vs %5")
                                            .arg(x)
                                            .arg(y)
                                            .arg(c)
                                            .arg(img.at(x, y, c))
                                            .arg(expected)));
                }
    }

    void bothDirectionsBlendWithNineWeights() {
        // Light as above; view θ 45°, φ 0°: halfway along the radial edge between θ 30° and
        // θ 60° at φ 0° (weights 1/2, 1/2). 3 light × 2 view weights.
        auto btf = handMadeBtf();
        const AngularSampling& s = btf->lights();
        const int li[3] = {indexOf(s, 0, 0), indexOf(s, 30, 0), indexOf(s, 30, 60)};
        const glm::dvec3 lw = barycentric(disk(20, 30), disk(0, 0), disk(30, 0), disk(30, 60));
        const int vi[2] = {indexOf(s, 30, 0), indexOf(s, 60, 0)};
        const double vw[2] = {0.5, 0.5};
        BtfRenderDirections d;
        d.lightTheta = 20, d.lightPhi = 30, d.viewTheta = 45, d.viewPhi = 0;
        const Image img = renderBtf(*btf, d, unitSettings());
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x)
                for (int c = 0; c < 3; ++c) {
                    double expected = 0;
                    for (int j = 0; j < 2; ++j)
                        for (int i = 0; i < 3; ++i)
                            expected += lw[i] * vw[j] * storedValue(x, y, li[i], vi[j], c);
                    QVERIFY(std::abs(img.at(x, y, c) - expected) < 2e-6);
                }
        // The same as BtfInterpolator::sample, bit for bit.
        BtfInterpolator interp(*btf);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                const glm::vec3 ref = interp.sample(x, y, d.light(), d.view());
                QCOMPARE(img.at(x, y, 0), ref.x);
                QCOMPARE(img.at(x, y, 1), ref.y);
                QCOMPARE(img.at(x, y, 2), ref.z);
            }
    }

    void intensityAndExposureScale() {
        auto btf = handMadeBtf();
        BtfRenderDirections d;  // defaults: light 30°/0°, view 0°/0°, both sampled
        const Image unit = renderBtf(*btf, d, unitSettings());
        BtfRenderSettings s;
        s.intensity = 2.0f;
        s.exposure = 1.0f;
        QCOMPARE(s.scale(), 4.0f);
        const Image bright = renderBtf(*btf, d, s);
        for (size_t i = 0; i < unit.pixels().size(); ++i)
            QCOMPARE(bright.pixels()[i], 4.0f * unit.pixels()[i]);
        // Default settings: intensity π.
        const Image def = renderBtf(*btf, d);
        QVERIFY(std::abs(def.at(1, 1, 0) - float(M_PI) * unit.at(1, 1, 0)) < 1e-6f);
    }

    void viewElevationSheetCellsEqualSingleRenders() {
        auto btf = handMadeBtf();
        BtfRenderDirections base;
        base.lightTheta = 30, base.lightPhi = 60, base.viewPhi = 120;
        const ContactSheetLayout layout = contactSheetLayout(BtfContactSheet::ViewElevations, base);
        QCOMPARE(layout.columns, 4);
        QCOMPARE(layout.rows, 1);
        const float thetas[4] = {0, 30, 45, 60};
        for (int i = 0; i < 4; ++i) {
            QCOMPARE(layout.cells[i].viewTheta, thetas[i]);
            QCOMPARE(layout.cells[i].viewPhi, 120.0f);
            QCOMPARE(layout.cells[i].lightTheta, 30.0f);
            QCOMPARE(layout.cells[i].lightPhi, 60.0f);
        }
        const int sep = 3;
        const Image sheet = renderBtfContactSheet(*btf, layout, unitSettings(), sep, 0.75f);
        QCOMPARE(sheet.width(), 4 * kW + 3 * sep);
        QCOMPARE(sheet.height(), kH);
        checkSheet(*btf, sheet, layout, sep, 0.75f);
    }

    void lightAzimuthSheetIsThreeByTwo() {
        auto btf = handMadeBtf();
        BtfRenderDirections base;
        base.lightTheta = 60, base.lightPhi = 10, base.viewTheta = 30, base.viewPhi = 0;
        const ContactSheetLayout layout = contactSheetLayout(BtfContactSheet::LightAzimuths, base);
        QCOMPARE(layout.columns, 3);
        QCOMPARE(layout.rows, 2);
        for (int i = 0; i < 6; ++i) {
            QCOMPARE(layout.cells[i].lightPhi, 10.0f + 60.0f * i);
            QCOMPARE(layout.cells[i].lightTheta, 60.0f);
            QCOMPARE(layout.cells[i].viewTheta, 30.0f);
        }
        const int sep = 2;
        const Image sheet = renderBtfContactSheet(*btf, layout, unitSettings(), sep, 1.0f);
        QCOMPARE(sheet.width(), 3 * kW + 2 * sep);
        QCOMPARE(sheet.height(), 2 * kH + sep);
        checkSheet(*btf, sheet, layout, sep, 1.0f);
        // No separator: cells abut.
        const Image tight = renderBtfContactSheet(*btf, layout, unitSettings(), 0, 1.0f);
        QCOMPARE(tight.width(), 3 * kW);
        QCOMPARE(tight.height(), 2 * kH);
        checkSheet(*btf, tight, layout, 0, 1.0f);
    }

    void synthesizedViewRendersThroughItsCoordinates() {
        // Any Btf: a view through a coordinate map renders as the source render read through
        // the same map.
        auto btf = handMadeBtf();
        auto coords = std::make_shared<CoordMap>(3, 6, kW, kH);
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 3; ++x) {
                coords->u(x, y) = float((x * 2 + y) % kW);
                coords->v(x, y) = float((y * 3 + 1) % kH);
            }
        const SynthesizedBtf view(coords, btf);
        BtfRenderDirections d;
        d.lightTheta = 40, d.lightPhi = 75, d.viewTheta = 20, d.viewPhi = 200;
        const Image src = renderBtf(*btf, d, unitSettings());
        const Image out = renderBtf(view, d, unitSettings());
        QCOMPARE(out.width(), 3);
        QCOMPARE(out.height(), 6);
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 3; ++x)
                for (int c = 0; c < 3; ++c)
                    QCOMPARE(out.at(x, y, c),
                             src.at(int(coords->u(x, y)), int(coords->v(x, y)), c));
    }

    void deterministicAcrossThreads() {
        auto btf = std::make_shared<BtfData>(37, 29, smallSampling(), smallSampling());
        for (size_t i = 0; i < btf->values().size(); ++i)
            btf->values()[i] = half(float((i * 2654435761u) % 997) / 997.0f);
        BtfRenderDirections d;
        d.lightTheta = 51, d.lightPhi = 17, d.viewTheta = 33, d.viewPhi = 250;
        const int before = threadCount();
        setThreadCount(1);
        const Image one = renderBtf(*btf, d);
        setThreadCount(3);
        const Image two = renderBtf(*btf, d);
        setThreadCount(before);
        QVERIFY(sameImage(one, two));
    }

    void badAnglesAreErrors() {
        auto btf = handMadeBtf();
        BtfRenderDirections d;
        d.lightTheta = 95;
        QVERIFY_THROWS_EXCEPTION(Error, renderBtf(*btf, d));
        d.lightTheta = 30;
        d.viewTheta = -1;
        QVERIFY_THROWS_EXCEPTION(Error, renderBtf(*btf, d));
        ContactSheetLayout broken;
        broken.columns = 2;
        QVERIFY_THROWS_EXCEPTION(Error, renderBtfContactSheet(*btf, broken));
    }

    void nodeMatchesAlgorithm() {
        // height.constant → btf.acquire (flat Lambertian, 13 directions) → render.btf.
        Graph g(builtinRegistry());
        g.addNode("height.constant", "c");
        g.setParam("c", "size", 8ll);
        g.setParam("c", "value", 0.0);
        g.addNode("btf.acquire", "acq");
        g.setParam("acq", "brdf", std::string("lambert"));
        g.setParam("acq", "sampling", std::string("small"));
        g.connect({"c", "out"}, {"acq", "height"});
        g.addNode("render.btf", "single");
        g.connect({"acq", "btf"}, {"single", "btf"});
        g.addNode("render.btf", "sheet");
        g.setParam("sheet", "mode", std::string("view_elevations"));
        g.setParam("sheet", "separator", 1ll);
        g.connect({"acq", "btf"}, {"sheet", "btf"});
        ValueCache cache;
        Evaluator eval(g, cache);
        auto img = dataAs<Image>(eval.evaluate(PortRef{"single", "image"}));
        QVERIFY(img);
        QCOMPARE(img->width(), 8);
        // Flat white-ish Lambertian (albedo 0.8) stores 0.8/π · cos 30°; intensity π → 0.8 cos 30°.
        const float expected = 0.8f * std::cos(glm::radians(30.0f));
        QVERIFY2(std::abs(img->at(3, 5, 1) - expected) < 2e-3f,
                 qPrintable(QString::number(img->at(3, 5, 1))));
        auto btf = dataAs<Btf>(eval.evaluate(PortRef{"acq", "btf"}));
        QVERIFY(*img == renderBtf(*btf, BtfRenderDirections{}));
        auto sheet = dataAs<Image>(eval.evaluate(PortRef{"sheet", "image"}));
        QVERIFY(sheet);
        QCOMPARE(sheet->width(), 4 * 8 + 3);
        QCOMPARE(sheet->height(), 8);
        QCOMPARE(sheet->at(8, 0, 0), 1.0f);  // the first separator column

        Graph bad(builtinRegistry());
        bad.addNode("render.btf", "lonely");
        NodeResult r = Evaluator(bad, cache).evaluate("lonely");
        QVERIFY(!r.ok());
        QVERIFY(r.error.find("node 'lonely' (render.btf)") != std::string::npos);
    }

private:
    void checkSheet(const Btf& btf, const Image& sheet, const ContactSheetLayout& layout, int sep,
                    float sepValue) {
        const int w = btf.width(), h = btf.height();
        std::vector<int> owner(size_t(sheet.width()) * sheet.height(), -1);
        for (int i = 0; i < int(layout.cells.size()); ++i) {
            const Image cell = renderBtf(btf, layout.cells[i], unitSettings());
            const int x0 = (i % layout.columns) * (w + sep), y0 = (i / layout.columns) * (h + sep);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    owner[size_t(y0 + y) * sheet.width() + x0 + x] = i;
                    for (int c = 0; c < 3; ++c)
                        QCOMPARE(sheet.at(x0 + x, y0 + y, c), cell.at(x, y, c));
                }
        }
        for (int y = 0; y < sheet.height(); ++y)
            for (int x = 0; x < sheet.width(); ++x)
                if (owner[size_t(y) * sheet.width() + x] < 0)
                    for (int c = 0; c < 3; ++c) QCOMPARE(sheet.at(x, y, c), sepValue);
    }
};

QTEST_GUILESS_MAIN(TestRenderBtf)
#include "test_render_btf.moc"

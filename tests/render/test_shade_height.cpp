// render.height: analytic values on flat and sloped fields, tiling, determinism, node binding.
#include <QtTest>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "graph/evaluator.h"
#include "graph/parallel.h"
#include "nodes/register_all.h"
#include "nodes/render/shade_height.h"

using namespace mg;

class TestShadeHeight : public QObject {
    Q_OBJECT
private slots:
    void flatFieldIsAlbedoTimesCosinePlusAmbient() {
        Image flat = Image::single(8, 8, "height", 0.3f);
        HeightShading s;
        s.specular = 0.0f;
        s.lightElevation = 30.0f;
        Image out = shadeHeight(flat, s);
        const float expected = s.albedo.r * (s.ambient + std::sin(glm::radians(30.0f)));
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) QVERIFY(std::abs(out.at(x, y, 0) - expected) < 1e-6f);
        QCOMPARE(out.channelNames(), (std::vector<std::string>{"R", "G", "B"}));
    }

    void slopesFacingTheLightAreBrighter() {
        // One period of a sine along u, light from -u (azimuth 180°): the rising flank at x = 0
        // (normal tilted towards -u) faces the light and is lit more than the falling flank;
        // values match the central-difference normal.
        const int n = 32;
        Image h = Image::single(n, 4);
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < n; ++x) h.at(x, y) = std::sin(2.0f * float(M_PI) * x / n);
        HeightShading s;
        s.specular = 0.0f;
        s.ambient = 0.0f;
        s.lightAzimuth = 180.0f;
        s.lightElevation = 45.0f;
        s.depth = 3.0f;
        Image out = shadeHeight(h, s);
        const int rising = 0, falling = n / 2;  // slope +, slope -
        QVERIFY(out.at(rising, 1) > out.at(falling, 1));
        const float dx = 0.5f * s.depth * (h.at(1, 1) - h.at(n - 1, 1));
        const glm::vec3 normal = glm::normalize(glm::vec3(-dx, 0.0f, 1.0f));
        const glm::vec3 light(-std::cos(glm::radians(45.0f)), 0.0f, std::sin(glm::radians(45.0f)));
        const float expected = s.albedo.g * std::max(0.0f, glm::dot(normal, light));
        QVERIFY(std::abs(out.at(rising, 1, 1) - expected) < 1e-5f);
    }

    void previewTiles() {
        const int n = 24;
        Image h = Image::single(n, n);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x)
                h.at(x, y) = std::sin(2 * float(M_PI) * x / n) * std::cos(4 * float(M_PI) * y / n);
        Image out = shadeHeight(h, HeightShading{});
        float seam = 0.0f, interior = 0.0f;
        for (int y = 0; y < n; ++y) {
            seam = std::max(seam, std::abs(out.at(0, y) - out.at(n - 1, y)));
            for (int x = 0; x + 1 < n; ++x)
                interior = std::max(interior, std::abs(out.at(x + 1, y) - out.at(x, y)));
        }
        QVERIFY(seam <= interior * 1.0001f);
    }

    void deterministicAcrossThreads() {
        Image h = Image::single(96, 80);
        for (size_t i = 0; i < h.pixels().size(); ++i) h.pixels()[i] = float((i * 2654435761u) % 1000) / 1000.0f;
        setThreadCount(1);
        Image one = shadeHeight(h, HeightShading{});
        setThreadCount(2);
        Image two = shadeHeight(h, HeightShading{});
        QVERIFY(one == two);
    }

    void nodeMatchesAlgorithm() {
        Graph g(builtinRegistry());
        g.addNode("height.constant", "c");
        g.setParam("c", "size", 16ll);
        g.setParam("c", "value", 0.5);
        g.addNode("render.height", "shade");
        g.setParam("shade", "albedo", glm::dvec4(1, 1, 1, 1));
        g.setParam("shade", "specular", 0.0);
        g.connect({"c", "out"}, {"shade", "height"});
        ValueCache cache;
        auto img = dataAs<Image>(Evaluator(g, cache).evaluate(PortRef{"shade", "image"}));
        QCOMPARE(img->width(), 16);
        QVERIFY(std::abs(img->at(3, 3, 2) - (0.15f + std::sin(glm::radians(35.0f)))) < 1e-6f);
        Graph bad(builtinRegistry());
        bad.addNode("render.height", "lonely");
        NodeResult r = Evaluator(bad, cache).evaluate("lonely");
        QVERIFY(!r.ok());
        QVERIFY(r.error.find("node 'lonely' (render.height)") != std::string::npos);
    }
};

QTEST_GUILESS_MAIN(TestShadeHeight)
#include "test_shade_height.moc"

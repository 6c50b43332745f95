// The heightfield-edit node bindings through a Graph and the Evaluator: same results as the
// algorithms, errors naming the node, catalogue metadata, working-size use.
#include <QtTest>

#include "edit_test_util.h"
#include "graph/evaluator.h"
#include "nodes/edit/blend.h"
#include "nodes/edit/blur.h"
#include "nodes/edit/invert.h"
#include "nodes/edit/levels.h"
#include "nodes/edit/normalize.h"
#include "nodes/edit/transform.h"
#include "nodes/edit/warp.h"
#include "nodes/register_all.h"

using namespace mg;
using namespace edittest;

namespace {

const char* const kEditTypes[] = {"height.blur",      "height.levels", "height.invert",
                                  "height.blend",     "height.transform", "height.warp",
                                  "height.normalize", "height.constant"};

// The built-in catalogue plus a source of known tileable test images.
NodeRegistry makeRegistry() {
    NodeRegistry r = builtinRegistry();
    NodeDef d;
    d.type = "test.pattern";
    d.outputs = {{"out", PortType::Image, false, "A tileable test pattern."}};
    d.params = {ParamSpec::intParam("seed", 1), ParamSpec::intParam("width", 24, 1, 4096),
                ParamSpec::intParam("height", 20, 1, 4096),
                ParamSpec::intParam("channels", 1, 1, 8)};
    d.compute = [](ComputeContext& ctx) {
        ctx.setOutput("out", std::make_shared<const Image>(tileablePattern(
                                 int(ctx.getInt("width")), int(ctx.getInt("height")),
                                 int(ctx.getInt("channels")), uint32_t(ctx.getInt("seed")))));
    };
    r.add(d);
    return r;
}

}  // namespace

class TestEditNodes : public QObject {
    Q_OBJECT

    NodeRegistry registry = makeRegistry();

    Image evalImage(const Graph& g, const std::string& node) {
        ValueCache cache;
        Evaluator eval(g, cache);
        return *dataAs<Image>(eval.evaluate(PortRef{node, "out"}));
    }
    std::string evalError(const Graph& g, const std::string& node) {
        ValueCache cache;
        Evaluator eval(g, cache);
        const NodeResult r = eval.evaluate(node);
        return r.ok() ? std::string() : r.error;
    }
    // A graph with a 2-channel pattern "src" feeding a node "op" of `type`.
    Graph withSource(const std::string& type) {
        Graph g(registry);
        g.addNode("test.pattern", "src");
        g.setParam("src", "channels", 2LL);
        g.addNode(type, "op");
        g.connect({"src", "out"}, {"op", g.defOf("op").inputs.front().name});
        return g;
    }
    Image source() { return tileablePattern(24, 20, 2, 1); }

private slots:
    void catalogueDescribesEveryEditNode() {
        for (const char* type : kEditTypes) {
            const NodeDef* d = builtinRegistry().find(type);
            QVERIFY2(d, type);
            QCOMPARE(d->category, std::string("Heightfield edit"));
            QVERIFY(!d->label.empty() && d->label != d->type);
            QVERIFY(d->description.size() > 40);
            QVERIFY(d->output("out"));
            for (const ParamSpec& p : d->params) {
                QVERIFY2(!p.description.empty(), (std::string(type) + "." + p.name).c_str());
                QVERIFY2(p.label != p.name, (std::string(type) + "." + p.name).c_str());
                if (p.type == ParamType::Float || p.type == ParamType::Vec2)
                    QVERIFY2(p.softMin && p.softMax, (std::string(type) + "." + p.name).c_str());
            }
        }
        QCOMPARE(builtinRegistry().find("height.transform")->param("rotation")->hint, UiHint::Angle);
    }

    void blurNodeMatchesAlgorithm() {
        Graph g = withSource("height.blur");
        g.setParam("op", "radius", 2.5);
        QVERIFY(evalImage(g, "op") == gaussianBlur(source(), 2.5f));
        g.setParam("op", "radius", 0.0);
        QVERIFY(evalImage(g, "op") == source());
        QVERIFY_THROWS_EXCEPTION(Error, g.setParam("op", "radius", -1.0));
    }

    void levelsInvertNormalizeNodesMatchAlgorithms() {
        Graph g = withSource("height.levels");
        g.setParam("op", "in_low", 0.2);
        g.setParam("op", "in_high", 0.9);
        g.setParam("op", "out_low", 0.1);
        g.setParam("op", "gamma", 2.0);
        g.setParam("op", "clamp", false);
        QVERIFY(evalImage(g, "op") == levels(source(), {0.2f, 0.9f, 0.1f, 1.0f, 2.0f, false}));

        Graph gi = withSource("height.invert");
        gi.setParam("op", "pivot", 0.25);
        QVERIFY(evalImage(gi, "op") == invert(source(), 0.25f));

        Graph gn = withSource("height.normalize");
        gn.setParam("op", "low", -2.0);
        gn.setParam("op", "high", 5.0);
        QVERIFY(evalImage(gn, "op") == normalizeRange(source(), -2.0f, 5.0f));
    }

    void blendNodeMatchesAlgorithmWithAndWithoutMask() {
        Graph g = withSource("height.blend");
        g.addNode("test.pattern", "layer");
        g.setParam("layer", "seed", 2LL);
        g.addNode("test.pattern", "mask");
        g.setParam("mask", "seed", 3LL);
        g.connect({"layer", "out"}, {"op", "b"});
        g.setParam("op", "mode", std::string("overlay"));
        g.setParam("op", "opacity", 0.7);
        const Image b = tileablePattern(24, 20, 1, 2), m = tileablePattern(24, 20, 1, 3);
        BlendOptions o;
        o.mode = BlendMode::Overlay;
        o.opacity = 0.7f;
        QVERIFY(evalImage(g, "op") == blend(source(), b, nullptr, o));
        g.connect({"mask", "out"}, {"op", "mask"});
        QVERIFY(evalImage(g, "op") == blend(source(), b, &m, o));
    }

    void blendSizeMismatchNamesNodeAndSizes() {
        Graph g = withSource("height.blend");
        g.addNode("test.pattern", "small");
        g.setParam("small", "width", 8LL);
        g.setParam("small", "height", 8LL);
        g.connect({"small", "out"}, {"op", "b"});
        const QString err = QString::fromStdString(evalError(g, "op"));
        QVERIFY2(err.contains("'op'") && err.contains("height.blend") && err.contains("8x8") &&
                     err.contains("24x20"),
                 qPrintable(err));
        g.setParam("op", "resample", true);
        QVERIFY(evalError(g, "op").empty());
    }

    void missingInputsNameTheNode() {
        Graph g(registry);
        g.addNode("height.blur", "soft");
        QString err = QString::fromStdString(evalError(g, "soft"));
        QVERIFY2(err.contains("'soft'") && err.contains("'in'"), qPrintable(err));

        Graph gb = withSource("height.blend");  // b unconnected
        err = QString::fromStdString(evalError(gb, "op"));
        QVERIFY2(err.contains("'op'") && err.contains("'b'"), qPrintable(err));

        Graph gw = withSource("height.warp");  // mode field without a field
        err = QString::fromStdString(evalError(gw, "op"));
        QVERIFY2(err.contains("'op'") && err.contains("height.warp") && err.contains("'field'"),
                 qPrintable(err));
    }

    void transformNodeMatchesAlgorithm() {
        Graph g = withSource("height.transform");
        g.setParam("op", "scale", glm::dvec2(0.5, 0.8));
        g.setParam("op", "rotation", 17.0);
        g.setParam("op", "offset", glm::dvec2(0.1, -0.3));
        g.setParam("op", "keep_tiling", false);
        QVERIFY(evalImage(g, "op") == transformImage(source(), {{0.5, 0.8}, 17.0, {0.1, -0.3}, false}));
        g.setParam("op", "keep_tiling", true);
        QVERIFY(evalImage(g, "op") == transformImage(source(), {{0.5, 0.8}, 17.0, {0.1, -0.3}, true}));
    }

    void warpNodeMatchesAlgorithmInBothModes() {
        Graph g = withSource("height.warp");
        g.addNode("test.pattern", "field");
        g.setParam("field", "channels", 2LL);
        g.setParam("field", "seed", 4LL);
        g.connect({"field", "out"}, {"op", "field"});
        g.setParam("op", "amount", 0.03);
        const Image field = tileablePattern(24, 20, 2, 4);
        QVERIFY(evalImage(g, "op") == warpByField(source(), field, 0.03f));

        g.setParam("op", "mode", std::string("noise"));
        g.setParam("op", "noise_scale", 3LL);
        g.setParam("op", "octaves", 2LL);
        g.setParam("op", "seed", 11LL);
        g.settings().seed = 5;
        // The node's noise seed is the per-node seed the context derives (node seed + graph seed).
        const NodeDef& def = g.defOf("op");
        const ComputeContext ctx(def, "op", g.node("op").params, {}, g.settings(), CancelToken(), {});
        NoiseWarpParams p;
        p.periods = 3;
        p.octaves = 2;
        p.amount = 0.03f;
        p.seed = ctx.seed();
        const Image noiseWarped = evalImage(g, "op");
        QVERIFY(noiseWarped == warpByNoise(source(), p));
        g.settings().seed = 6;  // the graph seed changes the noise
        QVERIFY(maxAbsDiff(evalImage(g, "op"), noiseWarped) > 1e-3);
    }

    void constantNodeUsesWorkingSize() {
        Graph g(registry);
        g.addNode("height.constant", "c");
        g.setParam("c", "value", 0.75);
        g.settings().workingSize = 24;
        Image img = evalImage(g, "c");
        QCOMPARE(img.width(), 24);
        QCOMPARE(img.height(), 24);
        for (float v : img.pixels()) QCOMPARE(v, 0.75f);
        g.setParam("c", "size", 7LL);
        img = evalImage(g, "c");
        QCOMPARE(img.width(), 7);
        QCOMPARE(img.at(6, 6), 0.75f);
    }

    void chainedNodesStaySeamless() {
        // pattern → warp(noise) → transform(rotate) → blur → levels → blend with the source.
        Graph g(registry);
        g.addNode("test.pattern", "src");
        g.setParam("src", "width", 48LL);
        g.setParam("src", "height", 40LL);
        g.addNode("height.warp", "warp");
        g.setParam("warp", "mode", std::string("noise"));
        g.addNode("height.transform", "turn");
        g.setParam("turn", "rotation", 30.0);
        g.addNode("height.blur", "blur");
        g.addNode("height.levels", "lv");
        g.setParam("lv", "gamma", 1.7);
        g.addNode("height.blend", "mix");
        g.setParam("mix", "mode", std::string("screen"));
        g.connect({"src", "out"}, {"warp", "in"});
        g.connect({"warp", "out"}, {"turn", "in"});
        g.connect({"turn", "out"}, {"blur", "in"});
        g.connect({"blur", "out"}, {"lv", "in"});
        g.connect({"lv", "out"}, {"mix", "a"});
        g.connect({"src", "out"}, {"mix", "b"});
        const Image out = evalImage(g, "mix");
        QCOMPARE(out.width(), 48);
        QVERIFY(seamless(out, 2.0));
        checkThreadIndependent([&] { return evalImage(g, "mix"); });
    }
};

QTEST_GUILESS_MAIN(TestEditNodes)
#include "test_edit_nodes.moc"

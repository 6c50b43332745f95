// Graph edits: ids, parameters, connections refused with clear messages, exposure, outputs.
#include <QtTest>

#include "graph/graph.h"
#include "test_nodes.h"

using namespace mg;

static bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

#define QVERIFY_ERROR_CONTAINS(expr, text)                                                \
    do {                                                                                  \
        bool thrown = false;                                                              \
        try {                                                                             \
            expr;                                                                         \
        } catch (const mg::Error& e) {                                                    \
            thrown = true;                                                                \
            QVERIFY2(contains(e.what(), text), e.what());                                 \
        }                                                                                 \
        QVERIFY2(thrown, "expected an mg::Error containing: " text);                      \
    } while (0)

class TestGraphModel : public QObject {
    Q_OBJECT
    NodeRegistry registry = mgtest::makeTestRegistry();

private slots:
    void idsAreUniqueAndDerivedFromType() {
        Graph g(registry);
        QCOMPARE(g.addNode("test.scale"), std::string("scale"));
        QCOMPARE(g.addNode("test.scale"), std::string("scale2"));
        QCOMPARE(g.addNode("test.scale", "mine"), std::string("mine"));
        QVERIFY_ERROR_CONTAINS(g.addNode("test.scale", "mine"), "already exists");
        QVERIFY_ERROR_CONTAINS(g.addNode("test.scale", "has.dot"), "invalid node id");
        QVERIFY_ERROR_CONTAINS(g.addNode("no.such"), "unknown node type 'no.such'");
        QCOMPARE(g.nodes().size(), size_t(3));
    }

    void paramsStartAtDefaultsAndAreValidated() {
        Graph g(registry);
        g.addNode("test.scale", "s");
        QCOMPARE(std::get<double>(g.param("s", "factor")), 2.0);
        g.setParam("s", "factor", 7ll);  // an integer for a float parameter is accepted
        QCOMPARE(std::get<double>(g.param("s", "factor")), 7.0);
        QVERIFY_ERROR_CONTAINS(g.setParam("s", "factor", 1000.0), "s.factor");
        QVERIFY_ERROR_CONTAINS(g.setParam("s", "factor", 1000.0), "outside the allowed range [-100, 100]");
        QVERIFY_ERROR_CONTAINS(g.setParam("s", "factor", std::string("big")), "expected a value of type float");
        QVERIFY_ERROR_CONTAINS(g.setParam("s", "nope", 1.0), "has no parameter 'nope'");
        QCOMPARE(std::get<double>(g.param("s", "factor")), 7.0);  // refused edits change nothing
    }

    void connectionsAreTypeChecked() {
        Graph g(registry);
        g.addNode("test.sites", "sites");
        g.addNode("test.scale", "s");
        QVERIFY_ERROR_CONTAINS(g.connect({"sites", "out"}, {"s", "in"}),
                               "cannot connect sites.out (sites) to s.in (image)");
        QVERIFY_ERROR_CONTAINS(g.connect({"sites", "nope"}, {"s", "in"}), "has no output 'nope'");
        QVERIFY_ERROR_CONTAINS(g.connect({"ghost", "out"}, {"s", "in"}), "no node 'ghost'");
        QVERIFY(g.connections().empty());
    }

    void cyclesAreRefused() {
        Graph g(registry);
        g.addNode("test.scale", "a");
        g.addNode("test.scale", "b");
        g.addNode("test.scale", "c");
        g.connect({"a", "out"}, {"b", "in"});
        g.connect({"b", "out"}, {"c", "in"});
        QVERIFY_ERROR_CONTAINS(g.connect({"c", "out"}, {"a", "in"}), "would create a cycle");
        QVERIFY_ERROR_CONTAINS(g.connect({"a", "out"}, {"a", "in"}), "would create a cycle");
        QCOMPARE(g.connections().size(), size_t(2));
        QCOMPARE(g.checkConnection({"c", "out"}, {"a", "in"}),
                 std::string("connecting c.out to a.in would create a cycle"));
    }

    void connectReplacesAndDisconnectRemoves() {
        Graph g(registry);
        g.addNode("test.source", "x");
        g.addNode("test.source", "y");
        g.addNode("test.scale", "s");
        g.connect({"x", "out"}, {"s", "in"});
        g.connect({"y", "out"}, {"s", "in"});
        QCOMPARE(g.connections().size(), size_t(1));
        QCOMPARE(g.sourceOf({"s", "in"})->node, std::string("y"));
        g.disconnect({"s", "in"});
        QVERIFY(!g.sourceOf({"s", "in"}));
    }

    void removeNodeDropsItsConnectionsAndExposure() {
        Graph g(registry);
        g.addNode("test.source", "x");
        g.addNode("test.scale", "s");
        g.connect({"x", "out"}, {"s", "in"});
        g.expose("x", "value", "brightness");
        g.removeNode("x");
        QVERIFY(g.connections().empty());
        QVERIFY(g.exposed().empty());
        QVERIFY_ERROR_CONTAINS(g.removeNode("x"), "no node 'x'");
    }

    void exposureResolvesPublicNames() {
        Graph g(registry);
        g.addNode("test.scale", "s");
        g.expose("s", "factor", "strength");
        auto r = g.resolveParam("strength");
        QVERIFY(r);
        QCOMPARE(r->first, std::string("s"));
        QCOMPARE(r->second, std::string("factor"));
        QVERIFY(g.resolveParam("s.factor"));  // node.param always works
        QVERIFY(!g.resolveParam("s.nope"));
        QVERIFY_ERROR_CONTAINS(g.expose("s", "factor"), "already exposed");
        QVERIFY_ERROR_CONTAINS(g.expose("s", "nope"), "has no parameter 'nope'");
        g.unexpose("s", "factor");
        QVERIFY(!g.resolveParam("strength"));
    }

    void outputsAreUnconsumedPorts() {
        Graph g(registry);
        g.addNode("test.source", "x");
        g.addNode("test.scale", "s");
        g.addNode("test.scale", "t");
        g.connect({"x", "out"}, {"s", "in"});
        g.connect({"x", "out"}, {"t", "in"});
        auto outs = g.outputs();
        QCOMPARE(outs.size(), size_t(2));
        QCOMPARE(outs[0].str(), std::string("s.out"));
        QCOMPARE(outs[1].str(), std::string("t.out"));
        auto order = g.topologicalOrder();
        QCOMPARE(order.front(), std::string("x"));
    }

    void portRefParsing() {
        QCOMPARE(PortRef::parse("blur.out")->node, std::string("blur"));
        QCOMPARE(PortRef::parse("blur.out")->port, std::string("out"));
        QVERIFY(!PortRef::parse("blur"));
        QVERIFY(!PortRef::parse(".out"));
        QVERIFY(!PortRef::parse("blur."));
    }

    void registryRefusesInconsistentDeclarations() {
        NodeRegistry r;
        NodeDef d;
        d.type = "bad.range";
        d.params = {ParamSpec::floatParam("x", 5.0, 0.0, 1.0)};
        d.compute = [](ComputeContext&) {};
        QVERIFY_ERROR_CONTAINS(r.add(d), "parameter 'x' default");
        d.type = "bad.dup";
        d.params = {ParamSpec::floatParam("x", 0.5), ParamSpec::floatParam("x", 0.5)};
        QVERIFY_ERROR_CONTAINS(r.add(d), "declares parameter 'x' twice");
        d.params = {};
        d.type = "good";
        r.add(d);
        QVERIFY_ERROR_CONTAINS(r.add(d), "registered twice");
        d.type = "nocompute";
        d.compute = nullptr;
        QVERIFY_ERROR_CONTAINS(r.add(d), "no compute function");
    }

    void paramTextParsing() {
        auto f = ParamSpec::floatParam("f", 0.0);
        QCOMPARE(std::get<double>(parseParamText(f, "0.25")), 0.25);
        QVERIFY_ERROR_CONTAINS(parseParamText(f, "abc"), "cannot read 'abc' as a number");
        auto i = ParamSpec::intParam("i", 0);
        QCOMPARE(std::get<long long>(parseParamText(i, "-3")), -3ll);
        QVERIFY_ERROR_CONTAINS(parseParamText(i, "1.5"), "an integer");
        auto b = ParamSpec::boolParam("b", false);
        QCOMPARE(std::get<bool>(parseParamText(b, "true")), true);
        auto v = ParamSpec::vec2Param("v", {0, 0});
        QCOMPARE(std::get<glm::dvec2>(parseParamText(v, "1,2")), glm::dvec2(1, 2));
        auto c = ParamSpec::colorParam("c", {0, 0, 0, 1});
        QCOMPARE(std::get<glm::dvec4>(parseParamText(c, "0.5,0.25,1")), glm::dvec4(0.5, 0.25, 1, 1));
        auto e = ParamSpec::enumParam("e", {"a", "b"}, "a");
        QVERIFY(validateParam(e, std::string("c")).find("unknown choice 'c' (choices: a, b)") !=
                std::string::npos);
    }
};

QTEST_GUILESS_MAIN(TestGraphModel)
#include "test_graph_model.moc"

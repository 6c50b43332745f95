// GraphModel: every edit through the undo stack, undo/redo restoring the exact graph JSON,
// refusals that leave the stack alone, merging of drags, copy/paste.
#include <QSignalSpy>
#include <QtTest>

#include "editor_test_nodes.h"
#include "graph/graph_file.h"
#include "graph_model.h"

using namespace mg;

class TestEditorModel : public QObject {
    Q_OBJECT

    static std::string json(const GraphModel& m) { return graphToJson(m.graph()); }

private slots:
    void addConnectMoveParamDelete_undoRedoRestoreExactJson() {
        GraphModel m(test::editorTestRegistry());
        std::vector<std::string> states{json(m)};
        QString a, b;
        QVERIFY(m.addNode("test.constant", {0, 0}, &a).isEmpty());
        states.push_back(json(m));
        QVERIFY(m.addNode("test.add", {200, 0}, &b).isEmpty());
        states.push_back(json(m));
        QCOMPARE(a, QString("constant"));
        QCOMPARE(b, QString("add"));
        QVERIFY(m.connectPorts({"constant", "out"}, {"add", "a"}).isEmpty());
        states.push_back(json(m));
        m.moveNodes({{"add", {250.0, 40.0}}});
        states.push_back(json(m));
        QVERIFY(m.setParam("constant", "value", 0.75).isEmpty());
        states.push_back(json(m));
        QVERIFY(m.setExposed("constant", "value", true).isEmpty());
        states.push_back(json(m));
        m.removeNodes({"constant"});
        states.push_back(json(m));
        QCOMPARE(m.undoStack()->count(), 7);
        QVERIFY(!m.graph().hasNode("constant"));
        QVERIFY(m.graph().connections().empty());
        QVERIFY(m.graph().exposed().empty());

        for (int i = int(states.size()) - 2; i >= 0; --i) {
            m.undoStack()->undo();
            QCOMPARE(json(m), states[i]);
        }
        for (size_t i = 1; i < states.size(); ++i) {
            m.undoStack()->redo();
            QCOMPARE(json(m), states[i]);
        }
    }

    void deleteUndo_restoresConnectionsExposureAndOrder() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.constant", {0, 0});
        m.addNode("test.constant", {0, 100});
        m.addNode("test.add", {200, 0});
        m.connectPorts({"constant", "out"}, {"add", "a"});
        m.connectPorts({"constant2", "out"}, {"add", "b"});
        m.setExposed("constant", "value", true);
        const std::string before = json(m);
        QSignalSpy added(&m, &GraphModel::nodeAdded);
        QSignalSpy connected(&m, &GraphModel::connectionAdded);
        QSignalSpy exposed(&m, &GraphModel::exposedChanged);
        m.removeNodes({"constant"});  // the first node: its undo must put it back first
        QCOMPARE(m.graph().connections().size(), size_t(1));
        m.undoStack()->undo();
        QCOMPARE(json(m), before);
        QCOMPARE(m.graph().nodes().front().id, std::string("constant"));
        QCOMPARE(added.count(), 1);
        QCOMPARE(added.front().front().toString(), QString("constant"));
        QCOMPARE(connected.count(), 1);
        QCOMPARE(connected.front().at(0).toString(), QString("constant.out"));
        QCOMPARE(connected.front().at(1).toString(), QString("add.a"));
        QCOMPARE(exposed.count(), 2);  // removed, then restored
    }

    void connectReplacingInput_undoRestoresOldSource() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.constant", {0, 0});
        m.addNode("test.constant", {0, 100});
        m.addNode("test.add", {200, 0});
        m.addNode("test.add", {400, 0});
        m.connectPorts({"constant", "out"}, {"add", "a"});
        m.connectPorts({"add", "out"}, {"add2", "a"});  // a later connection: order matters
        const std::string before = json(m);
        QVERIFY(m.connectPorts({"constant2", "out"}, {"add", "a"}).isEmpty());
        QCOMPARE(m.graph().sourceOf({"add", "a"})->node, std::string("constant2"));
        QCOMPARE(m.graph().connections().size(), size_t(2));
        m.undoStack()->undo();
        QCOMPARE(json(m), before);
        QCOMPARE(m.graph().sourceOf({"add", "a"})->node, std::string("constant"));
    }

    void refusedConnections_returnEngineMessageAndLeaveStack() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.sites", {0, 0});
        m.addNode("test.add", {200, 0});
        m.addNode("test.add", {400, 0});
        m.connectPorts({"add", "out"}, {"add2", "a"});
        const int count = m.undoStack()->count();
        const std::string before = json(m);

        const PortRef sitesOut{"sites", "sites"}, addIn{"add", "a"};
        const QString typeProblem = m.connectPorts(sitesOut, addIn);
        QCOMPARE(typeProblem, QString::fromStdString(m.graph().checkConnection(sitesOut, addIn)));
        QVERIFY(typeProblem.contains("port types differ"));

        const QString cycle = m.connectPorts({"add2", "out"}, {"add", "b"});
        QVERIFY(cycle.contains("cycle"));
        QCOMPARE(m.undoStack()->count(), count);
        QCOMPARE(json(m), before);

        // Out-of-range parameters are refused the same way.
        const QString range = m.setParam("add", "gain", 99.0);
        QVERIFY(range.contains("outside"));
        QCOMPARE(m.undoStack()->count(), count);
    }

    void disconnect_undo() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.constant", {0, 0});
        m.addNode("test.add", {200, 0});
        m.connectPorts({"constant", "out"}, {"add", "a"});
        const std::string connected = json(m);
        m.disconnectInputs({{"add", "a"}});
        QVERIFY(m.graph().connections().empty());
        m.undoStack()->undo();
        QCOMPARE(json(m), connected);
        // Disconnecting what is not connected is no edit.
        const int count = m.undoStack()->count();
        m.disconnectInputs({{"add", "b"}});
        QCOMPARE(m.undoStack()->count(), count);
    }

    void moves_mergeForTheSameNodes() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.constant", {0, 0});
        m.addNode("test.constant", {0, 100});
        const int base = m.undoStack()->count();
        m.moveNodes({{"constant", {10.0, 0.0}}});
        m.moveNodes({{"constant", {20.0, 5.0}}});
        m.moveNodes({{"constant", {30.0, 7.0}}});
        QCOMPARE(m.undoStack()->count(), base + 1);
        m.moveNodes({{"constant2", {50.0, 100.0}}});  // another node: a new step
        QCOMPARE(m.undoStack()->count(), base + 2);
        m.moveNodes({{"constant", {1.0, 1.0}}, {"constant2", {2.0, 2.0}}});
        QCOMPARE(m.undoStack()->count(), base + 3);
        m.undoStack()->undo();
        m.undoStack()->undo();
        QCOMPARE(m.graph().node("constant").position, glm::dvec2(30.0, 7.0));
        m.undoStack()->undo();
        QCOMPARE(m.graph().node("constant").position, glm::dvec2(0.0, 0.0));
    }

    void paramGesture_mergesOneDrag() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.constant", {0, 0});
        const int base = m.undoStack()->count();
        for (double v : {0.1, 0.2, 0.3, 0.4}) m.setParam("constant", "value", v, 42);
        QCOMPARE(m.undoStack()->count(), base + 1);
        QCOMPARE(std::get<double>(m.graph().param("constant", "value")), 0.4);
        m.setParam("constant", "value", 0.6);  // typed entry: its own step
        m.setParam("constant", "value", 0.7);
        QCOMPARE(m.undoStack()->count(), base + 3);
        m.undoStack()->undo();
        m.undoStack()->undo();
        QCOMPARE(std::get<double>(m.graph().param("constant", "value")), 0.4);
        m.undoStack()->undo();
        QCOMPARE(std::get<double>(m.graph().param("constant", "value")), 0.5);
        // Same value again: nothing to undo.
        m.setParam("constant", "value", 0.5);
        QCOMPARE(m.undoStack()->index(), base);
        // An int for a float is accepted as the engine does.
        QVERIFY(m.setParam("constant", "value", 1ll).isEmpty());
        QCOMPARE(std::get<double>(m.graph().param("constant", "value")), 1.0);
        QVERIFY(m.resetParam("constant", "value").isEmpty());
        QCOMPARE(std::get<double>(m.graph().param("constant", "value")), 0.5);
    }

    void copyPaste_roundTripRenamesIds() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.constant", {0, 0});
        m.addNode("test.add", {200, 10});
        m.addNode("test.add", {400, 10});
        m.connectPorts({"constant", "out"}, {"add", "a"});
        m.connectPorts({"add", "out"}, {"add2", "a"});
        m.setParam("constant", "value", 0.25);
        m.setExposed("constant", "value", true);
        const QString clip = m.copyJson({"constant", "add"});
        // The copy holds the two nodes and only the connection between them.
        const Graph copied = graphFromJson(clip.toStdString(), m.registry(), "clipboard");
        QCOMPARE(copied.nodes().size(), size_t(2));
        QCOMPARE(copied.connections().size(), size_t(1));

        const std::string before = json(m);
        const QStringList ids = m.paste(clip, {30, 40});
        QCOMPARE(ids, QStringList({"constant2", "add3"}));
        const Graph& g = m.graph();
        QCOMPARE(g.node("constant2").position, glm::dvec2(30.0, 40.0));
        QCOMPARE(g.node("add3").position, glm::dvec2(230.0, 50.0));
        QCOMPARE(std::get<double>(g.param("constant2", "value")), 0.25);
        QCOMPARE(g.sourceOf({"add3", "a"})->str(), std::string("constant2.out"));
        QVERIFY(!g.sourceOf({"add2", "b"}));
        // Exposure comes along under a fresh public name.
        QCOMPARE(g.exposed().size(), size_t(2));
        QCOMPARE(g.exposed().back().name, std::string("constant2.value"));
        // Copying the pasted nodes gives the same graph up to ids and positions.
        const Graph again = graphFromJson(m.copyJson(ids).toStdString(), m.registry(), "clip");
        QCOMPARE(again.nodes()[0].params, copied.nodes()[0].params);
        QCOMPARE(m.undoStack()->undoText(), QString("Paste 2 nodes"));
        m.undoStack()->undo();
        QCOMPARE(json(m), before);

        QString error;
        QVERIFY(m.paste("{ not json", {}, &error).isEmpty());
        QVERIFY(!error.isEmpty());
        QCOMPARE(json(m), before);
    }

    void addNodeWithWire_autoConnectsFirstCompatiblePort() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.sites", {0, 0});
        QString id;
        PendingWire wire{{"sites", "sites"}, true, PortType::SiteSet};
        QVERIFY(m.addNode("test.rasterize", {200, 0}, &id, wire).isEmpty());
        QCOMPARE(m.graph().sourceOf({id.toStdString(), "sites"})->str(), std::string("sites.sites"));
        QCOMPARE(m.undoStack()->undoText(), QString("Add Rasterize sites"));
        m.undoStack()->undo();  // node and wire go in one step
        QCOMPARE(m.graph().nodes().size(), size_t(1));
        QVERIFY(m.graph().connections().empty());
        // A wire from an input: the new node's output feeds it.
        m.addNode("test.add", {400, 0});
        PendingWire back{{"add", "a"}, false, PortType::Image};
        QVERIFY(m.addNode("test.constant", {200, 0}, &id, back).isEmpty());
        QCOMPARE(m.graph().sourceOf({"add", "a"})->node, id.toStdString());
        QVERIFY(!m.addNode("no.such.type", {0, 0}).isEmpty());
    }

    void resetGraph_clearsHistoryAndMarksClean() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.constant", {0, 0});
        QVERIFY(m.isModified());
        QSignalSpy reset(&m, &GraphModel::graphReset);
        m.resetGraph(Graph(m.registry()));
        QCOMPARE(reset.count(), 1);
        QCOMPARE(m.undoStack()->count(), 0);
        QVERIFY(!m.isModified());
        QVERIFY(m.graph().nodes().empty());
    }
};

QTEST_MAIN(TestEditorModel)
#include "test_editor_model.moc"

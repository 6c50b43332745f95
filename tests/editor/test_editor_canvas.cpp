// The canvas as a user drives it: Tab menu, wire drags with the mouse, refused drops,
// dropping a wire into empty space, delete, clipboard copy/paste, box select, moves, zoom.
#include <QApplication>
#include <QClipboard>
#include <QLineEdit>
#include <QSignalSpy>
#include <QtTest>

#include "editor_test_nodes.h"
#include "graph/graph_file.h"
#include "canvas_style.h"
#include "graph_view.h"

using namespace mg;

namespace {

struct Canvas {
    GraphModel model{test::editorTestRegistry()};
    BackgroundEvaluator evaluator{&model};
    GraphScene scene{&model, &evaluator};
    GraphView view{&scene};
    Canvas() {
        view.resize(1000, 700);
        view.show();
        view.setZoom(1.0);
        view.centerOn(300, 100);
    }
    QPoint at(QPointF scenePos) const { return view.mapFromScene(scenePos); }
    QPoint port(const QString& node, const QString& port, bool input) const {
        return at(scene.nodeItem(node)->portScenePos(port, input));
    }
};

}  // namespace

class TestEditorCanvas : public QObject {
    Q_OBJECT
private slots:
    void tabMenu_filterAndEnter_createsNode() {
        Canvas c;
        QVERIFY(QTest::qWaitForWindowExposed(&c.view));
        c.view.setFocus();
        QTest::keyClick(&c.view, Qt::Key_Tab);
        NodeMenu* menu = c.view.activeMenu();
        QVERIFY(menu);
        QCOMPARE(menu->visibleTypes().size(), 6);  // everything in the registry
        QTest::keyClicks(menu->filterEdit(), "rast");
        QCOMPARE(menu->visibleTypes(), QStringList({"test.rasterize"}));
        menu->filterEdit()->clear();
        QTest::keyClicks(menu->filterEdit(), "test con");  // words match type and label
        QCOMPARE(menu->visibleTypes(), QStringList({"test.constant"}));
        QTest::keyClick(menu->filterEdit(), Qt::Key_Return);
        QVERIFY(c.model.graph().hasNode("constant"));
        QVERIFY(c.scene.nodeItem("constant"));
        QCOMPARE(c.scene.selectedNodeIds(), QStringList({"constant"}));
        QCOMPARE(c.model.undoStack()->count(), 1);

        // Space opens it as well; Escape closes it without adding anything.
        c.view.setFocus();
        QTest::keyClick(&c.view, Qt::Key_Space);
        QVERIFY(c.view.activeMenu());
        QTest::keyClick(c.view.activeMenu()->filterEdit(), Qt::Key_Escape);
        QTRY_VERIFY(!c.view.activeMenu());
        QCOMPARE(c.model.graph().nodes().size(), size_t(1));
    }

    void mouseDrag_outputToInput_connects() {
        Canvas c;
        c.model.addNode("test.constant", {0, 0});
        c.model.addNode("test.add", {320, 40});
        QVERIFY(QTest::qWaitForWindowExposed(&c.view));
        QWidget* vp = c.view.viewport();
        const QPoint from = c.port("constant", "out", false), to = c.port("add", "b", true);
        QTest::mousePress(vp, Qt::LeftButton, {}, from);
        QTest::mouseMove(vp, (from + to) / 2);
        QVERIFY(c.scene.isDraggingWire());
        QTest::mouseMove(vp, to);
        QTest::mouseRelease(vp, Qt::LeftButton, {}, to);
        QVERIFY(!c.scene.isDraggingWire());
        QVERIFY(c.model.graph().sourceOf({"add", "b"}));
        QCOMPARE(c.model.graph().sourceOf({"add", "b"})->str(), std::string("constant.out"));
        QCOMPARE(c.scene.connectionItemCount(), 1);
        QVERIFY(c.scene.connectionTo("add.b"));
        c.model.undoStack()->undo();
        QCOMPARE(c.scene.connectionItemCount(), 0);
        c.model.undoStack()->redo();
        QCOMPARE(c.scene.connectionItemCount(), 1);

        // Picking the wire up at its input and dropping it in empty space removes it.
        const QPoint empty = c.at({150, 400});
        QTest::mousePress(vp, Qt::LeftButton, {}, to);
        QTest::mouseMove(vp, empty);
        QTest::mouseRelease(vp, Qt::LeftButton, {}, empty);
        QVERIFY(c.model.graph().connections().empty());
        QCOMPARE(c.scene.connectionItemCount(), 0);
    }

    void refusedDrop_showsReasonAndFlashes() {
        Canvas c;
        c.model.addNode("test.sites", {0, 0});
        c.model.addNode("test.add", {300, 0});
        QSignalSpy status(&c.scene, &GraphScene::statusMessage);
        const int count = c.model.undoStack()->count();
        const QPointF target = c.scene.nodeItem("add")->portScenePos("a", true);
        const QString problem =
            c.scene.dropWire({{"sites", "sites"}, true, PortType::SiteSet}, target);
        QCOMPARE(problem, QString::fromStdString(c.model.graph().checkConnection(
                              {"sites", "sites"}, {"add", "a"})));
        QCOMPARE(status.count(), 1);
        QCOMPARE(status.front().front().toString(), problem);
        QVERIFY(c.scene.nodeItem("add")->isFlashing());
        QCOMPARE(c.model.undoStack()->count(), count);
        QVERIFY(c.model.graph().connections().empty());
        QTRY_VERIFY(!c.scene.nodeItem("add")->isFlashing());  // the flash ends by itself
    }

    void wireIntoEmptySpace_opensCompatibleMenu_autoConnects() {
        Canvas c;
        c.model.addNode("test.constant", {0, 0});
        c.scene.dropWire({{"constant", "out"}, true, PortType::Image}, {400, 300});
        NodeMenu* menu = c.view.activeMenu();
        QVERIFY(menu);
        // Only node types with an image input.
        QCOMPARE(menu->visibleTypes(), QStringList({"test.add", "test.slow"}));
        QTest::keyClicks(menu->filterEdit(), "slow");
        QTest::keyClick(menu->filterEdit(), Qt::Key_Return);
        QVERIFY(c.model.graph().hasNode("slow"));
        QCOMPARE(c.model.graph().node("slow").position, glm::dvec2(400.0, 300.0));
        QCOMPARE(c.model.graph().sourceOf({"slow", "in"})->str(), std::string("constant.out"));
        QCOMPARE(c.model.undoStack()->count(), 2);  // add + its wire are one step
    }

    void deleteKey_removesSelection_undoRestores() {
        Canvas c;
        c.model.addNode("test.constant", {0, 0});
        c.model.addNode("test.add", {300, 0});
        c.model.connectPorts({"constant", "out"}, {"add", "a"});
        const std::string before = graphToJson(c.model.graph());
        c.scene.selectNodes({"constant"});
        c.view.setFocus();
        QTest::keyClick(&c.view, Qt::Key_Delete);
        QVERIFY(!c.model.graph().hasNode("constant"));
        QCOMPARE(c.scene.nodeItemCount(), 1);
        QCOMPARE(c.scene.connectionItemCount(), 0);
        c.model.undoStack()->undo();
        QCOMPARE(graphToJson(c.model.graph()), before);
        QCOMPARE(c.scene.nodeItemCount(), 2);
        QCOMPARE(c.scene.connectionItemCount(), 1);
        // A selected wire alone is deleted as a disconnect.
        c.scene.clearSelection();
        c.scene.connectionTo("add.a")->setSelected(true);
        c.scene.deleteSelection();
        QVERIFY(c.model.graph().connections().empty());
        QCOMPARE(c.model.graph().nodes().size(), size_t(2));
    }

    void clipboardCopyPaste_roundTrip() {
        Canvas c;
        c.model.addNode("test.constant", {0, 0});
        c.model.addNode("test.add", {300, 0});
        c.model.connectPorts({"constant", "out"}, {"add", "a"});
        c.model.setParam("constant", "value", 0.125);
        c.scene.selectNodes({"constant", "add"});
        c.view.copyAction()->trigger();
        const QString text = QApplication::clipboard()->text();
        const Graph clip = graphFromJson(text.toStdString(), c.model.registry(), "clipboard");
        QCOMPARE(clip.nodes().size(), size_t(2));
        QCOMPARE(clip.connections().size(), size_t(1));

        const std::string before = graphToJson(c.model.graph());
        const QStringList ids = c.scene.pasteClipboard({100, 500});
        QCOMPARE(ids, QStringList({"constant2", "add2"}));
        QCOMPARE(c.model.graph().node("constant2").position, glm::dvec2(100.0, 500.0));
        QCOMPARE(c.model.graph().node("add2").position, glm::dvec2(400.0, 500.0));
        QCOMPARE(std::get<double>(c.model.graph().param("constant2", "value")), 0.125);
        QCOMPARE(c.model.graph().sourceOf({"add2", "a"})->str(), std::string("constant2.out"));
        QCOMPARE(c.scene.selectedNodeIds(), ids);
        QCOMPARE(c.scene.connectionItemCount(), 2);
        c.model.undoStack()->undo();
        QCOMPARE(graphToJson(c.model.graph()), before);

        // Duplicate: the same without the clipboard, offset a little.
        c.scene.selectNodes({"add"});
        QCOMPARE(c.scene.duplicateSelection(), QStringList({"add2"}));
        QCOMPARE(c.model.graph().node("add2").position, glm::dvec2(340.0, 40.0));
        // Text that is not a graph is refused with a message.
        QApplication::clipboard()->setText("hello");
        QSignalSpy status(&c.scene, &GraphScene::statusMessage);
        QVERIFY(c.scene.pasteClipboard({0, 0}).isEmpty());
        QCOMPARE(status.count(), 1);
    }

    void boxSelect_andDragMove_mergeIntoOneUndoStep() {
        Canvas c;
        c.model.addNode("test.constant", {0, 0});
        c.model.addNode("test.constant", {0, 150});
        c.model.addNode("test.constant", {600, 0});
        QVERIFY(QTest::qWaitForWindowExposed(&c.view));
        QWidget* vp = c.view.viewport();
        // Rubber band from empty space around the first two nodes.
        const QPoint a = c.at({-40, -40}), b = c.at({220, 320});
        QTest::mousePress(vp, Qt::LeftButton, {}, a);
        QTest::mouseMove(vp, (a + b) / 2);
        QTest::mouseMove(vp, b);
        QTest::mouseRelease(vp, Qt::LeftButton, {}, b);
        QCOMPARE(c.scene.selectedNodeIds(), QStringList({"constant", "constant2"}));

        // Drag both by the first one's header.
        const int count = c.model.undoStack()->count();
        const QPoint grip = c.at({60, 12});
        const QPoint delta(50, 30);
        QTest::mousePress(vp, Qt::LeftButton, {}, grip);
        QTest::mouseMove(vp, grip + delta / 2);
        QTest::mouseMove(vp, grip + delta);
        QTest::mouseRelease(vp, Qt::LeftButton, {}, grip + delta);
        const glm::dvec2 p1 = c.model.graph().node("constant").position;
        const glm::dvec2 p2 = c.model.graph().node("constant2").position;
        QCOMPARE(p1, glm::dvec2(50.0, 30.0));
        QCOMPARE(p2, glm::dvec2(50.0, 180.0));
        QCOMPARE(c.model.undoStack()->count(), count + 1);
        // A second drag of the same nodes merges.
        const QPoint grip2 = c.at({110, 42});
        QTest::mousePress(vp, Qt::LeftButton, {}, grip2);
        QTest::mouseMove(vp, grip2 + delta);
        QTest::mouseRelease(vp, Qt::LeftButton, {}, grip2 + delta);
        QCOMPARE(c.model.graph().node("constant").position, glm::dvec2(100.0, 60.0));
        QCOMPARE(c.model.undoStack()->count(), count + 1);
        c.model.undoStack()->undo();
        QCOMPARE(c.model.graph().node("constant").position, glm::dvec2(0.0, 0.0));
        QCOMPARE(c.scene.nodeItem("constant")->pos(), QPointF(0, 0));
        QCOMPARE(c.scene.nodeItem("constant2")->pos(), QPointF(0, 150));
    }

    void zoomFrameAndLevelOfDetail_with500Nodes() {
        Canvas c;
        for (int i = 0; i < 500; ++i)
            c.model.addNode("test.add", {double(i % 25) * 220.0, double(i / 25) * 120.0});
        QCOMPARE(c.scene.nodeItemCount(), 500);
        c.view.setFocus();
        QTest::keyClick(&c.view, Qt::Key_F);  // frame all
        QVERIFY(c.view.zoom() < canvas::kDetailZoom);
        const QRectF visible = c.view.mapToScene(c.view.viewport()->rect()).boundingRect();
        QVERIFY(visible.contains(QRectF(0, 0, 24 * 220.0 + 170, 19 * 120.0 + 60)));
        const QImage far = c.view.viewport()->grab().toImage();
        QVERIFY(!far.isNull());
        // Wheel zoom in about the cursor.
        const double before = c.view.zoom();
        QWheelEvent wheel(QPointF(500, 350), c.view.viewport()->mapToGlobal(QPointF(500, 350)),
                          {}, {0, 240}, Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
        QApplication::sendEvent(c.view.viewport(), &wheel);
        QVERIFY(std::abs(c.view.zoom() - before * 1.18 * 1.18) < 1e-6);
    }
};

QTEST_MAIN(TestEditorCanvas)
#include "test_editor_canvas.moc"

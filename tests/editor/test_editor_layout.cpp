// Frames, comments and reroute dots as a user makes them: actions, mouse drags on the canvas,
// double-clicks; undo restoring the exact graph JSON; save/load and clipboard round trips.
#include <QAction>
#include <QApplication>
#include <QClipboard>
#include <QSignalSpy>
#include <QtTest>

#include "editor_test_nodes.h"
#include "graph/graph_file.h"
#include "graph_view.h"
#include <glm/geometric.hpp>

using namespace mg;

namespace {

struct Canvas {
    GraphModel model{test::editorTestRegistry()};
    GraphScene scene{&model};
    GraphView view{&scene};
    QStringList answers;  // what askText "types", in order
    Canvas() {
        scene.askText = [this](const QString&, const QString&, const QString&,
                               bool) -> std::optional<QString> {
            if (answers.isEmpty()) return std::nullopt;  // the user cancelled
            return answers.takeFirst();
        };
        view.resize(1000, 700);
        view.show();
        view.setZoom(1.0);
        view.centerOn(300, 150);
    }
    QPoint at(QPointF scenePos) const { return view.mapFromScene(scenePos); }
    std::string json() const { return graphToJson(model.graph()); }
    void drag(QPoint from, QPoint to) {
        QWidget* vp = view.viewport();
        QTest::mousePress(vp, Qt::LeftButton, {}, from);
        QTest::mouseMove(vp, from + (to - from) / 2);
        QTest::mouseMove(vp, to);
        QTest::mouseRelease(vp, Qt::LeftButton, {}, to);
    }
};

glm::dvec2 vec(QPointF p) { return {p.x(), p.y()}; }

}  // namespace

class TestEditorLayout : public QObject {
    Q_OBJECT
private slots:
    void frame_aroundSelection_dragCarriesNodes_undoExact() {
        Canvas c;
        c.model.addNode("test.constant", {0, 0});
        c.model.addNode("test.constant", {0, 150});
        c.model.addNode("test.constant", {600, 0});  // outside the frame
        QVERIFY(QTest::qWaitForWindowExposed(&c.view));
        const std::string before = c.json();
        c.scene.selectNodes({"constant", "constant2"});
        c.view.addFrameAction()->trigger();
        QCOMPARE(c.model.layer().frames.size(), size_t(1));
        const FrameData f = c.model.layer().frames.front();
        QCOMPARE(f.id, std::string("frame1"));
        // The frame wraps both nodes, with room for its title above them.
        const QRectF box = c.scene.nodeItem("constant")->sceneBoundingRect() |
                           c.scene.nodeItem("constant2")->sceneBoundingRect();
        const QRectF rect(f.position.x, f.position.y, f.size.x, f.size.y);
        QVERIFY(rect.contains(box));
        QVERIFY(rect.top() <= box.top() - FrameItem::kTitleHeight);
        QCOMPARE(c.scene.selectedLayerIds(), QStringList({"frame1"}));
        QVERIFY(c.scene.selectedNodeIds().isEmpty());
        const std::string framed = c.json();
        QVERIFY(framed.find("\"editor\"") != std::string::npos);

        // Drag the frame by its title: the nodes inside move with it, the other stays.
        FrameItem* item = c.scene.frameItem("frame1");
        QVERIFY(item);
        const int count = c.model.undoStack()->count();
        const QPoint grip = c.at(item->titleScenePos());
        c.drag(grip, grip + QPoint(60, 40));
        QCOMPARE(c.model.layer().frames.front().position, f.position + glm::dvec2(60, 40));
        QCOMPARE(c.model.graph().node("constant").position, glm::dvec2(60, 40));
        QCOMPARE(c.model.graph().node("constant2").position, glm::dvec2(60, 190));
        QCOMPARE(c.model.graph().node("constant3").position, glm::dvec2(600, 0));
        QCOMPARE(c.model.undoStack()->count(), count + 1);  // one step for all of it

        c.model.undoStack()->undo();
        QCOMPARE(c.json(), framed);
        QCOMPARE(c.scene.nodeItem("constant")->pos(), QPointF(0, 0));
        QCOMPARE(item->pos(), QPointF(f.position.x, f.position.y));
        c.model.undoStack()->undo();
        QCOMPARE(c.json(), before);  // no frame, no "editor" key left behind
        QVERIFY(!c.scene.frameItem("frame1"));
        c.model.undoStack()->redo();
        c.model.undoStack()->redo();
        QCOMPARE(c.model.graph().node("constant").position, glm::dvec2(60, 40));
        QVERIFY(c.scene.frameItem("frame1"));
    }

    void frame_resizeRenameRecolourDelete_eachUndoable() {
        Canvas c;
        QVERIFY(QTest::qWaitForWindowExposed(&c.view));
        QString id;
        QVERIFY(c.model.addFrame(QRectF(0, 0, 300, 200), "Frame", &id).isEmpty());
        std::vector<std::string> states{c.json()};
        FrameItem* item = c.scene.frameItem(id);
        QVERIFY(item);

        // Resize with the corner grip.
        const QPoint grip = c.at(item->gripScenePos());
        c.drag(grip, grip + QPoint(100, 50));
        const FrameData& f = c.model.layer().frames.front();
        QVERIFY(std::abs(f.size.x - 400) <= 2 && std::abs(f.size.y - 250) <= 2);
        QCOMPARE(f.position, glm::dvec2(0, 0));
        QCOMPARE(item->frameRect().size(), QSizeF(f.size.x, f.size.y));
        states.push_back(c.json());

        // Rename by double-clicking the title.
        c.answers << "Crack pattern";
        QTest::mouseDClick(c.view.viewport(), Qt::LeftButton, {}, c.at(item->titleScenePos()));
        QCOMPARE(c.model.layer().frames.front().title, std::string("Crack pattern"));
        states.push_back(c.json());
        // A cancelled rename changes nothing.
        const int count = c.model.undoStack()->count();
        QTest::mouseDClick(c.view.viewport(), Qt::LeftButton, {}, c.at(item->titleScenePos()));
        QCOMPARE(c.model.undoStack()->count(), count);

        QVERIFY(c.model.setFrameColor(id, "#3f7a4f").isEmpty());
        QCOMPARE(c.model.layer().frames.front().color, std::string("#3f7a4f"));
        QVERIFY(!c.model.setFrameColor(id, "not a colour").isEmpty());
        states.push_back(c.json());

        // Delete with the key, like nodes.
        c.scene.clearSelection();
        item->setSelected(true);
        c.view.setFocus();
        QTest::keyClick(&c.view, Qt::Key_Delete);
        QVERIFY(c.model.layer().frames.empty());
        QVERIFY(!c.scene.frameItem(id));
        states.push_back(c.json());

        for (int i = int(states.size()) - 2; i >= 0; --i) {
            c.model.undoStack()->undo();
            QCOMPARE(c.json(), states[i]);
        }
        QCOMPARE(c.scene.frameItem(id)->frameRect(), QRectF(0, 0, 300, 200));
    }

    void comment_addEditMove_saveLoadRoundTrip() {
        Canvas c;
        QVERIFY(QTest::qWaitForWindowExposed(&c.view));
        c.answers << "Cells follow\nthe density";
        const QString id = c.scene.addComment({100, 300});
        QCOMPARE(id, QString("comment1"));
        QCOMPARE(c.model.layer().comments.front().text, std::string("Cells follow\nthe density"));
        CommentItem* item = c.scene.commentItem(id);
        QVERIFY(item);
        // Cancelling the text dialog adds nothing.
        QVERIFY(c.scene.addComment({0, 0}).isEmpty());
        QCOMPARE(c.model.layer().comments.size(), size_t(1));

        c.answers << "Edited";
        QTest::mouseDClick(c.view.viewport(), Qt::LeftButton, {}, c.at({120, 310}));
        QCOMPARE(item->text(), QString("Edited"));
        c.drag(c.at({120, 310}), c.at({170, 330}));
        QCOMPARE(c.model.layer().comments.front().position, glm::dvec2(150, 320));

        // Save and load: the same layer comes back, and the file round trip is exact.
        const std::string text = c.json();
        Graph loaded = graphFromJson(text, c.model.registry(), "mem");
        QCOMPARE(graphToJson(loaded), text);
        GraphModel other(test::editorTestRegistry());
        other.resetGraph(loaded);
        QVERIFY(other.layer() == c.model.layer());
        GraphScene otherScene(&other);
        QVERIFY(otherScene.commentItem(id));
        QCOMPARE(otherScene.commentItem(id)->pos(), QPointF(150, 320));
    }

    void copyPaste_framesCommentsAndReroutes() {
        Canvas c;
        c.model.addNode("test.constant", {0, 0});
        c.model.addNode("test.add", {400, 0});
        c.model.connectPorts({"constant", "out"}, {"add", "a"});
        c.model.addReroute({"add", "a"}, 0, {250, 150});
        QString frame, comment;
        c.model.addFrame(QRectF(-40, -60, 700, 300), "Group", &frame);
        c.model.addComment({0, 180}, "note", &comment);
        QVERIFY(QTest::qWaitForWindowExposed(&c.view));
        const std::string before = c.json();

        c.scene.selectNodes({"constant", "add"});
        c.scene.selectLayerItems({frame, comment});
        c.view.copyAction()->trigger();
        const QString clip = QApplication::clipboard()->text();
        QVERIFY(clip.contains("\"Group\""));
        QVERIFY(clip.contains("\"reroutes\""));
        const QStringList ids = c.scene.pasteClipboard({1000, 1000});
        QCOMPARE(ids, QStringList({"constant2", "add2"}));
        const EditorLayer& layer = c.model.layer();
        QCOMPARE(layer.frames.size(), size_t(2));
        QCOMPARE(layer.comments.size(), size_t(2));
        QCOMPARE(layer.frames[1].id, std::string("frame2"));
        QCOMPARE(layer.comments[1].id, std::string("comment2"));
        // The block's top-left (the frame's corner) lands at the cursor; all keep their layout.
        QCOMPARE(layer.frames[1].position, glm::dvec2(1000, 1000));
        const glm::dvec2 shift = glm::dvec2(1000, 1000) - glm::dvec2(-40, -60);
        QCOMPARE(layer.comments[1].position, glm::dvec2(0, 180) + shift);
        QCOMPARE(c.model.graph().node("add2").position, glm::dvec2(400, 0) + shift);
        const RerouteData* dot = layer.reroute({"add2", "a"});
        QVERIFY(dot);
        QCOMPARE(dot->from, (PortRef{"constant2", "out"}));
        QCOMPARE(dot->points.front(), glm::dvec2(250, 150) + shift);
        QCOMPARE(c.scene.rerouteItems("add2.a").size(), 1);
        QVERIFY(c.scene.selectedLayerIds().contains("frame2"));
        QCOMPARE(c.model.undoStack()->text(c.model.undoStack()->index() - 1),
                 QString("Paste 4 items"));
        c.model.undoStack()->undo();
        QCOMPARE(c.json(), before);
        QVERIFY(!c.scene.frameItem("frame2"));
    }

    void reroute_doubleClickWire_dragDot_pruneOnDisconnect_delete() {
        Canvas c;
        c.model.addNode("test.constant", {0, 0});
        c.model.addNode("test.add", {500, 200});
        c.model.connectPorts({"constant", "out"}, {"add", "a"});
        QVERIFY(QTest::qWaitForWindowExposed(&c.view));
        const std::string plain = c.json();
        ConnectionItem* wire = c.scene.connectionTo("add.a");
        QVERIFY(wire);

        // Double-click the middle of the wire: a dot is inserted there.
        const QPoint mid = c.at(wire->path().pointAtPercent(0.5));
        QTest::mouseDClick(c.view.viewport(), Qt::LeftButton, {}, mid);
        const RerouteData* r = c.model.layer().reroute({"add", "a"});
        QVERIFY(r);
        QCOMPARE(r->from, (PortRef{"constant", "out"}));
        QCOMPARE(r->points.size(), size_t(1));
        QVERIFY(glm::length(r->points[0] - vec(c.view.mapToScene(mid))) < 1.0);
        QVERIFY(c.model.graph().connections().size() == 1);  // the engine graph is unchanged
        const auto dots = c.scene.rerouteItems("add.a");
        QCOMPARE(dots.size(), 1);
        // Typed by what flows through it: the tooltip names the wire's type.
        QVERIFY(dots[0]->toolTip().contains("image"));
        // The wire now runs through the dot (end of its first leg).
        wire = c.scene.connectionTo("add.a");
        QCOMPARE(QPointF(wire->path().elementAt(3)), dots[0]->pos());
        const std::string oneDot = c.json();
        QVERIFY(oneDot.find("\"reroutes\"") != std::string::npos);

        // A second dot on the leg after the first goes after it in wire order.
        const QPointF late = wire->path().pointAtPercent(0.8);
        QTest::mouseDClick(c.view.viewport(), Qt::LeftButton, {}, c.at(late));
        r = c.model.layer().reroute({"add", "a"});
        QCOMPARE(r->points.size(), size_t(2));
        QVERIFY(glm::length(r->points[1] - vec(late)) < 1.5);
        c.model.undoStack()->undo();
        QCOMPARE(c.json(), oneDot);

        // Drag the dot: the wire follows, one undo step.
        const QPoint dotAt = c.at(c.scene.rerouteItems("add.a")[0]->pos());
        c.drag(dotAt, dotAt + QPoint(0, 80));
        r = c.model.layer().reroute({"add", "a"});
        const glm::dvec2 wanted = vec(c.view.mapToScene(mid)) + glm::dvec2(0, 80);
        QVERIFY(glm::length(r->points[0] - wanted) < 1.0);
        wire = c.scene.connectionTo("add.a");
        QCOMPARE(QPointF(wire->path().elementAt(3)), c.scene.rerouteItems("add.a")[0]->pos());
        const std::string moved = c.json();
        c.model.undoStack()->undo();
        QCOMPARE(c.json(), oneDot);
        c.model.undoStack()->redo();
        QCOMPARE(c.json(), moved);

        // Disconnecting the wire removes its dots; undo brings both back.
        c.model.disconnectInputs({{"add", "a"}});
        QVERIFY(!c.model.layer().reroute({"add", "a"}));
        QVERIFY(c.scene.rerouteItems("add.a").isEmpty());
        QVERIFY(c.json().find("\"editor\"") == std::string::npos);  // nothing stale kept
        c.model.undoStack()->undo();
        QCOMPARE(c.json(), moved);
        QCOMPARE(c.scene.rerouteItems("add.a").size(), 1);

        // Selecting the dot and pressing Delete removes the dot, not the wire.
        c.scene.clearSelection();
        c.scene.rerouteItems("add.a")[0]->setSelected(true);
        c.view.setFocus();
        QTest::keyClick(&c.view, Qt::Key_Delete);
        QVERIFY(!c.model.layer().reroute({"add", "a"}));
        QCOMPARE(c.model.graph().connections().size(), size_t(1));
        QCOMPARE(c.json(), plain);
    }
};

QTEST_MAIN(TestEditorLayout)
#include "test_editor_layout.moc"

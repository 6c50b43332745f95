#pragma once
// GraphView: navigation and keyboard on the canvas — wheel zoom at the cursor, middle-drag
// pan, F frames everything (or the selection), Delete removes, Tab/Space opens the node menu
// at the cursor, Ctrl+C/X/V/D copy, cut, paste and duplicate, Shift+F adds a frame (around the
// selection), Shift+C a comment.
#include <QGraphicsView>
#include <QPointer>
#include <optional>

#include "graph_scene.h"
#include "node_menu.h"

namespace mg {

class GraphView : public QGraphicsView {
    Q_OBJECT
public:
    explicit GraphView(GraphScene* scene, QWidget* parent = nullptr);

    GraphScene* graphScene() const { return scene_; }
    void frameAll();
    void frameSelection();
    double zoom() const { return transform().m11(); }
    void setZoom(double z);
    // Opens the node menu at a scene position (the cursor for Tab/Space).
    NodeMenu* openNodeMenu(QPointF scenePos, std::optional<PendingWire> wire = {});
    NodeMenu* activeMenu() const { return menu_; }
    QPointF cursorScenePos() const;

    QAction* copyAction() const { return copy_; }
    QAction* cutAction() const { return cut_; }
    QAction* pasteAction() const { return paste_; }
    QAction* duplicateAction() const { return duplicate_; }
    QAction* deleteAction() const { return delete_; }
    QAction* frameAction() const { return frame_; }
    QAction* addFrameAction() const { return addFrame_; }
    QAction* addCommentAction() const { return addComment_; }

protected:
    bool event(QEvent* event) override;  // Tab must reach us before focus handling
    void keyPressEvent(QKeyEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;

private:
    GraphScene* scene_;
    QPointer<NodeMenu> menu_;
    bool panning_ = false;
    QPoint panLast_;
    QAction *copy_, *cut_, *paste_, *duplicate_, *delete_, *frame_, *addFrame_, *addComment_;
};

}  // namespace mg

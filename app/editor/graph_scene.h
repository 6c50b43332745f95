#pragma once
// GraphScene: the canvas contents. Thin: it mirrors the GraphModel (items are created and
// removed in answer to model signals) and turns mouse gestures into model edits — dragging a
// wire between ports, moving nodes, deleting, copy/paste. It never changes the graph itself.
#include <QGraphicsScene>
#include <QHash>
#include <functional>
#include <optional>

#include "background_evaluator.h"
#include "connection_item.h"
#include "graph_model.h"
#include "layer_items.h"
#include "node_item.h"

namespace mg {

class GraphScene : public QGraphicsScene {
    Q_OBJECT
public:
    GraphScene(GraphModel* model, BackgroundEvaluator* evaluator = nullptr,
               QObject* parent = nullptr);
    ~GraphScene() override;

    GraphModel* model() const { return model_; }
    BackgroundEvaluator* evaluator() const { return evaluator_; }
    NodeItem* nodeItem(const QString& id) const { return nodes_.value(id); }
    ConnectionItem* connectionTo(const QString& input) const { return wires_.value(input); }
    int nodeItemCount() const { return int(nodes_.size()); }
    int connectionItemCount() const { return int(wires_.size()); }

    QStringList selectedNodeIds() const;  // in graph order
    void selectNodes(const QStringList& ids);

    // --- Frames, comments, reroute dots.
    FrameItem* frameItem(const QString& id) const { return frames_.value(id); }
    CommentItem* commentItem(const QString& id) const { return comments_.value(id); }
    QVector<RerouteItem*> rerouteItems(const QString& input) const { return dots_.value(input); }
    QStringList selectedLayerIds() const;  // frames and comments
    std::vector<std::pair<PortRef, int>> selectedReroutes() const;
    void selectLayerItems(const QStringList& ids);  // adds to the selection
    // A frame around the selected nodes, or of a default size at `scenePos`. Returns its id.
    QString addFrame(QPointF scenePos);
    // Asks for the text (askText), then adds a comment at `scenePos`. Returns its id.
    QString addComment(QPointF scenePos);
    // Inserts a reroute dot on the wire under `scenePos` (what double-clicking a wire does).
    QString addRerouteAt(QPointF scenePos);
    void editFrameTitle(const QString& id);
    void editCommentText(const QString& id);
    void frameResized(const QString& id, QRectF rect);
    void rerouteMoved(RerouteItem* dot);  // keeps its wire attached during a drag
    // Asks the user for a text (title, label, current value, multi-line); nullopt = cancelled.
    // Tests replace it. Default: QInputDialog.
    std::function<std::optional<QString>(const QString&, const QString&, const QString&, bool)>
        askText;

    // What a finished wire drag does: connect to the port under `scenePos`, or, over empty
    // space, ask for the node menu filtered to compatible nodes. Returns the refusal message.
    QString dropWire(const PendingWire& wire, QPointF scenePos);
    void deleteSelection();
    void copySelection();
    void cutSelection();
    // Pastes the clipboard's graph JSON with its top-left node at `scenePos`.
    QStringList pasteClipboard(QPointF scenePos);
    QStringList duplicateSelection();
    // Commits item positions that differ from the model (the end of a drag).
    void commitMoves();

    void nodeItemMoved(NodeItem* item);  // keeps its wires attached during a drag
    void nodeItemActivated(NodeItem* item) { emit nodeActivated(item->id()); }
    bool isDraggingWire() const { return wireItem_ != nullptr; }

signals:
    void statusMessage(const QString& text, int timeoutMs);
    // Opens the node menu at `scenePos`; with a wire, filtered and auto-connecting.
    void nodeMenuRequested(QPointF scenePos, std::optional<PendingWire> wire);
    void nodeActivated(const QString& id);  // double-click: show it in the 2D view

protected:
    void mousePressEvent(QGraphicsSceneMouseEvent* event) override;
    void mouseMoveEvent(QGraphicsSceneMouseEvent* event) override;
    void mouseReleaseEvent(QGraphicsSceneMouseEvent* event) override;
    void mouseDoubleClickEvent(QGraphicsSceneMouseEvent* event) override;
    void drawBackground(QPainter* painter, const QRectF& rect) override;

private:
    void rebuild();
    void syncLayer();  // frames, comments and dots follow the model's layer
    void growSceneRect(const QRectF& itemRect);
    void addNodeItem(const QString& id);
    void removeNodeItem(const QString& id);
    void addWire(const QString& from, const QString& to);
    void removeWire(const QString& to);
    void updateWire(ConnectionItem* wire);
    std::optional<PortHit> portAt(QPointF scenePos) const;
    void refused(const PortHit& where, const QString& message);

    GraphModel* model_;
    BackgroundEvaluator* evaluator_;
    QHash<QString, NodeItem*> nodes_;
    QHash<QString, ConnectionItem*> wires_;  // by input port "node.port"
    QHash<QString, FrameItem*> frames_;
    QHash<QString, CommentItem*> comments_;
    QHash<QString, QVector<RerouteItem*>> dots_;  // by input port, in wire order

    // The wire being dragged.
    ConnectionItem* wireItem_ = nullptr;
    PendingWire wire_;
    std::optional<PortRef> detachedFrom_;  // an input whose wire was picked up
    QPointF wireStart_;
};

}  // namespace mg

#pragma once
// Canvas items of the editor layer (editor_layer.h): frames, comments and reroute dots. Like
// NodeItem they hold only what they draw; gestures end in GraphModel edits made by the scene.
#include <QGraphicsObject>
#include <QPointF>
#include <vector>

#include "editor_layer.h"

namespace mg {

class GraphScene;

// A titled, coloured rectangle behind the nodes. Dragging it drags what lies inside (items
// whose centre is within it); the grip at the bottom-right corner resizes it; double-clicking
// the title renames it; the context menu renames, recolours or deletes.
class FrameItem : public QGraphicsObject {
    Q_OBJECT
public:
    FrameItem(GraphScene* scene, const FrameData& frame);
    enum { Type = UserType + 3 };
    int type() const override { return Type; }
    static constexpr double kTitleHeight = 26.0;
    static constexpr double kGrip = 14.0;

    const QString& id() const { return id_; }
    void setData(const FrameData& frame);  // follow the model
    QRectF frameRect() const { return QRectF(pos(), size_); }
    QRectF boundingRect() const override;
    // Only the title band and the grip take the mouse: a box selection can start inside.
    QPainterPath shape() const override;
    void paint(QPainter* painter, const QStyleOptionGraphicsItem* option, QWidget*) override;
    // Scene position of the resize grip's centre (tests drag it).
    QPointF gripScenePos() const {
        return mapToScene(QPointF(size_.x(), size_.y()) - QPointF(5, 5));
    }
    QPointF titleScenePos() const { return mapToScene(QPointF(size_.x() / 2, kTitleHeight / 2)); }

protected:
    QVariant itemChange(GraphicsItemChange change, const QVariant& value) override;
    void mousePressEvent(QGraphicsSceneMouseEvent* event) override;
    void mouseMoveEvent(QGraphicsSceneMouseEvent* event) override;
    void mouseReleaseEvent(QGraphicsSceneMouseEvent* event) override;
    void mouseDoubleClickEvent(QGraphicsSceneMouseEvent* event) override;
    void contextMenuEvent(QGraphicsSceneContextMenuEvent* event) override;
    void hoverMoveEvent(QGraphicsSceneHoverEvent* event) override;

private:
    bool inGrip(QPointF local) const;

    GraphScene* scene_;
    QString id_;
    QString title_;
    QColor color_;
    QPointF size_;
    // A drag in progress: the items carried along and where they started.
    std::vector<std::pair<QGraphicsItem*, QPointF>> carried_;
    QPointF dragStart_;
    bool resizing_ = false;
};

// A sticky note with free text. Double-click edits the text; the grip at its right edge
// changes the width (the height follows the text).
class CommentItem : public QGraphicsObject {
    Q_OBJECT
public:
    CommentItem(GraphScene* scene, const CommentData& comment);
    enum { Type = UserType + 4 };
    int type() const override { return Type; }

    const QString& id() const { return id_; }
    const QString& text() const { return text_; }
    void setData(const CommentData& comment);
    QRectF boundingRect() const override;
    void paint(QPainter* painter, const QStyleOptionGraphicsItem* option, QWidget*) override;

protected:
    void mouseDoubleClickEvent(QGraphicsSceneMouseEvent* event) override;
    void mousePressEvent(QGraphicsSceneMouseEvent* event) override;
    void mouseMoveEvent(QGraphicsSceneMouseEvent* event) override;
    void mouseReleaseEvent(QGraphicsSceneMouseEvent* event) override;

private:
    double textHeight() const;
    GraphScene* scene_;
    QString id_;
    QString text_;
    double width_ = 200.0;
    bool resizing_ = false;
};

// A reroute dot: one waypoint of a wire, coloured by the type that flows through it.
class RerouteItem : public QGraphicsObject {
    Q_OBJECT
public:
    RerouteItem(GraphScene* scene, const PortRef& input, int index, PortType type);
    enum { Type = UserType + 5 };
    int type() const override { return Type; }
    static constexpr double kRadius = 6.0;

    const PortRef& input() const { return input_; }
    int index() const { return index_; }
    QRectF boundingRect() const override;
    void paint(QPainter* painter, const QStyleOptionGraphicsItem* option, QWidget*) override;

protected:
    QVariant itemChange(GraphicsItemChange change, const QVariant& value) override;

private:
    GraphScene* scene_;
    PortRef input_;
    int index_;
    QColor color_;
};

}  // namespace mg

#pragma once
// NodeItem: how one node looks on the canvas: a header with its label and evaluation state,
// typed coloured ports, and a live thumbnail. It holds no graph data of its own beyond what it
// draws; it reads the model and is told about changes by the scene.
#include <QGraphicsObject>
#include <QImage>
#include <QTimer>
#include <optional>

#include "background_evaluator.h"
#include "graph/graph.h"

namespace mg {

class GraphScene;

struct PortHit {
    PortRef port;
    bool isInput = false;
    PortType type = PortType::Image;
};

class NodeItem : public QGraphicsObject {
    Q_OBJECT
public:
    NodeItem(GraphScene* scene, const QString& id);
    enum { Type = UserType + 1 };
    int type() const override { return Type; }

    const QString& id() const { return id_; }
    QRectF boundingRect() const override;
    void paint(QPainter* painter, const QStyleOptionGraphicsItem* option, QWidget*) override;

    // Scene position of a port's centre.
    QPointF portScenePos(const QString& port, bool isInput) const;
    std::optional<PortHit> portAt(QPointF scenePos) const;

    void refresh();       // re-read label, ports and tooltip from the model
    void syncPosition();  // move to the model's position
    void setThumbnail(const QImage& image);
    bool hasThumbnail() const { return !thumbnail_.isNull(); }
    const QImage& thumbnail() const { return thumbnail_; }
    void setEvalState(NodeState state, const QString& error);
    void setProgress(float fraction);
    NodeState evalState() const { return state_; }
    // Red flash on a port that refused a connection.
    void flashPort(const QString& port, bool isInput);
    bool isFlashing() const { return flashTimer_.isActive(); }

protected:
    QVariant itemChange(GraphicsItemChange change, const QVariant& value) override;
    void mouseDoubleClickEvent(QGraphicsSceneMouseEvent* event) override;

private:
    double height() const;
    bool showsThumbnail() const;

    GraphScene* scene_;
    QString id_;
    QString title_, subtitle_;
    QColor headerColor_;
    std::vector<PortSpec> inputs_, outputs_;
    bool previewable_ = false;
    QImage thumbnail_;
    NodeState state_ = NodeState::Unknown;
    QString error_;
    float progress_ = -1.0f;
    QString flashPort_;
    bool flashInput_ = false;
    QTimer flashTimer_;
};

}  // namespace mg

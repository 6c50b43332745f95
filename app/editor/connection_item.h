#pragma once
// A connection on the canvas: a cubic Bézier from an output port to an input port, coloured
// by the port type. Also used for the wire being dragged (without ports).
#include <QGraphicsPathItem>
#include <QVector>

#include "graph/graph.h"

namespace mg {

class ConnectionItem : public QGraphicsPathItem {
public:
    ConnectionItem(PortType type, std::optional<Connection> connection = {});
    enum { Type = UserType + 2 };
    int type() const override { return Type; }

    const std::optional<Connection>& connection() const { return connection_; }
    void setEnds(QPointF fromOutput, QPointF toInput) { setRoute(fromOutput, {}, toInput); }
    // Through reroute dots: one curve per leg, horizontal tangents at every waypoint.
    void setRoute(QPointF fromOutput, const QVector<QPointF>& waypoints, QPointF toInput);
    // Which leg passes closest to `scenePos` (0: output to first waypoint): where a new
    // waypoint clicked there goes in the waypoint list.
    int legAt(QPointF scenePos) const;
    void setColor(const QColor& colour);
    void paint(QPainter* painter, const QStyleOptionGraphicsItem* option, QWidget*) override;
    QPainterPath shape() const override;  // a wider band, so wires are easy to click

private:
    std::optional<Connection> connection_;
    QVector<QPointF> stops_;  // output, waypoints..., input
    QColor colour_;
};

}  // namespace mg

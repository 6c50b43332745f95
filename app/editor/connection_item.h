#pragma once
// A connection on the canvas: a cubic Bézier from an output port to an input port, coloured
// by the port type. Also used for the wire being dragged (without ports).
#include <QGraphicsPathItem>

#include "graph/graph.h"

namespace mg {

class ConnectionItem : public QGraphicsPathItem {
public:
    ConnectionItem(PortType type, std::optional<Connection> connection = {});
    enum { Type = UserType + 2 };
    int type() const override { return Type; }

    const std::optional<Connection>& connection() const { return connection_; }
    void setEnds(QPointF fromOutput, QPointF toInput);
    void setColor(const QColor& colour);
    void paint(QPainter* painter, const QStyleOptionGraphicsItem* option, QWidget*) override;
    QPainterPath shape() const override;  // a wider band, so wires are easy to click

private:
    std::optional<Connection> connection_;
    QColor colour_;
};

}  // namespace mg

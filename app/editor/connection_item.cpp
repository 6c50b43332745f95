#include "connection_item.h"

#include <QPainter>
#include <QPainterPathStroker>
#include <QStyleOptionGraphicsItem>

#include "canvas_style.h"

namespace mg {

ConnectionItem::ConnectionItem(PortType type, std::optional<Connection> connection)
    : connection_(std::move(connection)), colour_(portColor(type)) {
    setZValue(-1.0);  // under the nodes
    if (connection_) setFlag(ItemIsSelectable);
    setPen(QPen(colour_, 2.2));
}

void ConnectionItem::setEnds(QPointF a, QPointF b) {
    // Horizontal tangents: wires leave outputs to the right and enter inputs from the left.
    const double dx = std::max(40.0, std::abs(b.x() - a.x()) * 0.5);
    QPainterPath path(a);
    path.cubicTo(a + QPointF(dx, 0), b - QPointF(dx, 0), b);
    setPath(path);
}

void ConnectionItem::setColor(const QColor& colour) {
    colour_ = colour;
    update();
}

QPainterPath ConnectionItem::shape() const {
    QPainterPathStroker stroker;
    stroker.setWidth(10.0);
    return stroker.createStroke(path());
}

void ConnectionItem::paint(QPainter* painter, const QStyleOptionGraphicsItem*, QWidget*) {
    painter->setRenderHint(QPainter::Antialiasing);
    if (isSelected()) {
        painter->setPen(QPen(QColor(255, 200, 80), 4.0));
        painter->drawPath(path());
    }
    QPen pen(colour_, 2.2);
    if (!connection_) pen.setStyle(Qt::DashLine);
    painter->setPen(pen);
    painter->setBrush(Qt::NoBrush);
    painter->drawPath(path());
}

}  // namespace mg

#include "connection_item.h"

#include <QPainter>
#include <QPainterPathStroker>
#include <QStyleOptionGraphicsItem>
#include <cmath>

#include "canvas_style.h"

namespace mg {

ConnectionItem::ConnectionItem(PortType type, std::optional<Connection> connection)
    : connection_(std::move(connection)), colour_(portColor(type)) {
    setZValue(-1.0);  // under the nodes
    if (connection_) setFlag(ItemIsSelectable);
    setPen(QPen(colour_, 2.2));
}

namespace {
void addLeg(QPainterPath& path, QPointF a, QPointF b) {
    // Horizontal tangents: wires leave outputs to the right and enter inputs from the left.
    const double dx = std::max(40.0, std::abs(b.x() - a.x()) * 0.5);
    path.cubicTo(a + QPointF(dx, 0), b - QPointF(dx, 0), b);
}
}  // namespace

void ConnectionItem::setRoute(QPointF a, const QVector<QPointF>& waypoints, QPointF b) {
    stops_.clear();
    stops_ << a << waypoints << b;
    QPainterPath path(a);
    for (int i = 1; i < stops_.size(); ++i) addLeg(path, stops_[i - 1], stops_[i]);
    setPath(path);
}

int ConnectionItem::legAt(QPointF scenePos) const {
    const QPointF p = mapFromScene(scenePos);
    int best = 0;
    double bestDistance = INFINITY;
    for (int i = 1; i < stops_.size(); ++i) {
        QPainterPath leg(stops_[i - 1]);
        addLeg(leg, stops_[i - 1], stops_[i]);
        for (int k = 0; k <= 32; ++k) {
            const QPointF d = leg.pointAtPercent(k / 32.0) - p;
            const double dist = d.x() * d.x() + d.y() * d.y();
            if (dist < bestDistance) {
                bestDistance = dist;
                best = i - 1;
            }
        }
    }
    return best;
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

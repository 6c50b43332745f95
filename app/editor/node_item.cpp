#include "node_item.h"

#include <QGraphicsSceneMouseEvent>
#include <QPainter>
#include <QStyleOptionGraphicsItem>

#include "canvas_style.h"
#include "graph_scene.h"

namespace mg {

using namespace canvas;

namespace {
bool previewableType(PortType t) {
    return t == PortType::Image || t == PortType::SiteSet || t == PortType::CoordMap;
}
}  // namespace

NodeItem::NodeItem(GraphScene* scene, const QString& id) : scene_(scene), id_(id) {
    setFlags(ItemIsMovable | ItemIsSelectable | ItemSendsGeometryChanges);
    setAcceptHoverEvents(true);
    setCacheMode(DeviceCoordinateCache);  // repaint only when something changes
    flashTimer_.setSingleShot(true);
    flashTimer_.setInterval(700);
    connect(&flashTimer_, &QTimer::timeout, this, [this] { update(); });
    refresh();
    syncPosition();
}

void NodeItem::syncPosition() {
    const glm::dvec2 p = scene_->model()->graph().node(GraphModel::s(id_)).position;
    setPos(p.x, p.y);
}

void NodeItem::refresh() {
    const Graph& g = scene_->model()->graph();
    const NodeInstance& n = g.node(GraphModel::s(id_));
    const NodeDef& def = g.defOf(n.id);
    prepareGeometryChange();
    inputs_ = def.inputs;
    outputs_ = def.outputs;
    previewable_ = false;
    for (const auto& o : outputs_) previewable_ |= previewableType(o.type);
    title_ = GraphModel::q(n.name.empty() ? (def.label.empty() ? def.type : def.label) : n.name);
    subtitle_ = id_;
    headerColor_ = categoryColor(GraphModel::q(def.category));
    QString tip = QStringLiteral("<b>%1</b> (%2)<br>%3")
                      .arg(id_.toHtmlEscaped(), GraphModel::q(def.type),
                           GraphModel::q(def.description).toHtmlEscaped());
    if (state_ == NodeState::Error)
        tip += QStringLiteral("<br><span style='color:#ff6060'>%1</span>")
                   .arg(error_.toHtmlEscaped());
    setToolTip(tip);
    update();
}

bool NodeItem::showsThumbnail() const {
    return previewable_ && scene_->evaluator() && scene_->evaluator()->thumbnailsEnabled();
}

double NodeItem::height() const {
    const size_t rows = std::max<size_t>(std::max(inputs_.size(), outputs_.size()), 1);
    double h = kHeaderHeight + rows * kPortRow + 6.0;
    if (showsThumbnail()) h += kThumbnailSize + 8.0;
    return h;
}

QRectF NodeItem::boundingRect() const {
    // Room for the port circles that stick out and the selection outline.
    return QRectF(-kPortRadius - 2, -2, kNodeWidth + 2 * kPortRadius + 4, height() + 4);
}

QPointF NodeItem::portScenePos(const QString& port, bool isInput) const {
    const auto& ports = isInput ? inputs_ : outputs_;
    for (size_t i = 0; i < ports.size(); ++i)
        if (GraphModel::q(ports[i].name) == port)
            return mapToScene(QPointF(isInput ? 0.0 : kNodeWidth,
                                      kHeaderHeight + (i + 0.5) * kPortRow + 3.0));
    return mapToScene(QPointF(isInput ? 0.0 : kNodeWidth, kHeaderHeight * 0.5));
}

std::optional<PortHit> NodeItem::portAt(QPointF scenePos) const {
    for (int side = 0; side < 2; ++side) {
        const bool isInput = side == 0;
        for (const auto& p : isInput ? inputs_ : outputs_) {
            const QPointF d = portScenePos(GraphModel::q(p.name), isInput) - scenePos;
            if (d.x() * d.x() + d.y() * d.y() <= kPortHitRadius * kPortHitRadius)
                return PortHit{{GraphModel::s(id_), p.name}, isInput, p.type};
        }
    }
    return std::nullopt;
}

void NodeItem::setThumbnail(const QImage& image) {
    thumbnail_ = image;
    update();
}

void NodeItem::setEvalState(NodeState state, const QString& error) {
    if (state_ == state && error_ == error) return;
    const bool errorChanged = error_ != error || (state_ == NodeState::Error) != (state == NodeState::Error);
    state_ = state;
    error_ = error;
    if (state != NodeState::Computing) progress_ = -1.0f;
    if (errorChanged) refresh();  // tooltip
    update();
}

void NodeItem::setProgress(float fraction) {
    progress_ = fraction;
    update();
}

void NodeItem::flashPort(const QString& port, bool isInput) {
    flashPort_ = port;
    flashInput_ = isInput;
    flashTimer_.start();
    update();
}

void NodeItem::paint(QPainter* p, const QStyleOptionGraphicsItem* option, QWidget*) {
    const double lod = option->levelOfDetailFromTransform(p->worldTransform());
    const double h = height();
    const QRectF body(0, 0, kNodeWidth, h);
    const QColor header = state_ == NodeState::Error ? QColor(170, 40, 40) : headerColor_;

    if (lod < kDetailZoom) {
        // Zoomed out: a plain box, no text, no ports.
        p->setPen(isSelected() ? QPen(QColor(255, 170, 40), 3.0 / lod) : Qt::NoPen);
        p->setBrush(header);
        p->drawRect(body);
        return;
    }

    p->setRenderHint(QPainter::Antialiasing);
    p->setPen(Qt::NoPen);
    p->setBrush(QColor(42, 44, 50, 235));
    p->drawRoundedRect(body, 6, 6);
    // Header
    QPainterPath headerPath;
    headerPath.addRoundedRect(QRectF(0, 0, kNodeWidth, kHeaderHeight), 6, 6);
    headerPath.addRect(QRectF(0, kHeaderHeight - 6, kNodeWidth, 6));
    p->setBrush(header);
    p->drawPath(headerPath.simplified());

    QFont font = p->font();
    font.setPointSizeF(9.0);
    font.setBold(true);
    p->setFont(font);
    p->setPen(Qt::white);
    p->drawText(QRectF(8, 0, kNodeWidth - 40, kHeaderHeight), Qt::AlignVCenter | Qt::AlignLeft,
                p->fontMetrics().elidedText(title_, Qt::ElideRight, int(kNodeWidth - 60)));
    font.setBold(false);
    font.setPointSizeF(7.5);
    p->setFont(font);
    p->setPen(QColor(230, 230, 230, 170));
    p->drawText(QRectF(8, 0, kNodeWidth - 24, kHeaderHeight), Qt::AlignVCenter | Qt::AlignRight,
                p->fontMetrics().elidedText(subtitle_, Qt::ElideLeft, 60));

    // State lamp at the right of the header.
    const QPointF lamp(kNodeWidth - 11, kHeaderHeight * 0.5);
    switch (state_) {
        case NodeState::Cached:
            p->setPen(Qt::NoPen);
            p->setBrush(QColor(110, 220, 110));
            p->drawEllipse(lamp, 3.5, 3.5);
            break;
        case NodeState::Pending:
        case NodeState::Computing:
            p->setPen(QPen(QColor(255, 190, 60), 1.5));
            p->setBrush(Qt::NoBrush);
            p->drawEllipse(lamp, 3.5, 3.5);
            break;
        case NodeState::Error:
            p->setPen(Qt::NoPen);
            p->setBrush(QColor(255, 120, 120));
            p->drawEllipse(lamp, 3.5, 3.5);
            break;
        default: break;
    }
    if (state_ == NodeState::Computing && progress_ >= 0.0f) {
        p->setPen(Qt::NoPen);
        p->setBrush(QColor(0, 0, 0, 120));
        p->drawRect(QRectF(0, kHeaderHeight - 4, kNodeWidth, 4));
        p->setBrush(QColor(255, 190, 60));
        p->drawRect(QRectF(0, kHeaderHeight - 4, kNodeWidth * std::clamp(progress_, 0.0f, 1.0f), 4));
    }

    // Ports
    font.setPointSizeF(8.0);
    p->setFont(font);
    for (int side = 0; side < 2; ++side) {
        const bool isInput = side == 0;
        const auto& ports = isInput ? inputs_ : outputs_;
        for (size_t i = 0; i < ports.size(); ++i) {
            const double y = kHeaderHeight + (i + 0.5) * kPortRow + 3.0;
            const QPointF c(isInput ? 0.0 : kNodeWidth, y);
            const QString name = GraphModel::q(ports[i].name);
            const bool flashing =
                flashTimer_.isActive() && flashPort_ == name && flashInput_ == isInput;
            p->setPen(QPen(flashing ? QColor(255, 60, 60) : QColor(20, 20, 20), flashing ? 3 : 1));
            QColor fill = portColor(ports[i].type);
            if (isInput && ports[i].optional) fill = fill.darker(140);
            p->setBrush(flashing ? QColor(255, 60, 60) : fill);
            p->drawEllipse(c, flashing ? kPortRadius + 2 : kPortRadius,
                           flashing ? kPortRadius + 2 : kPortRadius);
            p->setPen(QColor(215, 215, 215));
            // A label may use the whole row when the other side has no port there.
            const bool alone = (isInput ? outputs_.size() : inputs_.size()) <= i;
            const double w = alone ? kNodeWidth - 20 : kNodeWidth / 2 - 12;
            const QRectF text = isInput ? QRectF(10, y - kPortRow / 2, w, kPortRow)
                                        : QRectF(kNodeWidth - 10 - w, y - kPortRow / 2, w,
                                                 kPortRow);
            p->drawText(text, Qt::AlignVCenter | (isInput ? Qt::AlignLeft : Qt::AlignRight),
                        name);
        }
    }

    if (showsThumbnail()) {
        const QRectF area((kNodeWidth - kThumbnailSize) / 2, h - kThumbnailSize - 8,
                          kThumbnailSize, kThumbnailSize);
        p->setPen(QPen(QColor(20, 20, 20), 1));
        p->setBrush(QColor(28, 28, 32));
        p->drawRect(area);
        if (!thumbnail_.isNull()) {
            QSizeF s = thumbnail_.size().scaled(area.size().toSize(), Qt::KeepAspectRatio);
            QRectF r(area.center() - QPointF(s.width() / 2, s.height() / 2), s);
            p->drawImage(r, thumbnail_);
        }
    }

    p->setBrush(Qt::NoBrush);
    if (isSelected()) {
        p->setPen(QPen(QColor(255, 170, 40), 2.0));
        p->drawRoundedRect(body, 6, 6);
    } else if (state_ == NodeState::Error) {
        p->setPen(QPen(QColor(220, 60, 60), 1.5));
        p->drawRoundedRect(body, 6, 6);
    }
}

QVariant NodeItem::itemChange(GraphicsItemChange change, const QVariant& value) {
    if (change == ItemPositionHasChanged) scene_->nodeItemMoved(this);
    return QGraphicsObject::itemChange(change, value);
}

void NodeItem::mouseDoubleClickEvent(QGraphicsSceneMouseEvent* event) {
    scene_->nodeItemActivated(this);
    event->accept();
}

}  // namespace mg

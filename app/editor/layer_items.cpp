#include "layer_items.h"

#include <QGraphicsSceneMouseEvent>
#include <QMenu>
#include <QPainter>
#include <QStyleOptionGraphicsItem>

#include "canvas_style.h"
#include "graph_scene.h"

namespace mg {

namespace {
QString qs(const std::string& s) { return QString::fromStdString(s); }
constexpr double kCommentPad = 8.0;
constexpr double kCommentGrip = 8.0;
}  // namespace

// ---------------------------------------------------------------------------------- FrameItem

FrameItem::FrameItem(GraphScene* scene, const FrameData& frame) : scene_(scene) {
    setFlags(ItemIsMovable | ItemIsSelectable | ItemSendsGeometryChanges);
    setAcceptHoverEvents(true);
    setZValue(-10.0);  // behind wires and nodes
    setData(frame);
}

void FrameItem::setData(const FrameData& frame) {
    id_ = qs(frame.id);
    title_ = qs(frame.title);
    color_ = frameColor(frame);
    const QPointF size(frame.size.x, frame.size.y);
    if (size != size_) {
        prepareGeometryChange();
        size_ = size;
    }
    setPos(frame.position.x, frame.position.y);
    update();
}

QRectF FrameItem::boundingRect() const {
    return QRectF(QPointF(0, 0), QSizeF(size_.x(), size_.y())).adjusted(-2, -2, 2, 2);
}

QPainterPath FrameItem::shape() const {
    QPainterPath path;
    path.addRect(QRectF(0, 0, size_.x(), kTitleHeight));
    path.addRect(QRectF(size_.x() - kGrip, size_.y() - kGrip, kGrip, kGrip));
    return path;
}

bool FrameItem::inGrip(QPointF local) const {
    return local.x() >= size_.x() - kGrip && local.y() >= size_.y() - kGrip;
}

void FrameItem::paint(QPainter* p, const QStyleOptionGraphicsItem* option, QWidget*) {
    const double lod = option->levelOfDetailFromTransform(p->worldTransform());
    const QRectF body(0, 0, size_.x(), size_.y());
    p->setRenderHint(QPainter::Antialiasing);
    QColor fill = color_;
    fill.setAlpha(48);
    QColor border = color_.lighter(140);
    if (isSelected()) border = QColor(255, 170, 40);
    p->setPen(QPen(border, isSelected() ? 2.0 : 1.0));
    p->setBrush(fill);
    p->drawRoundedRect(body, 6, 6);
    QPainterPath header;
    header.addRoundedRect(QRectF(0, 0, size_.x(), kTitleHeight), 6, 6);
    header.addRect(QRectF(0, kTitleHeight - 6, size_.x(), 6));
    QColor band = color_;
    band.setAlpha(215);
    p->setPen(Qt::NoPen);
    p->setBrush(band);
    p->drawPath(header.simplified());
    if (lod < canvas::kDetailZoom) return;

    QFont font = p->font();
    font.setPointSizeF(10.0);
    font.setBold(true);
    p->setFont(font);
    p->setPen(Qt::white);
    p->drawText(QRectF(10, 0, size_.x() - 20, kTitleHeight), Qt::AlignVCenter | Qt::AlignLeft,
                p->fontMetrics().elidedText(title_, Qt::ElideRight, int(size_.x() - 20)));
    // The resize grip: three short diagonals in the corner.
    p->setPen(QPen(color_.lighter(170), 1.2));
    for (int k = 1; k <= 3; ++k) {
        const double d = 3.5 * k;
        p->drawLine(QPointF(size_.x() - d - 2, size_.y() - 2),
                    QPointF(size_.x() - 2, size_.y() - d - 2));
    }
}

QVariant FrameItem::itemChange(GraphicsItemChange change, const QVariant& value) {
    if (change == ItemPositionHasChanged && !carried_.empty()) {
        const QPointF delta = pos() - dragStart_;
        for (auto& [item, start] : carried_) item->setPos(start + delta);
    }
    return QGraphicsObject::itemChange(change, value);
}

void FrameItem::mousePressEvent(QGraphicsSceneMouseEvent* event) {
    carried_.clear();
    if (event->button() == Qt::LeftButton && inGrip(event->pos())) {
        resizing_ = true;
        event->accept();
        return;
    }
    if (event->button() == Qt::LeftButton) {
        // What lies inside moves with the frame (unless selected: Qt moves those already).
        const QRectF area = frameRect();
        for (QGraphicsItem* item : scene()->items(area)) {
            if (item == this || item->isSelected() || item->parentItem()) continue;
            const int t = item->type();
            const QRectF r = item->sceneBoundingRect();
            const bool inside = t == FrameItem::Type ? area.contains(r)
                                                     : area.contains(r.center());
            if (inside && (t == NodeItem::Type || t == CommentItem::Type ||
                           t == RerouteItem::Type || t == FrameItem::Type))
                carried_.push_back({item, item->pos()});
        }
        dragStart_ = pos();
    }
    QGraphicsObject::mousePressEvent(event);
}

void FrameItem::mouseMoveEvent(QGraphicsSceneMouseEvent* event) {
    if (resizing_) {
        prepareGeometryChange();
        size_ = QPointF(std::max(80.0, event->pos().x() + 4), std::max(60.0, event->pos().y() + 4));
        update();
        event->accept();
        return;
    }
    QGraphicsObject::mouseMoveEvent(event);
}

void FrameItem::mouseReleaseEvent(QGraphicsSceneMouseEvent* event) {
    if (resizing_) {
        resizing_ = false;
        scene_->frameResized(id_, frameRect());
        event->accept();
        return;
    }
    QGraphicsObject::mouseReleaseEvent(event);
    carried_.clear();
}

void FrameItem::mouseDoubleClickEvent(QGraphicsSceneMouseEvent* event) {
    if (event->pos().y() <= kTitleHeight) scene_->editFrameTitle(id_);
    event->accept();
}

void FrameItem::contextMenuEvent(QGraphicsSceneContextMenuEvent* event) {
    QMenu menu;
    menu.addAction(tr("Rename…"), [this] { scene_->editFrameTitle(id_); });
    QMenu* colours = menu.addMenu(tr("Colour"));
    for (const auto& [name, hex] : framePalette()) {
        QPixmap swatch(12, 12);
        swatch.fill(QColor(hex));
        const QString id = id_, colour = hex;
        GraphModel* model = scene_->model();
        colours->addAction(QIcon(swatch), name,
                           [model, id, colour] { model->setFrameColor(id, colour); });
    }
    menu.addSeparator();
    const QString id = id_;
    GraphModel* model = scene_->model();
    menu.addAction(tr("Delete frame"), [model, id] { model->deleteItems({}, {}, {id}, {}); });
    menu.exec(event->screenPos());
    event->accept();
}

void FrameItem::hoverMoveEvent(QGraphicsSceneHoverEvent* event) {
    setCursor(inGrip(event->pos()) ? Qt::SizeFDiagCursor : Qt::ArrowCursor);
}

// -------------------------------------------------------------------------------- CommentItem

CommentItem::CommentItem(GraphScene* scene, const CommentData& comment) : scene_(scene) {
    setFlags(ItemIsMovable | ItemIsSelectable | ItemSendsGeometryChanges);
    setZValue(-5.0);  // above frames, under wires and nodes
    setData(comment);
}

void CommentItem::setData(const CommentData& comment) {
    prepareGeometryChange();
    id_ = qs(comment.id);
    text_ = qs(comment.text);
    width_ = comment.width;
    setPos(comment.position.x, comment.position.y);
    update();
}

double CommentItem::textHeight() const {
    QFont font;
    font.setPointSizeF(9.5);
    const QFontMetricsF fm(font);
    const QRectF r = fm.boundingRect(QRectF(0, 0, width_ - 2 * kCommentPad, 1e6),
                                     Qt::TextWordWrap,
                                     text_.isEmpty() ? QStringLiteral(" ") : text_);
    return r.height();
}

QRectF CommentItem::boundingRect() const {
    return QRectF(0, 0, width_, textHeight() + 2 * kCommentPad).adjusted(-2, -2, 2, 2);
}

void CommentItem::paint(QPainter* p, const QStyleOptionGraphicsItem* option, QWidget*) {
    const double lod = option->levelOfDetailFromTransform(p->worldTransform());
    const QRectF body(0, 0, width_, textHeight() + 2 * kCommentPad);
    p->setRenderHint(QPainter::Antialiasing);
    p->setPen(isSelected() ? QPen(QColor(255, 170, 40), 2.0) : QPen(QColor(120, 105, 50), 1.0));
    p->setBrush(QColor(236, 214, 120, 235));
    p->drawRoundedRect(body, 4, 4);
    if (lod < canvas::kDetailZoom) return;
    QFont font = p->font();
    font.setPointSizeF(9.5);
    p->setFont(font);
    p->setPen(QColor(40, 34, 18));
    p->drawText(body.adjusted(kCommentPad, kCommentPad, -kCommentPad, -kCommentPad),
                Qt::TextWordWrap | Qt::AlignLeft | Qt::AlignTop, text_);
}

void CommentItem::mouseDoubleClickEvent(QGraphicsSceneMouseEvent* event) {
    scene_->editCommentText(id_);
    event->accept();
}

void CommentItem::mousePressEvent(QGraphicsSceneMouseEvent* event) {
    if (event->button() == Qt::LeftButton && event->pos().x() >= width_ - kCommentGrip) {
        resizing_ = true;
        event->accept();
        return;
    }
    QGraphicsObject::mousePressEvent(event);
}

void CommentItem::mouseMoveEvent(QGraphicsSceneMouseEvent* event) {
    if (resizing_) {
        prepareGeometryChange();
        width_ = std::max(60.0, event->pos().x() + 2);
        update();
        event->accept();
        return;
    }
    QGraphicsObject::mouseMoveEvent(event);
}

void CommentItem::mouseReleaseEvent(QGraphicsSceneMouseEvent* event) {
    if (resizing_) {
        resizing_ = false;
        scene_->model()->setCommentWidth(id_, width_);
        event->accept();
        return;
    }
    QGraphicsObject::mouseReleaseEvent(event);
}

// -------------------------------------------------------------------------------- RerouteItem

RerouteItem::RerouteItem(GraphScene* scene, const PortRef& input, int index, PortType type)
    : scene_(scene), input_(input), index_(index), color_(portColor(type)) {
    setFlags(ItemIsMovable | ItemIsSelectable | ItemSendsGeometryChanges);
    setZValue(0.5);  // over its wire, under the nodes
    setToolTip(QObject::tr("Reroute (%1) into %2")
                   .arg(qs(std::string(portTypeName(type))), qs(input.str())));
}

QRectF RerouteItem::boundingRect() const {
    const double r = kRadius + 3;
    return QRectF(-r, -r, 2 * r, 2 * r);
}

void RerouteItem::paint(QPainter* p, const QStyleOptionGraphicsItem*, QWidget*) {
    p->setRenderHint(QPainter::Antialiasing);
    p->setPen(isSelected() ? QPen(QColor(255, 170, 40), 2.5) : QPen(QColor(20, 20, 20), 1.2));
    p->setBrush(color_);
    p->drawEllipse(QPointF(0, 0), kRadius, kRadius);
}

QVariant RerouteItem::itemChange(GraphicsItemChange change, const QVariant& value) {
    if (change == ItemPositionHasChanged) scene_->rerouteMoved(this);
    return QGraphicsObject::itemChange(change, value);
}

}  // namespace mg

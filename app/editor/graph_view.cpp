#include "graph_view.h"

#include <QAction>
#include <QKeyEvent>
#include <QScrollBar>
#include <QWheelEvent>
#include <cmath>

namespace mg {

GraphView::GraphView(GraphScene* scene, QWidget* parent) : QGraphicsView(scene, parent), scene_(scene) {
    setRenderHints(QPainter::Antialiasing | QPainter::TextAntialiasing |
                   QPainter::SmoothPixmapTransform);
    setDragMode(QGraphicsView::RubberBandDrag);
    setRubberBandSelectionMode(Qt::IntersectsItemShape);
    setViewportUpdateMode(QGraphicsView::SmartViewportUpdate);
    setTransformationAnchor(QGraphicsView::AnchorUnderMouse);
    setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(true);

    auto makeAction = [this](const QString& text, const QKeySequence& key, auto slot) {
        auto* a = new QAction(text, this);
        a->setShortcut(key);
        a->setShortcutContext(Qt::WidgetWithChildrenShortcut);
        connect(a, &QAction::triggered, this, slot);
        addAction(a);
        return a;
    };
    copy_ = makeAction(tr("&Copy"), QKeySequence::Copy, [this] { scene_->copySelection(); });
    cut_ = makeAction(tr("Cu&t"), QKeySequence::Cut, [this] { scene_->cutSelection(); });
    paste_ = makeAction(tr("&Paste"), QKeySequence::Paste,
                        [this] { scene_->pasteClipboard(cursorScenePos()); });
    duplicate_ = makeAction(tr("&Duplicate"), QKeySequence(Qt::CTRL | Qt::Key_D),
                            [this] { scene_->duplicateSelection(); });
    delete_ = makeAction(tr("De&lete"), QKeySequence::Delete, [this] { scene_->deleteSelection(); });
    frame_ = makeAction(tr("&Frame All"), QKeySequence(Qt::Key_F), [this] {
        if (scene_->selectedItems().isEmpty())
            frameAll();
        else
            frameSelection();
    });

    addFrame_ = makeAction(tr("Add F&rame"), QKeySequence(Qt::SHIFT | Qt::Key_F), [this] {
        const QString id = scene_->addFrame(cursorScenePos());
        if (!id.isEmpty()) {
            scene_->clearSelection();
            scene_->selectLayerItems({id});
        }
    });
    addComment_ = makeAction(tr("Add C&omment"), QKeySequence(Qt::SHIFT | Qt::Key_C),
                             [this] { scene_->addComment(cursorScenePos()); });

    connect(scene_, &GraphScene::nodeMenuRequested, this,
            [this](QPointF at, std::optional<PendingWire> wire) { openNodeMenu(at, wire); });
}

QPointF GraphView::cursorScenePos() const {
    const QPoint local = viewport()->mapFromGlobal(QCursor::pos());
    if (viewport()->rect().contains(local)) return mapToScene(local);
    return mapToScene(viewport()->rect().center());
}

void GraphView::setZoom(double z) {
    z = std::clamp(z, 0.05, 4.0);
    const double factor = z / zoom();
    scale(factor, factor);
}

void GraphView::frameAll() {
    QRectF box;
    for (const auto& n : scene_->model()->graph().nodes())
        if (auto* item = scene_->nodeItem(GraphModel::q(n.id)))
            box |= item->sceneBoundingRect();
    for (const auto& f : scene_->model()->layer().frames)
        if (auto* item = scene_->frameItem(GraphModel::q(f.id))) box |= item->sceneBoundingRect();
    if (box.isNull()) return;
    fitInView(box.adjusted(-60, -60, 60, 60), Qt::KeepAspectRatio);
    if (zoom() > 1.5) setZoom(1.5);  // a single node should not fill the screen
}

void GraphView::frameSelection() {
    QRectF box;
    for (auto* item : scene_->selectedItems()) box |= item->sceneBoundingRect();
    if (box.isNull()) return frameAll();
    fitInView(box.adjusted(-60, -60, 60, 60), Qt::KeepAspectRatio);
    if (zoom() > 1.5) setZoom(1.5);
}

NodeMenu* GraphView::openNodeMenu(QPointF scenePos, std::optional<PendingWire> wire) {
    if (menu_) menu_->close();
    menu_ = new NodeMenu(scene_->model()->registry(), wire, this);
    connect(menu_, &NodeMenu::typeChosen, this, [this, scenePos, wire](const QString& type) {
        QString id;
        const QString problem = scene_->model()->addNode(type, scenePos, &id, wire);
        if (!problem.isEmpty())
            emit scene_->statusMessage(problem, 6000);
        else
            scene_->selectNodes({id});
    });
    menu_->popupAt(mapToGlobal(mapFromScene(scenePos)));
    return menu_;
}

bool GraphView::event(QEvent* e) {
    if (e->type() == QEvent::KeyPress) {
        auto* key = static_cast<QKeyEvent*>(e);
        if (key->key() == Qt::Key_Tab && key->modifiers() == Qt::NoModifier) {
            openNodeMenu(cursorScenePos());
            return true;
        }
    }
    return QGraphicsView::event(e);
}

void GraphView::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_Space && e->modifiers() == Qt::NoModifier) {
        openNodeMenu(cursorScenePos());
        return;
    }
    // The same keys as the actions, for when no shortcut fired (a view outside a main window).
    if (e->key() == Qt::Key_Backspace || e->key() == Qt::Key_Delete) {
        scene_->deleteSelection();
        return;
    }
    if (e->key() == Qt::Key_F && e->modifiers() == Qt::NoModifier) {
        frame_->trigger();
        return;
    }
    QGraphicsView::keyPressEvent(e);
}

void GraphView::wheelEvent(QWheelEvent* e) {
    const double steps = e->angleDelta().y() / 120.0;
    if (steps == 0.0) return;
    setZoom(zoom() * std::pow(1.18, steps));
}

void GraphView::mousePressEvent(QMouseEvent* e) {
    if (e->button() == Qt::MiddleButton) {
        panning_ = true;
        panLast_ = e->pos();
        setCursor(Qt::ClosedHandCursor);
        e->accept();
        return;
    }
    QGraphicsView::mousePressEvent(e);
}

void GraphView::mouseMoveEvent(QMouseEvent* e) {
    if (panning_) {
        const QPoint d = e->pos() - panLast_;
        panLast_ = e->pos();
        horizontalScrollBar()->setValue(horizontalScrollBar()->value() - d.x());
        verticalScrollBar()->setValue(verticalScrollBar()->value() - d.y());
        e->accept();
        return;
    }
    QGraphicsView::mouseMoveEvent(e);
}

void GraphView::mouseReleaseEvent(QMouseEvent* e) {
    if (panning_ && e->button() == Qt::MiddleButton) {
        panning_ = false;
        unsetCursor();
        e->accept();
        return;
    }
    QGraphicsView::mouseReleaseEvent(e);
}

}  // namespace mg

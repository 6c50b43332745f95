#include "graph_scene.h"

#include <QApplication>
#include <QClipboard>
#include <QGraphicsSceneMouseEvent>
#include <QGraphicsView>
#include <QInputDialog>
#include <QMimeData>
#include <QSet>
#include <QPainter>
#include <cmath>
#include <utility>

#include "canvas_style.h"
#include "graph/graph_file.h"

namespace mg {

namespace {
const char* kGraphMime = "application/x-mesograph-graph";

PortRef portFromText(const QString& text) {
    return PortRef::parse(GraphModel::s(text)).value_or(PortRef{});
}
}  // namespace

GraphScene::GraphScene(GraphModel* model, BackgroundEvaluator* evaluator, QObject* parent)
    : QGraphicsScene(parent), model_(model), evaluator_(evaluator) {
    setSceneRect(-5000, -5000, 10000, 10000);
    setItemIndexMethod(QGraphicsScene::BspTreeIndex);
    connect(model_, &GraphModel::nodeAdded, this, &GraphScene::addNodeItem);
    connect(model_, &GraphModel::nodeRemoved, this, &GraphScene::removeNodeItem);
    connect(model_, &GraphModel::connectionAdded, this, &GraphScene::addWire);
    connect(model_, &GraphModel::connectionRemoved, this,
            [this](const QString&, const QString& to) { removeWire(to); });
    connect(model_, &GraphModel::positionChanged, this, [this](const QString& id) {
        if (auto* item = nodes_.value(id)) item->syncPosition();
    });
    connect(model_, &GraphModel::nodeRenamed, this, [this](const QString& id) {
        if (auto* item = nodes_.value(id)) item->refresh();
    });
    connect(model_, &GraphModel::graphReset, this, &GraphScene::rebuild);
    connect(model_, &GraphModel::layerChanged, this, &GraphScene::syncLayer);
    askText = [this](const QString& title, const QString& label, const QString& current,
                     bool multiLine) -> std::optional<QString> {
        QWidget* parent = views().isEmpty() ? nullptr : views().front();
        bool ok = false;
        const QString text =
            multiLine ? QInputDialog::getMultiLineText(parent, title, label, current, &ok)
                      : QInputDialog::getText(parent, title, label, QLineEdit::Normal, current,
                                              &ok);
        if (!ok) return std::nullopt;
        return text;
    };
    if (evaluator_) {
        connect(evaluator_, &BackgroundEvaluator::nodeStateChanged, this, [this](const QString& id) {
            if (auto* item = nodes_.value(id))
                item->setEvalState(evaluator_->state(id), evaluator_->errorOf(id));
        });
        connect(evaluator_, &BackgroundEvaluator::nodeProgress, this,
                [this](const QString& id, float f) {
                    if (auto* item = nodes_.value(id)) item->setProgress(f);
                });
        connect(evaluator_, &BackgroundEvaluator::thumbnailReady, this,
                [this](const QString& id, const QImage& image) {
                    if (auto* item = nodes_.value(id)) item->setThumbnail(image);
                });
    }
    rebuild();
}

GraphScene::~GraphScene() {
    // Items go while our tables still exist, and without selectionChanged reaching a window
    // that is being destroyed.
    blockSignals(true);
    wires_.clear();
    nodes_.clear();
    frames_.clear();
    comments_.clear();
    dots_.clear();
    clear();
}

void GraphScene::rebuild() {
    // Forget the items before deleting them: deletion may emit selectionChanged.
    const auto wires = std::exchange(wires_, {});
    const auto nodes = std::exchange(nodes_, {});
    for (auto* w : wires) delete w;
    for (auto* n : nodes) delete n;
    for (const auto& n : model_->graph().nodes()) addNodeItem(GraphModel::q(n.id));
    for (const auto& c : model_->graph().connections())
        addWire(GraphModel::q(c.from.str()), GraphModel::q(c.to.str()));
    syncLayer();
}

void GraphScene::syncLayer() {
    const EditorLayer& layer = model_->layer();
    // Frames and comments are updated in place (an item may be under the mouse).
    QSet<QString> keep;
    for (const auto& f : layer.frames) {
        const QString id = GraphModel::q(f.id);
        keep.insert(id);
        if (auto* item = frames_.value(id)) {
            item->setData(f);
        } else {
            item = new FrameItem(this, f);
            frames_.insert(id, item);
            addItem(item);
        }
        growSceneRect(frames_.value(id)->sceneBoundingRect());
    }
    for (auto it = frames_.begin(); it != frames_.end();)
        if (!keep.contains(it.key())) {
            delete it.value();
            it = frames_.erase(it);
        } else {
            ++it;
        }
    keep.clear();
    for (const auto& c : layer.comments) {
        const QString id = GraphModel::q(c.id);
        keep.insert(id);
        if (auto* item = comments_.value(id)) {
            item->setData(c);
        } else {
            item = new CommentItem(this, c);
            comments_.insert(id, item);
            addItem(item);
        }
    }
    for (auto it = comments_.begin(); it != comments_.end();)
        if (!keep.contains(it.key())) {
            delete it.value();
            it = comments_.erase(it);
        } else {
            ++it;
        }

    // Reroute dots: reuse items by (input, index), so a selection survives an edit.
    QHash<QString, QVector<RerouteItem*>> old = std::exchange(dots_, {});
    for (const auto& r : layer.reroutes) {
        const QString key = GraphModel::q(r.to.str());
        QVector<RerouteItem*> items = old.take(key);
        const Graph& g = model_->graph();
        const PortSpec* out = g.hasNode(r.from.node) ? g.defOf(r.from.node).output(r.from.port)
                                                     : nullptr;
        const PortType type = out ? out->type : PortType::Image;
        while (items.size() > int(r.points.size())) delete items.takeLast();
        for (int i = 0; i < int(r.points.size()); ++i) {
            if (i >= items.size()) {
                items << new RerouteItem(this, r.to, i, type);
                addItem(items.back());
            }
            items[i]->setPos(r.points[i].x, r.points[i].y);
        }
        dots_.insert(key, items);
    }
    for (auto& items : old) qDeleteAll(items);
    for (auto* w : wires_) updateWire(w);
}

void GraphScene::addNodeItem(const QString& id) {
    if (nodes_.contains(id)) return;
    auto* item = new NodeItem(this, id);
    nodes_.insert(id, item);
    addItem(item);
    growSceneRect(item->sceneBoundingRect());
    if (evaluator_) item->setEvalState(evaluator_->state(id), evaluator_->errorOf(id));
}

void GraphScene::removeNodeItem(const QString& id) {
    if (auto* item = nodes_.take(id)) delete item;
}

void GraphScene::addWire(const QString& from, const QString& to) {
    removeWire(to);
    const PortRef f = portFromText(from), t = portFromText(to);
    const Graph& g = model_->graph();
    if (!g.hasNode(f.node) || !g.hasNode(t.node)) return;
    const PortSpec* out = g.defOf(f.node).output(f.port);
    auto* wire = new ConnectionItem(out ? out->type : PortType::Image, Connection{f, t});
    wires_.insert(to, wire);
    addItem(wire);
    updateWire(wire);
}

void GraphScene::removeWire(const QString& to) {
    if (auto* w = wires_.take(to)) delete w;
}

void GraphScene::updateWire(ConnectionItem* wire) {
    const auto& c = *wire->connection();
    NodeItem* a = nodes_.value(GraphModel::q(c.from.node));
    NodeItem* b = nodes_.value(GraphModel::q(c.to.node));
    if (!a || !b) return;
    QVector<QPointF> waypoints;
    for (auto* dot : dots_.value(GraphModel::q(c.to.str()))) waypoints << dot->pos();
    wire->setRoute(a->portScenePos(GraphModel::q(c.from.port), false), waypoints,
                   b->portScenePos(GraphModel::q(c.to.port), true));
}

void GraphScene::rerouteMoved(RerouteItem* dot) {
    if (auto* w = wires_.value(GraphModel::q(dot->input().str()))) updateWire(w);
}

QStringList GraphScene::selectedLayerIds() const {
    QStringList ids;
    for (const auto& f : model_->layer().frames)
        if (auto* item = frames_.value(GraphModel::q(f.id)); item && item->isSelected())
            ids << item->id();
    for (const auto& c : model_->layer().comments)
        if (auto* item = comments_.value(GraphModel::q(c.id)); item && item->isSelected())
            ids << item->id();
    return ids;
}

std::vector<std::pair<PortRef, int>> GraphScene::selectedReroutes() const {
    std::vector<std::pair<PortRef, int>> dots;
    for (const auto& items : dots_)
        for (auto* dot : items)
            if (dot->isSelected()) dots.push_back({dot->input(), dot->index()});
    std::sort(dots.begin(), dots.end());
    return dots;
}

void GraphScene::selectLayerItems(const QStringList& ids) {
    for (const auto& id : ids) {
        if (auto* f = frames_.value(id)) f->setSelected(true);
        if (auto* c = comments_.value(id)) c->setSelected(true);
    }
}

QString GraphScene::addFrame(QPointF scenePos) {
    QRectF box;
    for (const auto& id : selectedNodeIds()) box |= nodes_.value(id)->sceneBoundingRect();
    const QRectF rect = box.isNull()
                            ? QRectF(scenePos, QSizeF(320, 200))
                            : box.adjusted(-24, -24 - FrameItem::kTitleHeight, 24, 24);
    QString id;
    const QString problem = model_->addFrame(rect, tr("Frame"), &id);
    if (!problem.isEmpty()) emit statusMessage(problem, 6000);
    return id;
}

QString GraphScene::addComment(QPointF scenePos) {
    const auto text = askText(tr("Add comment"), tr("Comment:"), {}, true);
    if (!text) return {};
    QString id;
    model_->addComment(scenePos, *text, &id);
    return id;
}

QString GraphScene::addRerouteAt(QPointF scenePos) {
    const QRectF around(scenePos - QPointF(5, 5), QSizeF(10, 10));
    for (QGraphicsItem* item : items(around)) {
        if (item->type() != ConnectionItem::Type) continue;
        auto* wire = static_cast<ConnectionItem*>(item);
        if (!wire->connection()) continue;
        const PortRef to = wire->connection()->to;
        return model_->addReroute(to, wire->legAt(scenePos), scenePos);
    }
    return tr("no wire here");
}

void GraphScene::editFrameTitle(const QString& id) {
    const FrameData* f = model_->layer().frame(GraphModel::s(id));
    if (!f) return;
    const auto title = askText(tr("Rename frame"), tr("Title:"), GraphModel::q(f->title), false);
    if (title) model_->renameFrame(id, *title);
}

void GraphScene::editCommentText(const QString& id) {
    const CommentData* c = model_->layer().comment(GraphModel::s(id));
    if (!c) return;
    const auto text = askText(tr("Edit comment"), tr("Comment:"), GraphModel::q(c->text), true);
    if (text) model_->setCommentText(id, *text);
}

void GraphScene::frameResized(const QString& id, QRectF rect) {
    const QString problem = model_->setFrameRect(id, rect);
    if (!problem.isEmpty()) {
        emit statusMessage(problem, 6000);
        syncLayer();  // back to the model's size
    }
}

void GraphScene::mouseDoubleClickEvent(QGraphicsSceneMouseEvent* event) {
    // A double-click on a wire (not on a node or dot above it) inserts a reroute dot.
    if (event->button() == Qt::LeftButton) {
        const QTransform t = views().isEmpty() ? QTransform() : views().front()->transform();
        QGraphicsItem* top = itemAt(event->scenePos(), t);
        if (top && top->type() == ConnectionItem::Type) {
            addRerouteAt(event->scenePos());
            event->accept();
            return;
        }
    }
    QGraphicsScene::mouseDoubleClickEvent(event);
}

void GraphScene::growSceneRect(const QRectF& r) {
    // Room to pan around the graph, however far it spreads.
    const QRectF wanted = r.adjusted(-3000, -3000, 3000, 3000);
    if (!sceneRect().contains(wanted)) setSceneRect(sceneRect().united(wanted));
}

void GraphScene::nodeItemMoved(NodeItem* item) {
    growSceneRect(item->sceneBoundingRect());
    const std::string id = GraphModel::s(item->id());
    for (auto* w : wires_) {
        const auto& c = *w->connection();
        if (c.from.node == id || c.to.node == id) updateWire(w);
    }
}

QStringList GraphScene::selectedNodeIds() const {
    QStringList ids;
    for (const auto& n : model_->graph().nodes()) {
        auto* item = nodes_.value(GraphModel::q(n.id));
        if (item && item->isSelected()) ids << item->id();
    }
    return ids;
}

void GraphScene::selectNodes(const QStringList& ids) {
    clearSelection();
    for (const auto& id : ids)
        if (auto* item = nodes_.value(id)) item->setSelected(true);
}

std::optional<PortHit> GraphScene::portAt(QPointF scenePos) const {
    const QRectF around(scenePos - QPointF(canvas::kPortHitRadius, canvas::kPortHitRadius),
                        QSizeF(2 * canvas::kPortHitRadius, 2 * canvas::kPortHitRadius));
    for (QGraphicsItem* item : items(around))
        if (item->type() == NodeItem::Type)
            if (auto hit = static_cast<NodeItem*>(item)->portAt(scenePos)) return hit;
    return std::nullopt;
}

void GraphScene::refused(const PortHit& where, const QString& message) {
    if (auto* item = nodes_.value(GraphModel::q(where.port.node)))
        item->flashPort(GraphModel::q(where.port.port), where.isInput);
    emit statusMessage(message, 6000);
}

QString GraphScene::dropWire(const PendingWire& wire, QPointF scenePos) {
    const auto hit = portAt(scenePos);
    if (!hit) {
        emit nodeMenuRequested(scenePos, wire);
        return {};
    }
    if (hit->isInput == wire.fromOutput) {  // output → input, or input → output
        const PortRef from = wire.fromOutput ? wire.port : hit->port;
        const PortRef to = wire.fromOutput ? hit->port : wire.port;
        const QString problem = model_->connectPorts(from, to);
        if (!problem.isEmpty()) refused(*hit, problem);
        return problem;
    }
    const QString problem = wire.fromOutput ? tr("cannot connect an output to an output")
                                            : tr("cannot connect an input to an input");
    refused(*hit, problem);
    return problem;
}

void GraphScene::mousePressEvent(QGraphicsSceneMouseEvent* event) {
    if (event->button() == Qt::LeftButton) {
        if (auto hit = portAt(event->scenePos())) {
            wire_ = PendingWire{hit->port, !hit->isInput, hit->type};
            detachedFrom_.reset();
            if (hit->isInput) {
                // Picking up a connected input's wire: drag it on from its source.
                if (auto src = model_->graph().sourceOf(hit->port)) {
                    wire_ = PendingWire{*src, true, hit->type};
                    detachedFrom_ = hit->port;
                    if (auto* w = wires_.value(GraphModel::q(hit->port.str()))) w->hide();
                }
            }
            NodeItem* startNode = nodes_.value(GraphModel::q(wire_.port.node));
            wireStart_ = startNode ? startNode->portScenePos(GraphModel::q(wire_.port.port),
                                                             !wire_.fromOutput)
                                   : event->scenePos();
            wireItem_ = new ConnectionItem(wire_.type);
            addItem(wireItem_);
            wireItem_->setEnds(wireStart_, event->scenePos());
            event->accept();
            return;
        }
    }
    QGraphicsScene::mousePressEvent(event);
}

void GraphScene::mouseMoveEvent(QGraphicsSceneMouseEvent* event) {
    if (wireItem_) {
        if (wire_.fromOutput)
            wireItem_->setEnds(wireStart_, event->scenePos());
        else
            wireItem_->setEnds(event->scenePos(), wireStart_);
        event->accept();
        return;
    }
    QGraphicsScene::mouseMoveEvent(event);
}

void GraphScene::mouseReleaseEvent(QGraphicsSceneMouseEvent* event) {
    if (wireItem_ && event->button() == Qt::LeftButton) {
        delete wireItem_;
        wireItem_ = nullptr;
        const QPointF at = event->scenePos();
        if (detachedFrom_) {
            const PortRef old = *detachedFrom_;
            detachedFrom_.reset();
            if (auto* w = wires_.value(GraphModel::q(old.str()))) w->show();
            const auto hit = portAt(at);
            if (!hit) {
                model_->disconnectInputs({old});  // dropped in empty space: removed
            } else if (hit->isInput && hit->port != old) {
                const QString problem = model_->moveConnection(old, hit->port);
                if (!problem.isEmpty()) refused(*hit, problem);
            } else if (!hit->isInput) {
                refused(*hit, tr("cannot connect an output to an output"));
            }
        } else {
            dropWire(wire_, at);
        }
        event->accept();
        return;
    }
    QGraphicsScene::mouseReleaseEvent(event);
    if (event->button() == Qt::LeftButton) commitMoves();
}

void GraphScene::commitMoves() {
    GraphModel::LayoutMove move;
    auto vec = [](QPointF p) { return glm::dvec2(p.x(), p.y()); };
    for (auto* item : nodes_) {
        const std::string id = GraphModel::s(item->id());
        const glm::dvec2 now = vec(item->pos());
        if (model_->graph().hasNode(id) && model_->graph().node(id).position != now)
            move.nodes[id] = now;
    }
    const EditorLayer& layer = model_->layer();
    for (const auto& f : layer.frames)
        if (auto* item = frames_.value(GraphModel::q(f.id)); item && vec(item->pos()) != f.position)
            move.frames[f.id] = vec(item->pos());
    for (const auto& c : layer.comments)
        if (auto* item = comments_.value(GraphModel::q(c.id));
            item && vec(item->pos()) != c.position)
            move.comments[c.id] = vec(item->pos());
    for (const auto& r : layer.reroutes) {
        const auto items = dots_.value(GraphModel::q(r.to.str()));
        if (items.size() != int(r.points.size())) continue;
        std::vector<glm::dvec2> points;
        for (auto* dot : items) points.push_back(vec(dot->pos()));
        if (points != r.points) move.reroutes[r.to] = points;
    }
    if (!move.empty()) model_->moveLayout(move);
}

void GraphScene::deleteSelection() {
    const QStringList nodes = selectedNodeIds();
    std::vector<PortRef> wires;
    for (auto* item : selectedItems())
        if (item->type() == ConnectionItem::Type) {
            auto* w = static_cast<ConnectionItem*>(item);
            const std::string from = w->connection()->from.node, to = w->connection()->to.node;
            // Wires of deleted nodes go with them.
            if (!nodes.contains(GraphModel::q(from)) && !nodes.contains(GraphModel::q(to)))
                wires.push_back(w->connection()->to);
        }
    model_->deleteItems(nodes, wires, selectedLayerIds(), selectedReroutes());
}

void GraphScene::copySelection() {
    const QStringList ids = selectedNodeIds(), layerIds = selectedLayerIds();
    if (ids.isEmpty() && layerIds.isEmpty()) return;
    const QString json = model_->copyJson(ids, layerIds);
    auto* mime = new QMimeData;
    mime->setData(kGraphMime, json.toUtf8());
    mime->setText(json);  // plain text too: graphs paste into a text editor as JSON
    QApplication::clipboard()->setMimeData(mime);
    emit statusMessage(layerIds.isEmpty()
                           ? tr("Copied %1 node(s)").arg(ids.size())
                           : tr("Copied %1 node(s), %2 frame(s)/comment(s)")
                                 .arg(ids.size())
                                 .arg(layerIds.size()),
                       3000);
}

void GraphScene::cutSelection() {
    copySelection();
    deleteSelection();
}

QStringList GraphScene::pasteClipboard(QPointF scenePos) {
    const QMimeData* mime = QApplication::clipboard()->mimeData();
    QString json;
    if (mime && mime->hasFormat(kGraphMime))
        json = QString::fromUtf8(mime->data(kGraphMime));
    else if (mime && mime->hasText())
        json = mime->text();
    if (json.trimmed().isEmpty()) {
        emit statusMessage(tr("Nothing to paste"), 3000);
        return {};
    }
    // Place the pasted block's top-left node at the cursor.
    QPointF offset(40, 40);
    try {
        const Graph g = graphFromJson(GraphModel::s(json), model_->registry(), "clipboard");
        const EditorLayer layer = readEditorLayer(g);
        double minX = INFINITY, minY = INFINITY;
        auto take = [&](glm::dvec2 p) {
            minX = std::min(minX, p.x);
            minY = std::min(minY, p.y);
        };
        for (const auto& n : g.nodes()) take(n.position);
        for (const auto& f : layer.frames) take(f.position);
        for (const auto& c : layer.comments) take(c.position);
        if (std::isfinite(minX)) offset = scenePos - QPointF(minX, minY);
    } catch (const std::exception&) {
    }
    QString error;
    QStringList layerIds;
    const QStringList ids = model_->paste(json, offset, &error, &layerIds);
    if (!error.isEmpty()) emit statusMessage(tr("Paste refused: %1").arg(error), 6000);
    selectNodes(ids);
    selectLayerItems(layerIds);
    return ids;
}

QStringList GraphScene::duplicateSelection() {
    const QStringList ids = selectedNodeIds(), layerIds = selectedLayerIds();
    if (ids.isEmpty() && layerIds.isEmpty()) return {};
    QString error;
    QStringList layerCopies;
    const QStringList copies =
        model_->paste(model_->copyJson(ids, layerIds), QPointF(40, 40), &error, &layerCopies);
    if (!error.isEmpty()) emit statusMessage(error, 6000);
    selectNodes(copies);
    selectLayerItems(layerCopies);
    return copies;
}

void GraphScene::drawBackground(QPainter* painter, const QRectF& rect) {
    painter->fillRect(rect, QColor(30, 31, 35));
    const double lod = painter->worldTransform().m11();
    if (lod < 0.3) return;  // the grid is noise when zoomed far out
    const double step = 24.0;
    QPen minor(QColor(40, 41, 46), 0), major(QColor(50, 52, 58), 0);
    const double left = std::floor(rect.left() / step) * step;
    const double top = std::floor(rect.top() / step) * step;
    QVector<QLineF> minorLines, majorLines;
    for (double x = left; x < rect.right(); x += step)
        (std::lround(x / step) % 5 == 0 ? majorLines : minorLines)
            << QLineF(x, rect.top(), x, rect.bottom());
    for (double y = top; y < rect.bottom(); y += step)
        (std::lround(y / step) % 5 == 0 ? majorLines : minorLines)
            << QLineF(rect.left(), y, rect.right(), y);
    painter->setPen(minor);
    painter->drawLines(minorLines);
    painter->setPen(major);
    painter->drawLines(majorLines);
}

}  // namespace mg

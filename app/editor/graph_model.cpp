#include "graph_model.h"

#include <set>

#include "graph/graph_file.h"
#include "graph_commands.h"

namespace mg {

namespace {

std::set<std::pair<std::string, std::string>> connectionKeys(const Graph& g) {
    std::set<std::pair<std::string, std::string>> keys;
    for (const auto& c : g.connections()) keys.insert({c.from.str(), c.to.str()});
    return keys;
}

QString errorText(const std::exception& e) { return QString::fromUtf8(e.what()); }

}  // namespace

std::string uniqueNodeId(const Graph& graph, const std::string& wanted,
                         const std::vector<std::string>& taken) {
    auto used = [&](const std::string& id) {
        return graph.hasNode(id) || std::find(taken.begin(), taken.end(), id) != taken.end();
    };
    if (!used(wanted)) return wanted;
    // "blur12" -> base "blur": copies count up from the base name.
    std::string base = wanted;
    while (!base.empty() && std::isdigit((unsigned char)base.back())) base.pop_back();
    if (base.empty()) base = "node";
    for (int k = 2;; ++k) {
        std::string id = base + std::to_string(k);
        if (!used(id)) return id;
    }
}

GraphModel::GraphModel(const NodeRegistry& registry, QObject* parent)
    : QObject(parent), registry_(&registry), graph_(registry) {
    undo_.setUndoLimit(2000);
}

void GraphModel::pushState(const QString& text, Graph after) {
    // Reroute dots belong to their wire: when wires change, those of vanished wires go.
    if (!layer_.reroutes.empty() && after.connections() != graph_.connections())
        writeEditorLayer(after, readEditorLayer(after));
    undo_.push(new StateCommand(this, text, graph_, after));
}

void GraphModel::pushLayer(const QString& text, const EditorLayer& layer) {
    Graph after = graph_;
    writeEditorLayer(after, layer);
    if (after.extraJson() == graph_.extraJson()) return;
    pushState(text, after);
}

QString GraphModel::addFrame(QRectF rect, const QString& title, QString* newId) {
    if (rect.width() < 40 || rect.height() < 30) return tr("a frame needs at least 40×30");
    EditorLayer layer = layer_;
    FrameData f;
    f.id = layer.uniqueId("frame");
    f.title = s(title);
    f.position = {rect.x(), rect.y()};
    f.size = {rect.width(), rect.height()};
    layer.frames.push_back(f);
    pushLayer(tr("Add frame %1").arg(q(f.id)), layer);
    if (newId) *newId = q(f.id);
    return {};
}

QString GraphModel::addComment(QPointF pos, const QString& text, QString* newId) {
    EditorLayer layer = layer_;
    CommentData c;
    c.id = layer.uniqueId("comment");
    c.text = s(text);
    c.position = {pos.x(), pos.y()};
    layer.comments.push_back(c);
    pushLayer(tr("Add comment %1").arg(q(c.id)), layer);
    if (newId) *newId = q(c.id);
    return {};
}

QString GraphModel::editFrame(const QString& id, const QString& undoText,
                              const std::function<void(FrameData&)>& edit) {
    EditorLayer layer = layer_;
    FrameData* f = layer.frame(s(id));
    if (!f) return tr("no frame '%1'").arg(id);
    edit(*f);
    pushLayer(undoText.arg(id), layer);
    return {};
}

QString GraphModel::editComment(const QString& id, const QString& undoText,
                                const std::function<void(CommentData&)>& edit) {
    EditorLayer layer = layer_;
    CommentData* c = layer.comment(s(id));
    if (!c) return tr("no comment '%1'").arg(id);
    edit(*c);
    pushLayer(undoText.arg(id), layer);
    return {};
}

QString GraphModel::renameFrame(const QString& id, const QString& title) {
    return editFrame(id, tr("Rename frame %1"), [&](FrameData& f) { f.title = s(title); });
}

QString GraphModel::setFrameColor(const QString& id, const QString& color) {
    if (!QColor::isValidColorName(color)) return tr("'%1' is not a colour").arg(color);
    return editFrame(id, tr("Colour frame %1"),
                     [&](FrameData& f) { f.color = s(QColor(color).name()); });
}

QString GraphModel::setFrameRect(const QString& id, QRectF rect) {
    if (rect.width() < 40 || rect.height() < 30) return tr("a frame needs at least 40×30");
    return editFrame(id, tr("Resize frame %1"), [&](FrameData& f) {
        f.position = {rect.x(), rect.y()};
        f.size = {rect.width(), rect.height()};
    });
}

QString GraphModel::setCommentText(const QString& id, const QString& text) {
    return editComment(id, tr("Edit comment %1"), [&](CommentData& c) { c.text = s(text); });
}

QString GraphModel::setCommentWidth(const QString& id, double width) {
    if (width < 60) return tr("a comment needs a width of at least 60");
    return editComment(id, tr("Resize comment %1"), [&](CommentData& c) { c.width = width; });
}

QString GraphModel::addReroute(const PortRef& input, int index, QPointF pos) {
    const auto source = graph_.sourceOf(input);
    if (!source) return tr("input %1 is not connected").arg(q(input.str()));
    EditorLayer layer = layer_;
    RerouteData* r = layer.reroute(input);
    if (!r) {
        layer.reroutes.push_back({*source, input, {}});
        r = &layer.reroutes.back();
    }
    index = std::clamp(index, 0, int(r->points.size()));
    r->points.insert(r->points.begin() + index, glm::dvec2(pos.x(), pos.y()));
    pushLayer(tr("Add reroute on %1").arg(q(input.str())), layer);
    return {};
}

void GraphModel::deleteItems(const QStringList& nodes, const std::vector<PortRef>& wires,
                             const QStringList& layerIds,
                             const std::vector<std::pair<PortRef, int>>& reroutes) {
    Graph after = graph_;
    EditorLayer layer = layer_;
    int count = 0;
    for (const auto& to : wires)
        if (after.sourceOf(to)) {
            after.disconnect(to);
            ++count;
        }
    for (const auto& id : nodes)
        if (after.hasNode(s(id))) {
            after.removeNode(s(id));
            ++count;
        }
    for (const auto& id : layerIds) {
        const size_t before = layer.frames.size() + layer.comments.size();
        std::erase_if(layer.frames, [&](const FrameData& f) { return f.id == s(id); });
        std::erase_if(layer.comments, [&](const CommentData& c) { return c.id == s(id); });
        count += int(before - layer.frames.size() - layer.comments.size());
    }
    // Waypoint indices refer to the list before any removal: erase from the back.
    auto dots = reroutes;
    std::sort(dots.begin(), dots.end(), [](auto& a, auto& b) { return a > b; });
    dots.erase(std::unique(dots.begin(), dots.end()), dots.end());
    for (const auto& [to, index] : dots)
        if (RerouteData* r = layer.reroute(to); r && index >= 0 && index < int(r->points.size())) {
            r->points.erase(r->points.begin() + index);
            ++count;
        }
    if (count == 0) return;
    layer.pruneReroutes(after);
    writeEditorLayer(after, layer);
    pushState(count == 1 ? tr("Delete") : tr("Delete %1 items").arg(count), after);
}

void GraphModel::moveLayout(const LayoutMove& move) {
    if (move.frames.empty() && move.comments.empty() && move.reroutes.empty()) {
        moveNodes(move.nodes);
        return;
    }
    Graph after = graph_;
    EditorLayer layer = layer_;
    for (const auto& [id, pos] : move.nodes)
        if (after.hasNode(id)) after.setPosition(id, pos);
    for (const auto& [id, pos] : move.frames)
        if (FrameData* f = layer.frame(id)) f->position = pos;
    for (const auto& [id, pos] : move.comments)
        if (CommentData* c = layer.comment(id)) c->position = pos;
    for (const auto& [to, points] : move.reroutes)
        if (RerouteData* r = layer.reroute(to); r && r->points.size() == points.size())
            r->points = points;
    writeEditorLayer(after, layer);
    if (after == graph_) return;
    pushState(tr("Move"), after);
}

QString GraphModel::addNode(const QString& type, QPointF pos, QString* newId,
                            const std::optional<PendingWire>& wire) {
    const NodeDef* def = registry_->find(s(type));
    if (!def) return tr("unknown node type '%1'").arg(type);
    Graph after = graph_;
    std::string id;
    try {
        id = after.addNode(def->type);
        after.setPosition(id, {pos.x(), pos.y()});
        if (wire) {
            // The first port of the new node that accepts the wire.
            const auto& ports = wire->fromOutput ? def->inputs : def->outputs;
            for (const auto& p : ports) {
                if (p.type != wire->type) continue;
                PortRef mine{id, p.name};
                PortRef from = wire->fromOutput ? wire->port : mine;
                PortRef to = wire->fromOutput ? mine : wire->port;
                if (after.checkConnection(from, to).empty()) {
                    after.connect(from, to);
                    break;
                }
            }
        }
    } catch (const std::exception& e) {
        return errorText(e);
    }
    pushState(tr("Add %1").arg(q(def->label.empty() ? def->type : def->label)), after);
    if (newId) *newId = q(id);
    return {};
}

void GraphModel::removeNodes(const QStringList& ids) {
    Graph after = graph_;
    int removed = 0;
    for (const auto& id : ids)
        if (after.hasNode(s(id))) {
            after.removeNode(s(id));
            ++removed;
        }
    if (removed == 0) return;
    pushState(removed == 1 ? tr("Delete %1").arg(ids.front()) : tr("Delete %1 nodes").arg(removed),
              after);
}

QString GraphModel::connectPorts(const PortRef& from, const PortRef& to) {
    const std::string problem = graph_.checkConnection(from, to);
    if (!problem.empty()) return q(problem);
    if (graph_.sourceOf(to) == from) return {};  // already so: nothing to undo
    Graph after = graph_;
    after.connect(from, to);
    pushState(tr("Connect %1 → %2").arg(q(from.str()), q(to.str())), after);
    return {};
}

void GraphModel::disconnectInputs(const std::vector<PortRef>& inputs) {
    Graph after = graph_;
    int count = 0;
    for (const auto& to : inputs)
        if (after.sourceOf(to)) {
            after.disconnect(to);
            ++count;
        }
    if (count == 0) return;
    pushState(count == 1 ? tr("Disconnect %1").arg(q(inputs.front().str()))
                         : tr("Disconnect %1 connections").arg(count),
              after);
}

QString GraphModel::moveConnection(const PortRef& oldInput, const PortRef& newInput) {
    const auto source = graph_.sourceOf(oldInput);
    if (!source) return tr("input %1 is not connected").arg(q(oldInput.str()));
    Graph after = graph_;
    after.disconnect(oldInput);
    const std::string problem = after.checkConnection(*source, newInput);
    if (!problem.empty()) return q(problem);
    after.connect(*source, newInput);
    pushState(tr("Reconnect %1 → %2").arg(q(source->str()), q(newInput.str())), after);
    return {};
}

void GraphModel::moveNodes(const std::map<std::string, glm::dvec2>& positions) {
    std::map<std::string, glm::dvec2> before, after;
    for (const auto& [id, pos] : positions) {
        if (!graph_.hasNode(id)) continue;
        const glm::dvec2 old = graph_.node(id).position;
        if (old == pos) continue;
        before[id] = old;
        after[id] = pos;
    }
    if (after.empty()) return;
    undo_.push(new MoveCommand(this, before, after));
}

QString GraphModel::setParam(const QString& node, const QString& param, const ParamValue& value,
                             int gesture) {
    const std::string id = s(node), name = s(param);
    try {
        ParamValue old = graph_.param(id, name);
        Graph check = graph_;  // validates exactly as the engine does, without touching graph_
        check.setParam(id, name, value);
        ParamValue accepted = check.param(id, name);
        if (accepted == old) return {};
        undo_.push(new ParamCommand(this, id, name, old, accepted, gesture));
    } catch (const std::exception& e) {
        return errorText(e);
    }
    return {};
}

QString GraphModel::resetParam(const QString& node, const QString& param) {
    try {
        const ParamSpec* spec = graph_.defOf(s(node)).param(s(param));
        if (!spec) return tr("node '%1' has no parameter '%2'").arg(node, param);
        return setParam(node, param, spec->defaultValue);
    } catch (const std::exception& e) {
        return errorText(e);
    }
}

QString GraphModel::setExposed(const QString& node, const QString& param, bool exposed) {
    Graph after = graph_;
    try {
        bool isExposed = false;
        for (const auto& e : graph_.exposed())
            if (e.node == s(node) && e.param == s(param)) isExposed = true;
        if (isExposed == exposed) return {};
        if (exposed)
            after.expose(s(node), s(param));
        else
            after.unexpose(s(node), s(param));
    } catch (const std::exception& e) {
        return errorText(e);
    }
    pushState((exposed ? tr("Expose %1.%2") : tr("Unexpose %1.%2")).arg(node, param), after);
    return {};
}

QString GraphModel::renameNode(const QString& node, const QString& name) {
    if (!graph_.hasNode(s(node))) return tr("no node '%1' in the graph").arg(node);
    if (graph_.node(s(node)).name == s(name)) return {};
    Graph after = graph_;
    after.setName(s(node), s(name));
    pushState(tr("Rename %1").arg(node), after);
    return {};
}

QString GraphModel::setSettings(int workingSize, long long seed) {
    if (workingSize < 1 || workingSize > 16384)
        return tr("working size %1 is outside [1, 16384]").arg(workingSize);
    if (graph_.settings().workingSize == workingSize && graph_.settings().seed == seed) return {};
    Graph after = graph_;
    after.settings().workingSize = workingSize;
    after.settings().seed = seed;
    pushState(tr("Change graph settings"), after);
    return {};
}

QString GraphModel::copyJson(const QStringList& ids, const QStringList& layerIds) const {
    Graph sub(*registry_);
    sub.settings() = graph_.settings();
    std::set<std::string> chosen;
    for (const auto& id : ids) chosen.insert(s(id));
    for (const auto& n : graph_.nodes()) {  // graph order keeps copies stable
        if (!chosen.count(n.id)) continue;
        sub.addNode(n.type, n.id);
        for (const auto& [name, value] : n.params) sub.setParam(n.id, name, value);
        sub.setPosition(n.id, n.position);
        sub.setName(n.id, n.name);
        sub.setExtraJson(n.id, n.extraJson);
    }
    for (const auto& c : graph_.connections())
        if (chosen.count(c.from.node) && chosen.count(c.to.node)) sub.connect(c.from, c.to);
    for (const auto& e : graph_.exposed())
        if (chosen.count(e.node)) sub.expose(e.node, e.param, e.name);
    EditorLayer layer;
    for (const auto& f : layer_.frames)
        if (layerIds.contains(q(f.id))) layer.frames.push_back(f);
    for (const auto& c : layer_.comments)
        if (layerIds.contains(q(c.id))) layer.comments.push_back(c);
    layer.reroutes = layer_.reroutes;
    layer.pruneReroutes(sub);  // the dots of the copied wires
    writeEditorLayer(sub, layer);
    return q(graphToJson(sub));
}

QStringList GraphModel::paste(const QString& json, QPointF offset, QString* error,
                              QStringList* layerIds) {
    QStringList newIds, newLayerIds;
    Graph after = graph_;
    const glm::dvec2 shift(offset.x(), offset.y());
    try {
        const Graph pasted = graphFromJson(s(json), *registry_, "clipboard");
        const EditorLayer pastedLayer = readEditorLayer(pasted);
        if (pasted.nodes().empty() && pastedLayer.frames.empty() &&
            pastedLayer.comments.empty()) {
            if (error) *error = tr("the clipboard holds no nodes");
            return {};
        }
        std::map<std::string, std::string> rename;
        std::vector<std::string> taken;
        for (const auto& n : pasted.nodes()) {
            const std::string id = uniqueNodeId(graph_, n.id, taken);
            taken.push_back(id);
            rename[n.id] = id;
            after.addNode(n.type, id);
            for (const auto& [name, value] : n.params) after.setParam(id, name, value);
            after.setPosition(id, n.position + glm::dvec2(offset.x(), offset.y()));
            after.setName(id, n.name);
            after.setExtraJson(id, n.extraJson);
            newIds << q(id);
        }
        for (const auto& c : pasted.connections())
            after.connect({rename[c.from.node], c.from.port}, {rename[c.to.node], c.to.port});
        for (const auto& e : pasted.exposed()) {
            const std::string node = rename[e.node];
            // Keep a pasted exposure only when its public name is still free.
            bool clash = false;
            for (const auto& x : after.exposed()) clash |= x.name == e.name;
            const bool renamed = node != e.node;
            try {
                after.expose(node, e.param, clash || renamed ? std::string() : e.name);
            } catch (const Error&) {
                // The default public name is taken too: the copy stays unexposed.
            }
        }
        EditorLayer layer = layer_;
        std::vector<std::string> takenIds;
        for (FrameData f : pastedLayer.frames) {
            f.id = layer.uniqueId("frame", takenIds);
            f.position += shift;
            takenIds.push_back(f.id);
            layer.frames.push_back(f);
            newLayerIds << q(f.id);
        }
        for (CommentData c : pastedLayer.comments) {
            c.id = layer.uniqueId("comment", takenIds);
            c.position += shift;
            takenIds.push_back(c.id);
            layer.comments.push_back(c);
            newLayerIds << q(c.id);
        }
        for (RerouteData r : pastedLayer.reroutes) {
            r.from.node = rename[r.from.node];
            r.to.node = rename[r.to.node];
            for (auto& p : r.points) p += shift;
            layer.reroutes.push_back(r);
        }
        writeEditorLayer(after, layer);
    } catch (const std::exception& e) {
        if (error) *error = errorText(e);
        return {};
    }
    const int count = int(newIds.size() + newLayerIds.size());
    pushState(count == 1 ? tr("Paste %1").arg((newIds + newLayerIds).front())
                         : (newLayerIds.isEmpty() ? tr("Paste %1 nodes") : tr("Paste %1 items"))
                               .arg(count),
              after);
    if (layerIds) *layerIds = newLayerIds;
    return newIds;
}

void GraphModel::replaceGraph(const QString& text, const Graph& graph) {
    pushState(text, graph);
}

void GraphModel::resetGraph(const Graph& graph) {
    undo_.clear();
    graph_ = graph;
    layer_ = readEditorLayer(graph_);
    emit graphReset();
    emit changed(true);
}

void GraphModel::applyState(const Graph& target) {
    const Graph old = std::move(graph_);
    const std::string baseDir = old.settings().baseDir;
    graph_ = target;
    graph_.settings().baseDir = baseDir;  // where the document lives is not part of an edit

    bool affectsResults = false;
    const auto oldConns = connectionKeys(old), newConns = connectionKeys(graph_);
    for (const auto& [from, to] : oldConns)
        if (!newConns.count({from, to})) {
            emit connectionRemoved(q(from), q(to));
            affectsResults = true;
        }
    for (const auto& n : old.nodes())
        if (!graph_.hasNode(n.id) || graph_.node(n.id).type != n.type) {
            emit nodeRemoved(q(n.id));
            affectsResults = true;
        }
    for (const auto& n : graph_.nodes()) {
        if (!old.hasNode(n.id) || old.node(n.id).type != n.type) {
            emit nodeAdded(q(n.id));
            affectsResults = true;
            continue;
        }
        const NodeInstance& o = old.node(n.id);
        for (const auto& [name, value] : n.params) {
            auto it = o.params.find(name);
            if (it == o.params.end() || !(it->second == value)) {
                emit paramChanged(q(n.id), q(name));
                affectsResults = true;
            }
        }
        if (o.position != n.position) emit positionChanged(q(n.id));
        if (o.name != n.name) emit nodeRenamed(q(n.id));
    }
    for (const auto& [from, to] : newConns)
        if (!oldConns.count({from, to})) {
            emit connectionAdded(q(from), q(to));
            affectsResults = true;
        }
    if (EditorLayer layer = readEditorLayer(graph_); !(layer == layer_)) {
        layer_ = std::move(layer);
        emit layerChanged();
    }
    if (old.exposed() != graph_.exposed()) emit exposedChanged();
    if (!(old.settings() == graph_.settings())) {
        emit settingsChanged();
        affectsResults = true;
    }
    emit changed(affectsResults);
}

void GraphModel::applyPositions(const std::map<std::string, glm::dvec2>& positions) {
    for (const auto& [id, pos] : positions) {
        if (!graph_.hasNode(id)) continue;
        graph_.setPosition(id, pos);
        emit positionChanged(q(id));
    }
    emit changed(false);
}

void GraphModel::applyParam(const std::string& node, const std::string& param,
                            const ParamValue& value) {
    graph_.setParam(node, param, value);
    emit paramChanged(q(node), q(param));
    emit changed(true);
}

}  // namespace mg

#include "editor_layer.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QObject>
#include <algorithm>
#include <set>

namespace mg {

namespace {

QString qs(const std::string& s) { return QString::fromStdString(s); }
std::string str(const QString& s) { return s.toStdString(); }

QJsonArray vec(glm::dvec2 v) { return QJsonArray{v.x, v.y}; }

bool readVec(const QJsonValue& v, glm::dvec2& out) {
    const QJsonArray a = v.toArray();
    if (a.size() != 2 || !a[0].isDouble() || !a[1].isDouble()) return false;
    out = {a[0].toDouble(), a[1].toDouble()};
    return true;
}

}  // namespace

FrameData* EditorLayer::frame(const std::string& id) {
    for (auto& f : frames)
        if (f.id == id) return &f;
    return nullptr;
}

CommentData* EditorLayer::comment(const std::string& id) {
    for (auto& c : comments)
        if (c.id == id) return &c;
    return nullptr;
}

RerouteData* EditorLayer::reroute(const PortRef& to) {
    for (auto& r : reroutes)
        if (r.to == to) return &r;
    return nullptr;
}

const FrameData* EditorLayer::frame(const std::string& id) const {
    return const_cast<EditorLayer*>(this)->frame(id);
}

const CommentData* EditorLayer::comment(const std::string& id) const {
    return const_cast<EditorLayer*>(this)->comment(id);
}

const RerouteData* EditorLayer::reroute(const PortRef& to) const {
    return const_cast<EditorLayer*>(this)->reroute(to);
}

bool EditorLayer::hasId(const std::string& id) const {
    return std::any_of(frames.begin(), frames.end(), [&](auto& f) { return f.id == id; }) ||
           std::any_of(comments.begin(), comments.end(), [&](auto& c) { return c.id == id; });
}

std::string EditorLayer::uniqueId(const std::string& base,
                                  const std::vector<std::string>& taken) const {
    for (int k = 1;; ++k) {
        const std::string id = base + std::to_string(k);
        if (!hasId(id) && std::find(taken.begin(), taken.end(), id) == taken.end()) return id;
    }
}

void EditorLayer::pruneReroutes(const Graph& graph) {
    std::erase_if(reroutes, [&](const RerouteData& r) {
        const auto source = graph.sourceOf(r.to);
        return r.points.empty() || !source || *source != r.from;
    });
}

EditorLayer readEditorLayer(const Graph& graph) {
    EditorLayer layer;
    if (graph.extraJson().empty()) return layer;
    const QJsonObject root =
        QJsonDocument::fromJson(QByteArray::fromStdString(graph.extraJson())).object();
    const QJsonObject editor = root.value("editor").toObject();
    if (editor.isEmpty()) return layer;

    for (const QJsonValue& v : editor.value("frames").toArray()) {
        const QJsonObject o = v.toObject();
        FrameData f;
        f.id = str(o.value("id").toString());
        if (f.id.empty() || layer.hasId(f.id)) continue;
        f.title = str(o.value("title").toString());
        if (o.contains("color")) f.color = str(o.value("color").toString());
        const QJsonArray r = o.value("rect").toArray();
        if (r.size() == 4) {
            f.position = {r[0].toDouble(), r[1].toDouble()};
            f.size = {std::max(40.0, r[2].toDouble()), std::max(30.0, r[3].toDouble())};
        }
        layer.frames.push_back(f);
    }
    for (const QJsonValue& v : editor.value("comments").toArray()) {
        const QJsonObject o = v.toObject();
        CommentData c;
        c.id = str(o.value("id").toString());
        if (c.id.empty() || layer.hasId(c.id)) continue;
        c.text = str(o.value("text").toString());
        readVec(o.value("position"), c.position);
        if (o.contains("width")) c.width = std::max(60.0, o.value("width").toDouble());
        layer.comments.push_back(c);
    }
    for (const QJsonValue& v : editor.value("reroutes").toArray()) {
        const QJsonObject o = v.toObject();
        const auto from = PortRef::parse(str(o.value("from").toString()));
        const auto to = PortRef::parse(str(o.value("to").toString()));
        if (!from || !to || layer.reroute(*to)) continue;
        RerouteData r{*from, *to, {}};
        for (const QJsonValue& p : o.value("points").toArray()) {
            glm::dvec2 point;
            if (readVec(p, point)) r.points.push_back(point);
        }
        layer.reroutes.push_back(r);
    }
    // Waypoints of wires that are not in the graph are stale: forget them.
    layer.pruneReroutes(graph);
    return layer;
}

void writeEditorLayer(Graph& graph, const EditorLayer& layer) {
    QJsonObject root;
    if (!graph.extraJson().empty())
        root = QJsonDocument::fromJson(QByteArray::fromStdString(graph.extraJson())).object();
    if (layer.empty()) {
        root.remove("editor");
    } else {
        QJsonObject editor;
        QJsonArray frames, comments, reroutes;
        for (const auto& f : layer.frames)
            frames.append(QJsonObject{{"id", qs(f.id)},
                                      {"title", qs(f.title)},
                                      {"color", qs(f.color)},
                                      {"rect", QJsonArray{f.position.x, f.position.y, f.size.x,
                                                          f.size.y}}});
        for (const auto& c : layer.comments)
            comments.append(QJsonObject{{"id", qs(c.id)},
                                        {"text", qs(c.text)},
                                        {"position", vec(c.position)},
                                        {"width", c.width}});
        for (const auto& r : layer.reroutes) {
            QJsonArray points;
            for (const auto& p : r.points) points.append(vec(p));
            reroutes.append(QJsonObject{
                {"from", qs(r.from.str())}, {"to", qs(r.to.str())}, {"points", points}});
        }
        if (!frames.isEmpty()) editor["frames"] = frames;
        if (!comments.isEmpty()) editor["comments"] = comments;
        if (!reroutes.isEmpty()) editor["reroutes"] = reroutes;
        root["editor"] = editor;
    }
    graph.extraJson() =
        root.isEmpty() ? std::string()
                       : QJsonDocument(root).toJson(QJsonDocument::Compact).toStdString();
}

QColor frameColor(const FrameData& frame) {
    QColor c(qs(frame.color));
    return c.isValid() ? c : QColor(61, 90, 128);
}

const std::vector<std::pair<QString, QString>>& framePalette() {
    static const std::vector<std::pair<QString, QString>> palette = {
        {QObject::tr("Blue"), "#3d5a80"},   {QObject::tr("Green"), "#3f7a4f"},
        {QObject::tr("Orange"), "#9a6a2f"}, {QObject::tr("Red"), "#8a3b3b"},
        {QObject::tr("Purple"), "#674a8a"}, {QObject::tr("Grey"), "#555a63"}};
    return palette;
}

}  // namespace mg

#pragma once
// EditorLayer: what the canvas draws besides nodes and wires — frames, comments and reroute
// dots. It changes no result, so the engine never sees it: it lives in the graph file's
// top-level "editor" object (docs/editor.md, docs/graph-format.md), which mg::Graph keeps
// verbatim in its extra JSON. The model reads it from and writes it into the Graph value, so
// undo, save, autosave and the clipboard carry it with everything else.
#include <QColor>
#include <QString>
#include <glm/vec2.hpp>
#include <string>
#include <vector>

#include "graph/graph.h"

namespace mg {

// A titled, coloured rectangle behind nodes; dragging it moves what lies inside.
struct FrameData {
    std::string id;
    std::string title;
    std::string color = "#3d5a80";  // "#rrggbb"
    glm::dvec2 position{0.0, 0.0};  // top-left
    glm::dvec2 size{320.0, 200.0};
    bool operator==(const FrameData&) const = default;
};

// A sticky note: free text at a point, with a width (its height follows the text).
struct CommentData {
    std::string id;
    std::string text;
    glm::dvec2 position{0.0, 0.0};
    double width = 200.0;
    bool operator==(const CommentData&) const = default;
};

// Waypoints of one connection (editor-only reroute dots), in wire order.
struct RerouteData {
    PortRef from, to;
    std::vector<glm::dvec2> points;
    bool operator==(const RerouteData&) const = default;
};

struct EditorLayer {
    std::vector<FrameData> frames;
    std::vector<CommentData> comments;
    std::vector<RerouteData> reroutes;

    bool empty() const { return frames.empty() && comments.empty() && reroutes.empty(); }
    bool operator==(const EditorLayer&) const = default;

    FrameData* frame(const std::string& id);
    const FrameData* frame(const std::string& id) const;
    CommentData* comment(const std::string& id);
    const CommentData* comment(const std::string& id) const;
    RerouteData* reroute(const PortRef& to);  // the waypoints of the wire feeding `to`
    const RerouteData* reroute(const PortRef& to) const;
    bool hasId(const std::string& id) const;  // a frame or comment with this id
    // A free frame/comment id from `base` ("frame" -> "frame1", "frame2", ...).
    std::string uniqueId(const std::string& base, const std::vector<std::string>& taken = {}) const;
    // Drops waypoints whose connection is gone (or fed from another output now).
    void pruneReroutes(const Graph& graph);
};

// The layer stored in `graph` (empty when the file has none). A malformed "editor" object is
// read as far as it makes sense; the rest is ignored (it is layout, never worth a failed load).
EditorLayer readEditorLayer(const Graph& graph);
// Stores `layer` in `graph`'s extra JSON, leaving its other unknown fields alone; an empty
// layer removes the "editor" key so graphs without frames save exactly as before.
void writeEditorLayer(Graph& graph, const EditorLayer& layer);

QColor frameColor(const FrameData& frame);
// The colours offered in a frame's context menu.
const std::vector<std::pair<QString, QString>>& framePalette();  // (name, "#rrggbb")

}  // namespace mg

#pragma once
// GraphModel: the editor's single source of truth. A QtCore-only QObject over an mg::Graph;
// the canvas, the inspector and the evaluator read it and react to its signals. Every user
// edit goes through a QUndoCommand on the model's QUndoStack; a refused edit (type mismatch,
// cycle, out-of-range value) never enters the stack and returns the engine's message.
#include <QObject>
#include <QPointF>
#include <QRectF>
#include <QStringList>
#include <QUndoStack>
#include <functional>
#include <map>
#include <optional>

#include "editor_layer.h"
#include "graph/graph.h"
#include "nodes/register_all.h"

namespace mg {

// A wire being dragged from a port, used to auto-connect a node created at its drop point.
struct PendingWire {
    PortRef port;
    bool fromOutput = true;  // the wire starts at an output (the new node needs an input)
    PortType type = PortType::Image;
};

class GraphModel : public QObject {
    Q_OBJECT
public:
    explicit GraphModel(const NodeRegistry& registry = builtinRegistry(),
                        QObject* parent = nullptr);

    const Graph& graph() const { return graph_; }
    const NodeRegistry& registry() const { return *registry_; }
    QUndoStack* undoStack() { return &undo_; }

    // --- User edits. Each pushes one undo command; the QString result is the refusal
    // message (empty on success).
    // Adds a node of `type` at `pos`; with a wire, connects its first compatible port to it.
    QString addNode(const QString& type, QPointF pos, QString* newId = nullptr,
                    const std::optional<PendingWire>& wire = {});
    void removeNodes(const QStringList& ids);
    // Connects, replacing what fed `to` before (undo restores it).
    QString connectPorts(const PortRef& from, const PortRef& to);
    void disconnectInputs(const std::vector<PortRef>& inputs);
    // Moves the wire feeding `oldInput` to `newInput` (one undo step).
    QString moveConnection(const PortRef& oldInput, const PortRef& newInput);
    // Moves nodes; consecutive moves of the same set of nodes merge into one undo step.
    void moveNodes(const std::map<std::string, glm::dvec2>& positions);
    // Changes a parameter. Calls with the same non-zero `gesture` (one slider drag) merge.
    QString setParam(const QString& node, const QString& param, const ParamValue& value,
                     int gesture = 0);
    QString resetParam(const QString& node, const QString& param);
    QString setExposed(const QString& node, const QString& param, bool exposed);
    QString renameNode(const QString& node, const QString& name);
    QString setSettings(int workingSize, long long seed);
    // Pastes graph JSON (mg::graphToJson); ids that collide are renamed. `offset` is added to
    // the pasted positions. Returns the new node ids, and in `layerIds` the new frame and
    // comment ids; on failure an empty list and `error` set.
    QStringList paste(const QString& json, QPointF offset, QString* error = nullptr,
                      QStringList* layerIds = nullptr);
    // The selected subgraph (nodes, the connections among them with their reroute dots, their
    // exposures, and the frames/comments in `layerIds`) as JSON.
    QString copyJson(const QStringList& ids, const QStringList& layerIds = {}) const;

    // --- Frames, comments and reroute dots (the editor layer; layout only, no result changes).
    const EditorLayer& layer() const { return layer_; }
    QString addFrame(QRectF rect, const QString& title, QString* newId = nullptr);
    QString addComment(QPointF pos, const QString& text, QString* newId = nullptr);
    QString renameFrame(const QString& id, const QString& title);
    QString setFrameColor(const QString& id, const QString& color);  // "#rrggbb"
    QString setFrameRect(const QString& id, QRectF rect);             // resize (and move)
    QString setCommentText(const QString& id, const QString& text);
    QString setCommentWidth(const QString& id, double width);
    // Inserts a reroute dot at `pos` as the `index`-th waypoint of the wire feeding `input`.
    QString addReroute(const PortRef& input, int index, QPointF pos);
    // Deletes nodes (with their wires), wires (by input), frames/comments and reroute dots
    // (input, waypoint index) as one undo step.
    void deleteItems(const QStringList& nodes, const std::vector<PortRef>& wires,
                     const QStringList& layerIds,
                     const std::vector<std::pair<PortRef, int>>& reroutes);
    // A drag that moved layer items (and maybe nodes) — one undo step. A drag of nodes alone
    // goes through moveNodes, whose consecutive moves merge.
    struct LayoutMove {
        std::map<std::string, glm::dvec2> nodes, frames, comments;
        std::map<PortRef, std::vector<glm::dvec2>> reroutes;  // by input: all its waypoints
        bool empty() const {
            return nodes.empty() && frames.empty() && comments.empty() && reroutes.empty();
        }
    };
    void moveLayout(const LayoutMove& move);

    // Replaces the whole graph as one undoable edit (restoring an autosave).
    void replaceGraph(const QString& text, const Graph& graph);
    // A fresh document (New/Open): replaces the graph and clears the undo history.
    void resetGraph(const Graph& graph);
    bool isModified() const { return !undo_.isClean(); }
    void markSaved() { undo_.setClean(); }
    // Where relative file parameters resolve (the file's folder); not an edit.
    void setBaseDir(const std::string& dir) { graph_.settings().baseDir = dir; }

    // --- Used by the undo commands only: apply a state and emit what changed.
    void applyState(const Graph& target);
    void applyPositions(const std::map<std::string, glm::dvec2>& positions);
    void applyParam(const std::string& node, const std::string& param, const ParamValue& value);

    static QString q(const std::string& s) { return QString::fromStdString(s); }
    static std::string s(const QString& q) { return q.toStdString(); }

signals:
    void nodeAdded(const QString& id);
    void nodeRemoved(const QString& id);
    void connectionAdded(const QString& from, const QString& to);  // "node.port"
    void connectionRemoved(const QString& from, const QString& to);
    void paramChanged(const QString& id, const QString& param);
    void positionChanged(const QString& id);
    void nodeRenamed(const QString& id);
    void exposedChanged();
    void settingsChanged();
    void graphReset();  // everything changed (open/new)
    void layerChanged();  // frames, comments or reroute dots changed
    // After every change; `affectsResults` is false for layout-only edits (move, rename).
    void changed(bool affectsResults);

private:
    // Pushes a command that takes the graph from its current state to `after`.
    void pushState(const QString& text, Graph after);
    // Pushes a state whose editor layer is `layer` (and the graph otherwise as now).
    void pushLayer(const QString& text, const EditorLayer& layer);
    // Applies `edit` to a copy of frame / comment `id` and pushes it (undo text: `undoText`
    // with %1 = the id); the refusal message when there is no such item.
    QString editFrame(const QString& id, const QString& undoText,
                      const std::function<void(FrameData&)>& edit);
    QString editComment(const QString& id, const QString& undoText,
                        const std::function<void(CommentData&)>& edit);

    const NodeRegistry* registry_;
    Graph graph_;
    EditorLayer layer_;  // readEditorLayer(graph_), kept in step by applyState
    QUndoStack undo_;
};

// A unique node id in `graph` derived from `wanted` ("blur" -> "blur2"), also avoiding `taken`.
std::string uniqueNodeId(const Graph& graph, const std::string& wanted,
                         const std::vector<std::string>& taken = {});

}  // namespace mg

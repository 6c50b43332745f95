#pragma once
// The undo commands of the editor. Structural edits (add, delete, connect, disconnect, paste,
// expose, settings) store the graph before and after: graphs are small values, and restoring
// whole states keeps node and connection order, so undo gives back the exact same file.
// Moves and parameter changes are fine-grained so that drags merge into one step.
#include <QUndoCommand>
#include <map>

#include "graph_model.h"

namespace mg {

enum CommandId { kMoveCommandId = 1001, kParamCommandId = 1002 };

class StateCommand : public QUndoCommand {
public:
    StateCommand(GraphModel* model, const QString& text, Graph before, Graph after);
    void redo() override;
    void undo() override;

private:
    GraphModel* model_;
    Graph before_, after_;
};

class MoveCommand : public QUndoCommand {
public:
    MoveCommand(GraphModel* model, std::map<std::string, glm::dvec2> before,
                std::map<std::string, glm::dvec2> after);
    void redo() override;
    void undo() override;
    int id() const override { return kMoveCommandId; }
    bool mergeWith(const QUndoCommand* other) override;

private:
    GraphModel* model_;
    std::map<std::string, glm::dvec2> before_, after_;
};

class ParamCommand : public QUndoCommand {
public:
    ParamCommand(GraphModel* model, std::string node, std::string param, ParamValue before,
                 ParamValue after, int gesture);
    void redo() override;
    void undo() override;
    int id() const override { return kParamCommandId; }
    bool mergeWith(const QUndoCommand* other) override;

private:
    GraphModel* model_;
    std::string node_, param_;
    ParamValue before_, after_;
    int gesture_;
};

}  // namespace mg

#include "graph_commands.h"

namespace mg {

StateCommand::StateCommand(GraphModel* model, const QString& text, Graph before, Graph after)
    : QUndoCommand(text), model_(model), before_(std::move(before)), after_(std::move(after)) {}

void StateCommand::redo() { model_->applyState(after_); }
void StateCommand::undo() { model_->applyState(before_); }

MoveCommand::MoveCommand(GraphModel* model, std::map<std::string, glm::dvec2> before,
                         std::map<std::string, glm::dvec2> after)
    : model_(model), before_(std::move(before)), after_(std::move(after)) {
    setText(after_.size() == 1 ? QObject::tr("Move %1").arg(GraphModel::q(after_.begin()->first))
                               : QObject::tr("Move %1 nodes").arg(after_.size()));
}

void MoveCommand::redo() { model_->applyPositions(after_); }
void MoveCommand::undo() { model_->applyPositions(before_); }

bool MoveCommand::mergeWith(const QUndoCommand* other) {
    auto* move = static_cast<const MoveCommand*>(other);
    // Only moves of the same set of nodes merge: dragging a node twice is one step, moving
    // another node afterwards is a new one.
    if (move->after_.size() != after_.size()) return false;
    for (const auto& [id, pos] : move->after_)
        if (!after_.count(id)) return false;
    after_ = move->after_;
    return true;
}

ParamCommand::ParamCommand(GraphModel* model, std::string node, std::string param,
                           ParamValue before, ParamValue after, int gesture)
    : model_(model),
      node_(std::move(node)),
      param_(std::move(param)),
      before_(std::move(before)),
      after_(std::move(after)),
      gesture_(gesture) {
    setText(QObject::tr("Set %1.%2").arg(GraphModel::q(node_), GraphModel::q(param_)));
}

void ParamCommand::redo() { model_->applyParam(node_, param_, after_); }
void ParamCommand::undo() { model_->applyParam(node_, param_, before_); }

bool ParamCommand::mergeWith(const QUndoCommand* other) {
    auto* p = static_cast<const ParamCommand*>(other);
    if (gesture_ == 0 || p->gesture_ != gesture_ || p->node_ != node_ || p->param_ != param_)
        return false;
    after_ = p->after_;
    return true;
}

}  // namespace mg

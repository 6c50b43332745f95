#include "map_input_row.h"

#include <QFileDialog>
#include <QHBoxLayout>
#include <QLabel>
#include <QToolButton>
#include <QUndoStack>

namespace mg {

MapInputRow::MapInputRow(GraphModel* model, QString node, const PortSpec& input, QWidget* parent)
    : QWidget(parent), model_(model), node_(std::move(node)), input_(input.name) {
    auto* row = new QHBoxLayout(this);
    row->setContentsMargins(0, 0, 0, 0);
    const QString src = source();
    label_ = new QLabel(src.isEmpty() ? tr("none") : QStringLiteral("← ") + src, this);
    label_->setToolTip(GraphModel::q(input.description));
    if (src.isEmpty()) label_->setStyleSheet(QStringLiteral("color: gray;"));
    row->addWidget(label_, 1);
    auto* load = new QToolButton(this);
    load->setText(tr("Image…"));
    load->setToolTip(tr("Feed this input from an image file (adds an Image Read node)"));
    connect(load, &QToolButton::clicked, this, [this] {
        const QString file = askImageFile ? askImageFile() : QString();
        if (file.isEmpty()) return;
        const QString problem = loadImage(file);
        if (!problem.isEmpty()) emit statusMessage(problem, 6000);
    });
    row->addWidget(load);
    auto* clearButton = new QToolButton(this);
    clearButton->setText(QStringLiteral("×"));
    clearButton->setToolTip(tr("Disconnect this input"));
    clearButton->setEnabled(!src.isEmpty());
    connect(clearButton, &QToolButton::clicked, this, &MapInputRow::clear);
    row->addWidget(clearButton);
    askImageFile = [this] {
        return QFileDialog::getOpenFileName(this, tr("Image for %1").arg(GraphModel::q(input_)),
                                            {}, tr("Images (*.exr *.png *.jpg *.jpeg)"));
    };
}

QString MapInputRow::source() const {
    const auto src = model_->graph().sourceOf({GraphModel::s(node_), input_});
    return src ? GraphModel::q(src->str()) : QString();
}

QString MapInputRow::loadImage(const QString& file) {
    const Graph& g = model_->graph();
    const glm::dvec2 at = g.node(GraphModel::s(node_)).position;
    QUndoStack* undo = model_->undoStack();
    undo->beginMacro(tr("Load %1 map").arg(GraphModel::q(input_)));
    QString reader;
    QString problem = model_->addNode(QStringLiteral("io.image_read"),
                                      QPointF(at.x - 240.0, at.y + 40.0), &reader);
    if (problem.isEmpty())
        problem = model_->setParam(reader, QStringLiteral("file"), GraphModel::s(file));
    if (problem.isEmpty())
        problem = model_->connectPorts({GraphModel::s(reader), "image"},
                                       {GraphModel::s(node_), input_});
    undo->endMacro();
    if (!problem.isEmpty()) undo->undo();  // nothing half-done stays behind
    return problem;
}

void MapInputRow::clear() { model_->disconnectInputs({{GraphModel::s(node_), input_}}); }

}  // namespace mg

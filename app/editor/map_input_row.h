#pragma once
// A 2D-map input in the inspector: an optional Image input of the selected node (a density,
// mask, albedo or guide map). It shows what feeds the input — a wire from another node, or
// nothing — and lets the user feed it from an image file (a new io.image_read node wired in,
// one undo step) or clear it, without going to the canvas.
#include <QWidget>
#include <functional>

#include "graph_model.h"

class QLabel;

namespace mg {

class MapInputRow : public QWidget {
    Q_OBJECT
public:
    MapInputRow(GraphModel* model, QString node, const PortSpec& input, QWidget* parent);

    // "crack.height", or empty when nothing is connected.
    QString source() const;
    // Feeds the input from `file` through a new io.image_read node left of the node (one undo
    // step: add, set the file, connect). Returns the refusal message, empty on success.
    QString loadImage(const QString& file);
    // Disconnects the input (undoable).
    void clear();

    // Asked for the image file; tests replace it. Default: a file dialog.
    std::function<QString()> askImageFile;

signals:
    void statusMessage(const QString& text, int timeoutMs);

private:
    GraphModel* model_;
    QString node_;
    std::string input_;
    QLabel* label_;
};

}  // namespace mg

#pragma once
// The "Exposed" panel: the graph's exposed parameters (what presets and the CLI's --set
// show), with their public name, the node parameter they drive and its current value.
#include <QWidget>

#include "graph_model.h"

class QTreeWidget;

namespace mg {

class ExposedPanel : public QWidget {
    Q_OBJECT
public:
    explicit ExposedPanel(GraphModel* model, QWidget* parent = nullptr);
    QTreeWidget* tree() const { return tree_; }

signals:
    void nodeRequested(const QString& id);  // double-click: select and inspect it

private:
    void refresh();
    GraphModel* model_;
    QTreeWidget* tree_;
};

}  // namespace mg

#include "exposed_panel.h"

#include <QHeaderView>
#include <QPushButton>
#include <QTreeWidget>
#include <QVBoxLayout>

namespace mg {

ExposedPanel::ExposedPanel(GraphModel* model, QWidget* parent) : QWidget(parent), model_(model) {
    auto* v = new QVBoxLayout(this);
    v->setContentsMargins(4, 4, 4, 4);
    tree_ = new QTreeWidget(this);
    tree_->setHeaderLabels({tr("Name"), tr("Parameter"), tr("Value")});
    tree_->setRootIsDecorated(false);
    tree_->header()->setSectionResizeMode(QHeaderView::ResizeToContents);
    v->addWidget(tree_);
    auto* unexpose = new QPushButton(tr("Unexpose"), this);
    v->addWidget(unexpose);
    connect(unexpose, &QPushButton::clicked, this, [this] {
        auto* item = tree_->currentItem();
        if (!item) return;
        model_->setExposed(item->data(0, Qt::UserRole).toString(),
                           item->data(0, Qt::UserRole + 1).toString(), false);
    });
    connect(tree_, &QTreeWidget::itemDoubleClicked, this, [this](QTreeWidgetItem* item) {
        emit nodeRequested(item->data(0, Qt::UserRole).toString());
    });
    connect(model_, &GraphModel::exposedChanged, this, &ExposedPanel::refresh);
    connect(model_, &GraphModel::graphReset, this, &ExposedPanel::refresh);
    connect(model_, &GraphModel::paramChanged, this, &ExposedPanel::refresh);
    refresh();
}

void ExposedPanel::refresh() {
    tree_->clear();
    const Graph& g = model_->graph();
    for (const auto& e : g.exposed()) {
        auto* item = new QTreeWidgetItem(tree_);
        item->setText(0, GraphModel::q(e.name));
        item->setText(1, GraphModel::q(e.node + "." + e.param));
        if (g.hasNode(e.node))
            item->setText(2, GraphModel::q(paramValueToString(g.param(e.node, e.param))));
        item->setData(0, Qt::UserRole, GraphModel::q(e.node));
        item->setData(0, Qt::UserRole + 1, GraphModel::q(e.param));
    }
}

}  // namespace mg

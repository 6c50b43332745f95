#include "node_menu.h"

#include <QKeyEvent>
#include <QLineEdit>
#include <QListWidget>
#include <QVBoxLayout>

namespace mg {

bool acceptsWire(const NodeDef& def, const PendingWire& wire) {
    for (const auto& p : wire.fromOutput ? def.inputs : def.outputs)
        if (p.type == wire.type) return true;
    return false;
}

NodeMenu::NodeMenu(const NodeRegistry& registry, std::optional<PendingWire> wire, QWidget* parent)
    : QFrame(parent, Qt::Popup) {
    setAttribute(Qt::WA_DeleteOnClose);
    setFrameShape(QFrame::StyledPanel);
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    filter_ = new QLineEdit(this);
    filter_->setPlaceholderText(wire ? tr("Search compatible nodes…") : tr("Search nodes…"));
    filter_->setClearButtonEnabled(true);
    list_ = new QListWidget(this);
    list_->setMinimumSize(300, 320);
    layout->addWidget(filter_);
    layout->addWidget(list_);

    for (const NodeDef* def : registry.all()) {
        if (wire && !acceptsWire(*def, *wire)) continue;
        const QString label = GraphModel::q(def->label.empty() ? def->type : def->label);
        const QString category = GraphModel::q(def->category);
        auto* item = new QListWidgetItem(
            QStringLiteral("%1   —  %2").arg(label, category.isEmpty() ? GraphModel::q(def->type)
                                                                     : category),
            list_);
        item->setData(Qt::UserRole, GraphModel::q(def->type));
        // What the filter matches.
        item->setData(Qt::UserRole + 1,
                      QStringLiteral("%1 %2 %3").arg(label, GraphModel::q(def->type), category));
        item->setToolTip(QStringLiteral("%1\n%2").arg(GraphModel::q(def->type),
                                                      GraphModel::q(def->description)));
    }
    if (list_->count() > 0) list_->setCurrentRow(0);

    connect(filter_, &QLineEdit::textChanged, this, &NodeMenu::applyFilter);
    connect(filter_, &QLineEdit::returnPressed, this, &NodeMenu::choose);
    connect(list_, &QListWidget::itemActivated, this, &NodeMenu::choose);
    connect(list_, &QListWidget::itemClicked, this, &NodeMenu::choose);
    filter_->installEventFilter(this);
}

void NodeMenu::popupAt(const QPoint& globalPos) {
    move(globalPos);
    show();
    raise();
    activateWindow();
    filter_->setFocus();
}

QStringList NodeMenu::visibleTypes() const {
    QStringList types;
    for (int i = 0; i < list_->count(); ++i)
        if (!list_->item(i)->isHidden()) types << list_->item(i)->data(Qt::UserRole).toString();
    return types;
}

void NodeMenu::applyFilter(const QString& text) {
    const QStringList words = text.split(' ', Qt::SkipEmptyParts);
    QListWidgetItem* first = nullptr;
    for (int i = 0; i < list_->count(); ++i) {
        QListWidgetItem* item = list_->item(i);
        const QString hay = item->data(Qt::UserRole + 1).toString();
        bool match = true;
        for (const auto& w : words) match &= hay.contains(w, Qt::CaseInsensitive);
        item->setHidden(!match);
        if (match && !first) first = item;
    }
    list_->setCurrentItem(first);
}

void NodeMenu::choose() {
    QListWidgetItem* item = list_->currentItem();
    if (!item || item->isHidden()) return;
    const QString type = item->data(Qt::UserRole).toString();
    close();
    emit typeChosen(type);
}

bool NodeMenu::eventFilter(QObject* watched, QEvent* event) {
    if (watched == filter_ && event->type() == QEvent::KeyPress) {
        auto* key = static_cast<QKeyEvent*>(event);
        if (key->key() == Qt::Key_Down || key->key() == Qt::Key_Up) {
            // Arrows move through the visible entries while typing continues in the filter.
            const int step = key->key() == Qt::Key_Down ? 1 : -1;
            int row = list_->currentRow();
            for (int i = row + step; i >= 0 && i < list_->count(); i += step)
                if (!list_->item(i)->isHidden()) {
                    list_->setCurrentRow(i);
                    break;
                }
            return true;
        }
        if (key->key() == Qt::Key_Escape) {
            close();
            return true;
        }
    }
    return QFrame::eventFilter(watched, event);
}

}  // namespace mg

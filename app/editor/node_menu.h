#pragma once
// The searchable node menu (Tab / Space, or a wire dropped into empty space): a filter line
// over every registered node type, matched against label, type id and category. With a
// pending wire it lists only node types with a compatible port.
#include <QFrame>
#include <optional>

#include "graph/registry.h"
#include "graph_model.h"

class QLineEdit;
class QListWidget;

namespace mg {

class NodeMenu : public QFrame {
    Q_OBJECT
public:
    NodeMenu(const NodeRegistry& registry, std::optional<PendingWire> wire,
             QWidget* parent = nullptr);

    QLineEdit* filterEdit() const { return filter_; }
    QListWidget* list() const { return list_; }
    QStringList visibleTypes() const;
    void popupAt(const QPoint& globalPos);

signals:
    void typeChosen(const QString& type);

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    void applyFilter(const QString& text);
    void choose();

    QLineEdit* filter_;
    QListWidget* list_;
};

// True if a node of `def` can take the wire (has a port of its type on the other side).
bool acceptsWire(const NodeDef& def, const PendingWire& wire);

}  // namespace mg

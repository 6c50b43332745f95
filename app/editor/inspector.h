#pragma once
// Inspector: the parameters of the selected node, one editor row per parameter with the
// widget its type and UI hint call for (slider + typed entry within soft/hard ranges, angle
// dial, int spin with a dice for seeds, checkbox, enum combo, colour button, vec2 pair, text,
// file picker), a reset-to-default button and an "exposed" checkbox. With nothing selected it
// shows the graph settings. Every change goes through the GraphModel (undoable); model
// signals update the widgets, so undo shows immediately.
#include <QHash>
#include <QWidget>

#include "graph_model.h"

class QFormLayout;
class QLabel;
class QLineEdit;
class QVBoxLayout;
class QScrollArea;

namespace mg {

class MapInputRow;

class ParamEditor;

class Inspector : public QWidget {
    Q_OBJECT
public:
    explicit Inspector(GraphModel* model, QWidget* parent = nullptr);

    void showNode(const QString& id);  // empty: graph settings
    const QString& node() const { return node_; }
    ParamEditor* editor(const QString& param) const { return editors_.value(param); }
    // The row of an optional image input (a 2D-map parameter), or null.
    MapInputRow* mapRow(const QString& input) const { return mapRows_.value(input); }
    // A fresh id for one slider drag, so its changes merge into one undo step.
    static int newGesture();

signals:
    void statusMessage(const QString& text, int timeoutMs);

private:
    void rebuild();
    void refreshValues(const QString& param = {});
    void refreshExposed();

    GraphModel* model_;
    QString node_;
    QVBoxLayout* outer_;
    QWidget* content_ = nullptr;
    QLineEdit* nameEdit_ = nullptr;
    QHash<QString, ParamEditor*> editors_;
    QHash<QString, MapInputRow*> mapRows_;
};

// One parameter row (public for tests: they drive the widgets as a user would).
class ParamEditor : public QWidget {
    Q_OBJECT
public:
    ParamEditor(GraphModel* model, QString node, const ParamSpec& spec, QWidget* parent);
    void setValue(const ParamValue& v);
    void setExposed(bool on);
    QWidget* valueWidget() const { return value_; }  // slider row, spin, checkbox, combo, ...
    QWidget* resetButton() const { return reset_; }
    QWidget* exposeBox() const { return expose_; }
    const ParamSpec& spec() const { return spec_; }

signals:
    void statusMessage(const QString& text, int timeoutMs);

private:
    void commit(const ParamValue& v, int gesture = 0);
    void buildWidget();

    GraphModel* model_;
    QString node_;
    ParamSpec spec_;
    QWidget* value_ = nullptr;
    QWidget* reset_ = nullptr;
    QWidget* expose_ = nullptr;
    std::function<void(const ParamValue&)> show_;  // puts a value into the widgets
    int gesture_ = 0;                               // non-zero while a slider is held
};

}  // namespace mg

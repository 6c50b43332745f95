#include "inspector.h"

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QDial>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRandomGenerator>
#include <QScrollArea>
#include <QSlider>
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>
#include <cmath>

#include "map_input_row.h"

namespace mg {

namespace {

constexpr int kSliderSteps = 1000;

QString colorStyle(const glm::dvec4& c) {
    const QColor q = QColor::fromRgbF(std::clamp(c.r, 0.0, 1.0), std::clamp(c.g, 0.0, 1.0),
                                      std::clamp(c.b, 0.0, 1.0));
    return QStringLiteral("background-color: %1; border: 1px solid #222; min-width: 60px;")
        .arg(q.name());
}

// The slider's range: the soft range, else the hard range, else [0, 1] around the default.
std::pair<double, double> sliderRange(const ParamSpec& s) {
    double lo = s.softMin ? *s.softMin : (s.min ? *s.min : 0.0);
    double hi = s.softMax ? *s.softMax : (s.max ? *s.max : 1.0);
    if (!(hi > lo)) hi = lo + 1.0;
    return {lo, hi};
}

}  // namespace

int Inspector::newGesture() {
    static int counter = 0;
    return ++counter;
}

ParamEditor::ParamEditor(GraphModel* model, QString node, const ParamSpec& spec, QWidget* parent)
    : QWidget(parent), model_(model), node_(std::move(node)), spec_(spec) {
    auto* row = new QHBoxLayout(this);
    row->setContentsMargins(0, 0, 0, 0);
    buildWidget();
    row->addWidget(value_, 1);
    auto* reset = new QToolButton(this);
    reset->setText(QStringLiteral("↺"));
    reset->setToolTip(tr("Reset to default (%1)")
                          .arg(GraphModel::q(paramValueToString(spec_.defaultValue))));
    reset->setAutoRaise(true);
    connect(reset, &QToolButton::clicked, this, [this] {
        const QString problem = model_->resetParam(node_, GraphModel::q(spec_.name));
        if (!problem.isEmpty()) emit statusMessage(problem, 6000);
    });
    reset_ = reset;
    row->addWidget(reset);
    auto* expose = new QCheckBox(this);
    expose->setToolTip(tr("Expose as a graph parameter (presets, CLI --set)"));
    connect(expose, &QCheckBox::toggled, this, [this](bool on) {
        const QString problem = model_->setExposed(node_, GraphModel::q(spec_.name), on);
        if (!problem.isEmpty()) emit statusMessage(problem, 6000);
    });
    expose_ = expose;
    row->addWidget(expose);
}

void ParamEditor::commit(const ParamValue& v, int gesture) {
    const QString problem = model_->setParam(node_, GraphModel::q(spec_.name), v, gesture);
    if (!problem.isEmpty()) {
        emit statusMessage(problem, 6000);
        setValue(model_->graph().param(GraphModel::s(node_), spec_.name));  // show what holds
    }
}

void ParamEditor::setValue(const ParamValue& v) {
    show_(v);
    reset_->setEnabled(!(v == spec_.defaultValue));
}

void ParamEditor::setExposed(bool on) {
    QSignalBlocker block(expose_);
    static_cast<QCheckBox*>(expose_)->setChecked(on);
}

void ParamEditor::buildWidget() {
    const QString tip = GraphModel::q(spec_.description);
    switch (spec_.type) {
        case ParamType::Float: {
            auto* box = new QWidget(this);
            auto* h = new QHBoxLayout(box);
            h->setContentsMargins(0, 0, 0, 0);
            auto* spin = new QDoubleSpinBox(box);
            spin->setRange(spec_.min ? *spec_.min : -1e9, spec_.max ? *spec_.max : 1e9);
            spin->setDecimals(4);
            spin->setKeyboardTracking(false);  // typed entry commits on Enter / focus out
            auto [lo, hi] = sliderRange(spec_);
            spin->setSingleStep((hi - lo) / 100.0);
            QWidget* control = nullptr;
            QAbstractSlider* slider = nullptr;
            if (spec_.hint == UiHint::Angle) {
                auto* dial = new QDial(box);
                dial->setRange(0, 360);
                dial->setWrapping(true);
                dial->setFixedSize(36, 36);
                box->setMinimumHeight(38);  // the row grows to show the whole dial
                slider = dial;
                control = dial;
            } else {
                auto* s = new QSlider(Qt::Horizontal, box);
                s->setRange(0, kSliderSteps);
                slider = s;
                control = s;
            }
            const bool angle = spec_.hint == UiHint::Angle;
            auto toSlider = [=](double v) {
                if (angle) return int(std::lround(std::fmod(std::fmod(v, 360.0) + 360.0, 360.0)));
                return int(std::lround((v - lo) / (hi - lo) * kSliderSteps));
            };
            auto fromSlider = [=](int i) {
                if (angle) return double(i);
                return lo + (hi - lo) * double(i) / kSliderSteps;
            };
            h->addWidget(control, 1);
            h->addWidget(spin);
            connect(slider, &QAbstractSlider::sliderPressed, this,
                    [this] { gesture_ = Inspector::newGesture(); });
            connect(slider, &QAbstractSlider::sliderReleased, this, [this] { gesture_ = 0; });
            connect(slider, &QAbstractSlider::valueChanged, this, [=, this](int i) {
                double v = fromSlider(i);
                if (spec_.min) v = std::max(v, *spec_.min);
                if (spec_.max) v = std::min(v, *spec_.max);
                // Keyboard and wheel steps on the slider are single edits; a drag is one gesture.
                commit(v, slider->isSliderDown() ? gesture_ : 0);
            });
            connect(spin, &QDoubleSpinBox::valueChanged, this, [this](double v) { commit(v); });
            show_ = [=](const ParamValue& v) {
                const double d = std::get<double>(v);
                QSignalBlocker b1(spin), b2(slider);
                spin->setValue(d);
                if (!slider->isSliderDown()) slider->setValue(std::clamp(toSlider(d), slider->minimum(), slider->maximum()));
            };
            control->setToolTip(tip);
            value_ = box;
            break;
        }
        case ParamType::Int: {
            auto* box = new QWidget(this);
            auto* h = new QHBoxLayout(box);
            h->setContentsMargins(0, 0, 0, 0);
            auto* spin = new QSpinBox(box);
            spin->setRange(spec_.min ? int(std::max(*spec_.min, -2e9)) : -2000000000,
                           spec_.max ? int(std::min(*spec_.max, 2e9)) : 2000000000);
            spin->setKeyboardTracking(false);
            h->addWidget(spin, 1);
            if (spec_.hint == UiHint::Seed) {
                auto* dice = new QToolButton(box);
                dice->setText(tr("Random"));
                dice->setToolTip(tr("New random seed"));
                connect(dice, &QToolButton::clicked, this, [this, spin] {
                    const int hi = std::min(spin->maximum(), 99999);
                    commit((long long)QRandomGenerator::global()->bounded(spin->minimum(), hi + 1));
                });
                h->addWidget(dice);
            }
            connect(spin, &QSpinBox::valueChanged, this, [this](int v) { commit((long long)v); });
            show_ = [spin](const ParamValue& v) {
                QSignalBlocker b(spin);
                spin->setValue(int(std::get<long long>(v)));
            };
            value_ = box;
            break;
        }
        case ParamType::Bool: {
            auto* check = new QCheckBox(this);
            connect(check, &QCheckBox::toggled, this, [this](bool on) { commit(on); });
            show_ = [check](const ParamValue& v) {
                QSignalBlocker b(check);
                check->setChecked(std::get<bool>(v));
            };
            value_ = check;
            break;
        }
        case ParamType::Enum: {
            auto* combo = new QComboBox(this);
            for (const auto& c : spec_.choices) combo->addItem(GraphModel::q(c));
            connect(combo, &QComboBox::activated, this, [this, combo](int i) {
                commit(GraphModel::s(combo->itemText(i)));
            });
            show_ = [combo](const ParamValue& v) {
                QSignalBlocker b(combo);
                combo->setCurrentText(GraphModel::q(std::get<std::string>(v)));
            };
            value_ = combo;
            break;
        }
        case ParamType::Color: {
            auto* button = new QPushButton(this);
            button->setToolTip(tip.isEmpty() ? tr("Pick a colour") : tip);
            auto current = std::make_shared<glm::dvec4>(1.0);
            connect(button, &QPushButton::clicked, this, [this, current] {
                const glm::dvec4 c = *current;
                const QColor picked = QColorDialog::getColor(
                    QColor::fromRgbF(std::clamp(c.r, 0.0, 1.0), std::clamp(c.g, 0.0, 1.0),
                                     std::clamp(c.b, 0.0, 1.0), std::clamp(c.a, 0.0, 1.0)),
                    this, GraphModel::q(spec_.label.empty() ? spec_.name : spec_.label),
                    QColorDialog::ShowAlphaChannel);
                if (picked.isValid())
                    commit(glm::dvec4(picked.redF(), picked.greenF(), picked.blueF(),
                                      picked.alphaF()));
            });
            show_ = [button, current](const ParamValue& v) {
                *current = std::get<glm::dvec4>(v);
                button->setStyleSheet(colorStyle(*current));
                button->setText(QString());
            };
            value_ = button;
            break;
        }
        case ParamType::Vec2: {
            auto* box = new QWidget(this);
            auto* h = new QHBoxLayout(box);
            h->setContentsMargins(0, 0, 0, 0);
            auto* x = new QDoubleSpinBox(box);
            auto* y = new QDoubleSpinBox(box);
            for (auto* s : {x, y}) {
                s->setRange(-1e9, 1e9);
                s->setDecimals(4);
                s->setSingleStep(0.01);
                s->setKeyboardTracking(false);
                h->addWidget(s);
            }
            auto send = [this, x, y] { commit(glm::dvec2(x->value(), y->value())); };
            connect(x, &QDoubleSpinBox::valueChanged, this, send);
            connect(y, &QDoubleSpinBox::valueChanged, this, send);
            show_ = [x, y](const ParamValue& v) {
                const auto p = std::get<glm::dvec2>(v);
                QSignalBlocker b1(x), b2(y);
                x->setValue(p.x);
                y->setValue(p.y);
            };
            value_ = box;
            break;
        }
        case ParamType::String:
        case ParamType::File: {
            auto* box = new QWidget(this);
            auto* h = new QHBoxLayout(box);
            h->setContentsMargins(0, 0, 0, 0);
            auto* edit = new QLineEdit(box);
            h->addWidget(edit, 1);
            connect(edit, &QLineEdit::editingFinished, this,
                    [this, edit] { commit(GraphModel::s(edit->text())); });
            if (spec_.type == ParamType::File) {
                auto* browse = new QToolButton(box);
                browse->setText(QStringLiteral("…"));
                browse->setToolTip(tr("Choose a file"));
                connect(browse, &QToolButton::clicked, this, [this, edit] {
                    const Graph& g = model_->graph();
                    const bool writes = g.defOf(GraphModel::s(node_)).isOutput;
                    const QString start =
                        GraphModel::q(g.settings().resolvePath(GraphModel::s(edit->text())));
                    const QString file = writes ? QFileDialog::getSaveFileName(this, {}, start)
                                                : QFileDialog::getOpenFileName(this, {}, start);
                    if (!file.isEmpty()) commit(GraphModel::s(file));
                });
                h->addWidget(browse);
            }
            show_ = [edit](const ParamValue& v) {
                QSignalBlocker b(edit);
                edit->setText(GraphModel::q(std::get<std::string>(v)));
            };
            value_ = box;
            break;
        }
    }
    if (value_->toolTip().isEmpty()) value_->setToolTip(tip);
}

Inspector::Inspector(GraphModel* model, QWidget* parent) : QWidget(parent), model_(model) {
    outer_ = new QVBoxLayout(this);
    outer_->setContentsMargins(6, 6, 6, 6);
    connect(model_, &GraphModel::paramChanged, this, [this](const QString& id, const QString& p) {
        if (id == node_) refreshValues(p);
    });
    connect(model_, &GraphModel::exposedChanged, this, &Inspector::refreshExposed);
    connect(model_, &GraphModel::nodeRemoved, this, [this](const QString& id) {
        if (id == node_) showNode({});
    });
    connect(model_, &GraphModel::nodeRenamed, this, [this](const QString& id) {
        if (id == node_ && nameEdit_)
            nameEdit_->setText(GraphModel::q(model_->graph().node(GraphModel::s(id)).name));
    });
    connect(model_, &GraphModel::settingsChanged, this, [this] {
        if (node_.isEmpty()) rebuild();
    });
    connect(model_, &GraphModel::graphReset, this, [this] { showNode({}); });
    // A wire into one of the node's map inputs changes what its row shows.
    auto wired = [this](const QString&, const QString& to) {
        if (!node_.isEmpty() && to.section('.', 0, 0) == node_) rebuild();
    };
    connect(model_, &GraphModel::connectionAdded, this, wired);
    connect(model_, &GraphModel::connectionRemoved, this, wired);
    rebuild();
}

void Inspector::showNode(const QString& id) {
    node_ = model_->graph().hasNode(GraphModel::s(id)) ? id : QString();
    rebuild();
}

void Inspector::rebuild() {
    if (content_) {
        // Deferred: rebuild may run inside a signal of one of these widgets.
        outer_->removeWidget(content_);
        content_->hide();
        content_->deleteLater();
    }
    editors_.clear();
    mapRows_.clear();
    nameEdit_ = nullptr;
    content_ = new QWidget(this);
    auto* v = new QVBoxLayout(content_);
    v->setContentsMargins(0, 0, 0, 0);
    auto* form = new QFormLayout;
    form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
    const Graph& g = model_->graph();

    if (node_.isEmpty()) {
        auto* title = new QLabel(tr("<b>Graph settings</b>"), content_);
        v->addWidget(title);
        auto* size = new QSpinBox(content_);
        size->setRange(1, 16384);
        size->setValue(g.settings().workingSize);
        size->setKeyboardTracking(false);
        auto* seed = new QSpinBox(content_);
        seed->setRange(-2000000000, 2000000000);
        seed->setValue(int(g.settings().seed));
        seed->setKeyboardTracking(false);
        auto apply = [this, size, seed] {
            const QString problem = model_->setSettings(size->value(), seed->value());
            if (!problem.isEmpty()) emit statusMessage(problem, 6000);
        };
        connect(size, &QSpinBox::valueChanged, this, apply);
        connect(seed, &QSpinBox::valueChanged, this, apply);
        form->addRow(tr("Working size"), size);
        form->addRow(tr("Seed"), seed);
        v->addLayout(form);
        v->addWidget(new QLabel(tr("Select a node to edit its parameters."), content_));
        v->addStretch(1);
        outer_->addWidget(content_);
        return;
    }

    const NodeInstance& n = g.node(GraphModel::s(node_));
    const NodeDef& def = g.defOf(n.id);
    auto* title = new QLabel(QStringLiteral("<b>%1</b> <span style='color:gray'>%2 · %3</span>")
                                 .arg(GraphModel::q(def.label).toHtmlEscaped(), node_,
                                      GraphModel::q(def.type)),
                             content_);
    title->setWordWrap(true);
    v->addWidget(title);
    if (!def.description.empty()) {
        auto* desc = new QLabel(GraphModel::q(def.description), content_);
        desc->setWordWrap(true);
        desc->setStyleSheet(QStringLiteral("color: gray;"));
        v->addWidget(desc);
    }
    nameEdit_ = new QLineEdit(GraphModel::q(n.name), content_);
    nameEdit_->setPlaceholderText(GraphModel::q(def.label));
    connect(nameEdit_, &QLineEdit::editingFinished, this, [this] {
        if (nameEdit_) model_->renameNode(node_, nameEdit_->text());
    });
    form->addRow(tr("Name"), nameEdit_);
    for (const auto& spec : def.params) {
        auto* editor = new ParamEditor(model_, node_, spec, content_);
        connect(editor, &ParamEditor::statusMessage, this, &Inspector::statusMessage);
        editors_.insert(GraphModel::q(spec.name), editor);
        auto* label = new QLabel(GraphModel::q(spec.label.empty() ? spec.name : spec.label), content_);
        label->setToolTip(QStringLiteral("%1\n%2").arg(GraphModel::q(spec.name),
                                                       GraphModel::q(spec.description)));
        form->addRow(label, editor);
    }
    // Optional image inputs are the node's 2D-map parameters: fed by a wire or an image file.
    for (const auto& input : def.inputs) {
        if (!input.optional || input.type != PortType::Image) continue;
        auto* row = new MapInputRow(model_, node_, input, content_);
        connect(row, &MapInputRow::statusMessage, this, &Inspector::statusMessage);
        mapRows_.insert(GraphModel::q(input.name), row);
        auto* label = new QLabel(tr("%1 map").arg(GraphModel::q(input.name)), content_);
        label->setToolTip(GraphModel::q(input.description));
        form->addRow(label, row);
    }
    v->addLayout(form);
    if (def.params.empty()) v->addWidget(new QLabel(tr("This node has no parameters."), content_));
    auto* legend = new QLabel(tr("↺ reset to default · ☐ expose as graph parameter"), content_);
    legend->setStyleSheet(QStringLiteral("color: gray; font-size: small;"));
    v->addWidget(legend);
    v->addStretch(1);
    outer_->addWidget(content_);
    refreshValues();
    refreshExposed();
}

void Inspector::refreshValues(const QString& param) {
    if (node_.isEmpty()) return;
    const NodeInstance& n = model_->graph().node(GraphModel::s(node_));
    for (auto it = editors_.begin(); it != editors_.end(); ++it)
        if (param.isEmpty() || it.key() == param)
            it.value()->setValue(n.params.at(GraphModel::s(it.key())));
}

void Inspector::refreshExposed() {
    for (auto it = editors_.begin(); it != editors_.end(); ++it) {
        bool on = false;
        for (const auto& e : model_->graph().exposed())
            on |= e.node == GraphModel::s(node_) && e.param == GraphModel::s(it.key());
        it.value()->setExposed(on);
    }
}

}  // namespace mg

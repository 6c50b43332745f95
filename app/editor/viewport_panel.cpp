#include "viewport_panel.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QEvent>
#include <QVBoxLayout>
#include <thread>

#include "graph/btf.h"
#include "graph/image.h"
#include "viewport/btf_shading.h"

namespace mg {

ViewportPanel::ViewportPanel(QWidget* parent)
    : QWidget(parent), life_(std::make_shared<Life>()) {
    viewport_ = new ViewportWidget(this);
    viewport_->setTiling(2.0f);
    viewport_->setLight(50.0f, 110.0f);
    mesh_ = new QComboBox(this);
    const std::pair<QString, MeshKind> meshes[] = {{tr("Sphere"), MeshKind::Sphere},
                                                   {tr("Plane"), MeshKind::Plane},
                                                   {tr("Rounded cube"), MeshKind::RoundedCube},
                                                   {tr("Cylinder"), MeshKind::Cylinder}};
    for (const auto& [name, kind] : meshes) mesh_->addItem(name, int(kind));
    connect(mesh_, &QComboBox::currentIndexChanged, this, [this](int index) {
        const auto kind = MeshKind(mesh_->itemData(index).toInt());
        viewport_->setMesh(kind);
        viewport_->setTiling(kind == MeshKind::Plane ? 1.0f : 2.0f);
    });
    caption_ = new QLabel(this);
    caption_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    // A long caption is cut, never widens the dock (small windows must still fit).
    caption_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    caption_->setMinimumWidth(0);

    auto* top = new QHBoxLayout;
    top->addWidget(new QLabel(tr("Mesh"), this));
    top->addWidget(mesh_);
    top->addWidget(caption_, 1);
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->addLayout(top);
    layout->addWidget(viewport_, 1);
    viewport_->installEventFilter(this);
    setData(nullptr, {});
}

void ViewportPanel::resizeEvent(QResizeEvent* event) {
    QWidget::resizeEvent(event);
    if (!cameraTouched_) viewport_->frameAll();
}

bool ViewportPanel::eventFilter(QObject* watched, QEvent* event) {
    if (watched == viewport_) {
        if (event->type() == QEvent::MouseButtonPress || event->type() == QEvent::Wheel)
            cameraTouched_ = true;
        else if (event->type() == QEvent::Resize && !cameraTouched_)
            QMetaObject::invokeMethod(viewport_, [this] { viewport_->frameAll(); },
                                      Qt::QueuedConnection);
    }
    return QWidget::eventFilter(watched, event);
}

ViewportPanel::~ViewportPanel() {
    cancel_.cancel();
    std::lock_guard lock(life_->mutex);
    life_->alive = false;
}

QString ViewportPanel::caption() const { return caption_->text(); }

void ViewportPanel::setData(const DataPtr& data, const QString& what, const QString& error) {
    ++generation_;
    cancel_.cancel();  // a BTF model still building is stale now
    cancel_ = CancelToken();
    building_ = false;
    if (auto image = dataAs<Image>(data)) {
        viewport_->setHeightfield(image);
        kind_ = QStringLiteral("heightfield");
        caption_->setText(
            tr("%1 — heightfield %2×%3").arg(what).arg(image->width()).arg(image->height()));
        emit shown();
        return;
    }
    if (auto btf = dataAs<Btf>(data)) {
        // The model (a PCA for measured data) can take seconds: build it off the UI thread.
        building_ = true;
        caption_->setText(tr("%1 — building the BTF shading model…").arg(what));
        const int generation = generation_;
        const CancelToken cancel = cancel_;
        std::thread([btf, cancel, generation, life = life_, self = this] {
            std::shared_ptr<const BtfShadingModel> model;
            QString problem;
            try {
                model = buildBtfShadingModel(*btf, {}, &cancel);
            } catch (const Cancelled&) {
                return;
            } catch (const std::exception& e) {
                problem = QString::fromUtf8(e.what());
            }
            std::lock_guard lock(life->mutex);
            if (!life->alive) return;
            QMetaObject::invokeMethod(
                self, [self, generation, model, problem] {
                    self->btfModelReady(generation, model, problem);
                },
                Qt::QueuedConnection);
        }).detach();
        return;
    }
    viewport_->setHeightfield(nullptr);
    kind_.clear();
    if (!error.isEmpty())
        caption_->setText(tr("%1 — error: %2").arg(what, error));
    else if (data)
        caption_->setText(tr("%1 — no 3D preview for this type").arg(what));
    else
        caption_->setText(what.isEmpty() ? tr("Select a node with a heightfield or BTF output")
                                         : what);
    emit shown();
}

void ViewportPanel::btfModelReady(int generation, std::shared_ptr<const BtfShadingModel> model,
                                  const QString& error) {
    if (generation != generation_) return;  // a newer value came meanwhile
    building_ = false;
    if (!model) {
        viewport_->setHeightfield(nullptr);
        kind_.clear();
        caption_->setText(tr("BTF shading failed: %1").arg(error));
    } else {
        viewport_->setBtfModel(std::move(model));
        kind_ = QStringLiteral("btf");
        caption_->setText(caption_->text().section(QStringLiteral(" — "), 0, 0) + tr(" — BTF"));
    }
    emit shown();
}

}  // namespace mg

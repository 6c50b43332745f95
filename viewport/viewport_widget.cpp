#include "viewport/viewport_widget.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QWheelEvent>
#include <algorithm>

#include "graph/error.h"
#include "viewport/offscreen.h"

namespace mg {

ViewportWidget::ViewportWidget(QWidget* parent) : QOpenGLWidget(parent) {
    setFormat(viewportSurfaceFormat());
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(160, 120);
    heightfieldMaterial_ = std::make_shared<HeightfieldMaterial>();
    renderer_.setMaterial(heightfieldMaterial_);
    renderer_.setOcio(OcioDisplay::fromEnvironment());
    if (!renderer_.ocio()->warning().empty()) qWarning("%s", renderer_.ocio()->warning().c_str());
    setMesh(MeshKind::Sphere);
}

ViewportWidget::~ViewportWidget() {
    releaseGl();
}

void ViewportWidget::releaseGl() {
    if (!renderer_.initialized() || !context()) return;
    makeCurrent();
    renderer_.releaseGl();
    doneCurrent();
}

void ViewportWidget::reportError(const QString& message) {
    qWarning("viewport: %s", qPrintable(message));
    emit errorOccurred(message);
}

bool ViewportWidget::setMesh(MeshKind kind, const QString& objPath) {
    try {
        renderer_.setMesh(
            std::make_shared<const SurfaceMesh>(makePreviewMesh(kind, objPath.toStdString())));
    } catch (const Error& e) {
        reportError(QString::fromStdString(e.what()));
        return false;
    }
    meshKind_ = kind;
    frameAll();
    return true;
}

void ViewportWidget::setHeightfield(ImagePtr heightfield) {
    heightfieldMaterial_->setHeightfield(std::move(heightfield));
    renderer_.setMaterial(heightfieldMaterial_);
    update();
}

void ViewportWidget::setHeightfieldLook(const HeightfieldLook& look) {
    heightfieldMaterial_->setLook(look);
    update();
}

HeightfieldLook ViewportWidget::heightfieldLook() const {
    return heightfieldMaterial_->look();
}

void ViewportWidget::setMaterial(std::shared_ptr<SurfaceMaterial> material) {
    renderer_.setMaterial(material ? std::move(material) : heightfieldMaterial_);
    update();
}

bool ViewportWidget::setBtf(const BtfPtr& btf, ImagePtr referenceHeight, float bumpStrength) {
    if (!btf) {
        setMaterial(nullptr);
        return true;
    }
    try {
        std::shared_ptr<BtfReference> reference;
        if (referenceHeight) {
            reference = std::make_shared<BtfReference>();
            reference->height = makeHeightfieldTexture(referenceHeight.get());
            reference->bumpStrength = bumpStrength;
        }
        setBtfModel(buildBtfShadingModel(*btf), std::move(reference));
    } catch (const Error& e) {
        reportError(QString::fromStdString(e.what()));
        return false;
    }
    return true;
}

void ViewportWidget::setBtfModel(std::shared_ptr<const BtfShadingModel> model,
                                 std::shared_ptr<const BtfReference> reference) {
    // A fresh material per model: the renderer frees the old one's textures next frame.
    btfMaterial_ = std::make_shared<BtfMaterial>();
    btfMaterial_->setModel(std::move(model));
    btfMaterial_->setReference(std::move(reference));
    renderer_.setMaterial(btfMaterial_);
    update();
}

void ViewportWidget::setComparison(ComparisonMode mode, float splitPosition) {
    scene().comparison = mode;
    scene().splitPosition = std::clamp(splitPosition, 0.0f, 1.0f);
    update();
}

void ViewportWidget::setLight(float thetaDegrees, float phiDegrees) {
    scene().light.thetaDegrees = std::clamp(thetaDegrees, 0.0f, 180.0f);
    scene().light.phiDegrees = std::fmod(phiDegrees + 360.0f, 360.0f);
    emit lightChanged(scene().light.thetaDegrees, scene().light.phiDegrees);
    update();
}

void ViewportWidget::setLightSettings(const LightSettings& light) {
    scene().light = light;
    emit lightChanged(light.thetaDegrees, light.phiDegrees);
    update();
}

void ViewportWidget::setTiling(float repeatsPerUv) {
    scene().tiling = std::max(1e-3f, repeatsPerUv);
    update();
}

QStringList ViewportWidget::ocioViews() const {
    const OcioDisplay& ocio = *renderer_.ocio();
    const std::string display =
        scene().ocioDisplay.empty() ? ocio.defaultDisplay() : scene().ocioDisplay;
    QStringList views;
    for (const std::string& v : ocio.views(display)) views << QString::fromStdString(v);
    return views;
}

bool ViewportWidget::setOcioView(const QString& view) {
    if (!ocioViews().contains(view)) {
        reportError("unknown OCIO view '" + view + "' (" + ocioViews().join(", ") + ")");
        return false;
    }
    scene().ocioView = view.toStdString();
    update();
    return true;
}

QString ViewportWidget::ocioView() const {
    if (!scene().ocioView.empty()) return QString::fromStdString(scene().ocioView);
    const OcioDisplay& ocio = *renderer_.ocio();
    return QString::fromStdString(ocio.defaultView(ocio.defaultDisplay()));
}

void ViewportWidget::setToneMap(ToneMap toneMap, float exposureStops) {
    scene().toneMap = toneMap;
    scene().exposure = exposureStops;
    update();
}

void ViewportWidget::setCamera(const OrbitCamera& camera) {
    scene().camera = camera;
    emit cameraChanged();
    update();
}

void ViewportWidget::orbit(float deltaYawDegrees, float deltaPitchDegrees) {
    scene().camera.orbit(deltaYawDegrees, deltaPitchDegrees);
    emit cameraChanged();
    update();
}

void ViewportWidget::pan(float dxPixels, float dyPixels) {
    scene().camera.pan(dxPixels, dyPixels, std::max(1, height()));
    emit cameraChanged();
    update();
}

void ViewportWidget::zoom(float wheelSteps) {
    scene().camera.zoom(wheelSteps);
    emit cameraChanged();
    update();
}

void ViewportWidget::frameAll() {
    if (!renderer_.mesh()) return;
    glm::vec3 centre;
    float radius = 0.0f;
    renderer_.mesh()->boundingSphere(centre, radius);
    const float aspect = height() > 0 ? float(width()) / float(height()) : 1.0f;
    scene().camera.frameSphere(centre, radius, aspect);
    emit cameraChanged();
    update();
}

QImage ViewportWidget::renderToImage(int width, int height) {
    try {
        if (renderer_.initialized() && context()) {
            makeCurrent();
            QImage image = renderer_.renderToImage(width, height);
            doneCurrent();
            return image;
        }
        OffscreenRenderer offscreen;
        offscreen.renderer().setMesh(renderer_.mesh());
        offscreen.renderer().setMaterial(renderer_.material());
        offscreen.renderer().setOcio(renderer_.ocio());
        offscreen.renderer().setScene(scene());
        QImage image = offscreen.render(width, height);
        return image;
    } catch (const Error& e) {
        reportError(QString::fromStdString(e.what()));
        return {};
    }
}

void ViewportWidget::initializeGL() {
    try {
        renderer_.initialize();
        connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, &ViewportWidget::releaseGl,
                Qt::DirectConnection);
    } catch (const Error& e) {
        glFailed_ = true;
        reportError(QString::fromStdString(e.what()));
    }
}

void ViewportWidget::paintGL() {
    if (glFailed_) return;
    try {
        const qreal ratio = devicePixelRatioF();
        renderer_.render(defaultFramebufferObject(), int(width() * ratio), int(height() * ratio));
    } catch (const Error& e) {
        glFailed_ = true;  // a shader that failed once fails every frame: report it once
        reportError(QString::fromStdString(e.what()));
    }
}

void ViewportWidget::mousePressEvent(QMouseEvent* event) {
    lastMouse_ = event->position().toPoint();
    const bool ctrl = event->modifiers() & Qt::ControlModifier;
    const bool shift = event->modifiers() & Qt::ShiftModifier;
    const bool alt = event->modifiers() & Qt::AltModifier;
    if (event->button() == Qt::LeftButton && alt && scene().comparison == ComparisonMode::Split)
        drag_ = Drag::Split;
    else if (event->button() == Qt::RightButton || (event->button() == Qt::LeftButton && ctrl))
        drag_ = Drag::Light;
    else if (event->button() == Qt::MiddleButton || (event->button() == Qt::LeftButton && shift))
        drag_ = Drag::Pan;
    else if (event->button() == Qt::LeftButton)
        drag_ = Drag::Orbit;
    event->accept();
}

void ViewportWidget::mouseMoveEvent(QMouseEvent* event) {
    const QPoint position = event->position().toPoint();
    const QPoint delta = position - lastMouse_;
    lastMouse_ = position;
    switch (drag_) {
        case Drag::Orbit:
            orbit(-0.4f * float(delta.x()), 0.4f * float(delta.y()));
            break;
        case Drag::Pan:
            pan(float(delta.x()), float(delta.y()));
            break;
        case Drag::Light:
            setLight(scene().light.thetaDegrees + 0.4f * float(delta.y()),
                     scene().light.phiDegrees + 0.5f * float(delta.x()));
            break;
        case Drag::Split:
            setComparison(ComparisonMode::Split,
                          float(position.x()) / float(std::max(1, QWidget::width())));
            break;
        case Drag::None:
            break;
    }
    event->accept();
}

void ViewportWidget::mouseReleaseEvent(QMouseEvent* event) {
    drag_ = Drag::None;
    event->accept();
}

void ViewportWidget::wheelEvent(QWheelEvent* event) {
    zoom(float(event->angleDelta().y()) / 120.0f);
    event->accept();
}

void ViewportWidget::keyPressEvent(QKeyEvent* event) {
    if (event->key() == Qt::Key_F) {
        frameAll();
        event->accept();
        return;
    }
    QOpenGLWidget::keyPressEvent(event);
}

}  // namespace mg

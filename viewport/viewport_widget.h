#pragma once
// mg::ViewportWidget — the 3D material preview for the editor. A QOpenGLWidget around
// mg::Renderer (renderer.h); it knows meshes, a heightfield or another SurfaceMaterial, the
// camera, the light and the OCIO view, and nothing about graphs.
//
// Mouse: left drag orbits, middle drag (or Shift+left) pans, wheel zooms, right drag (or
// Ctrl+left) moves the light (horizontal: azimuth, vertical: elevation). Keys: F frames all.
#include <QOpenGLWidget>
#include <QPoint>
#include <QStringList>
#include <memory>

#include "graph/image.h"
#include "viewport/btf_material.h"
#include "viewport/renderer.h"
#include "viewport/subdivision.h"

namespace mg {

class ViewportWidget : public QOpenGLWidget {
    Q_OBJECT
public:
    explicit ViewportWidget(QWidget* parent = nullptr);
    ~ViewportWidget() override;

    // Geometry. objPath is read for MeshKind::UserObj. Returns false (and emits
    // errorOccurred) when the mesh cannot be built; the previous mesh stays.
    bool setMesh(MeshKind kind, const QString& objPath = {});
    MeshKind meshKind() const { return meshKind_; }

    // What is shown on it: a heightfield preview (null clears to flat) with a look, or any
    // SurfaceMaterial (the BTF path plugs in here).
    void setHeightfield(ImagePtr heightfield);
    void setHeightfieldLook(const HeightfieldLook& look);
    HeightfieldLook heightfieldLook() const;
    void setMaterial(std::shared_ptr<SurfaceMaterial> material);
    // BTF shading (any graph/btf.h Btf: the model is built here, on the calling thread — a
    // PCA for large BTFs takes seconds, so callers with big data build it off the UI thread
    // and use the overload). `referenceHeight` feeds the comparison's "average BRDF + normal
    // mapping" side (null: no comparison). Returns false (and emits errorOccurred) on failure.
    bool setBtf(const BtfPtr& btf, ImagePtr referenceHeight = {}, float bumpStrength = 1.0f);
    void setBtfModel(std::shared_ptr<const BtfShadingModel> model,
                     std::shared_ptr<const BtfReference> reference = {});
    // Comparison layout (scene.h) and the split position (0..1 of the width; the divider can
    // also be dragged with Alt+left).
    void setComparison(ComparisonMode mode, float splitPosition = 0.5f);
    ComparisonMode comparison() const { return scene().comparison; }

    // Light direction in degrees (θ from +y, φ from +x towards +z) and the rest of the light.
    void setLight(float thetaDegrees, float phiDegrees);
    void setLightSettings(const LightSettings& light);
    const LightSettings& lightSettings() const { return scene().light; }

    void setTiling(float repeatsPerUv);
    float tiling() const { return scene().tiling; }

    // Display: OCIO view of the current display ("sRGB", "Raw"), tone map and exposure.
    QStringList ocioViews() const;
    bool setOcioView(const QString& view);  // false if the view is unknown
    QString ocioView() const;
    void setToneMap(ToneMap toneMap, float exposureStops);

    // Camera.
    OrbitCamera camera() const { return scene().camera; }
    void setCamera(const OrbitCamera& camera);
    void orbit(float deltaYawDegrees, float deltaPitchDegrees);
    void pan(float dxPixels, float dyPixels);
    void zoom(float wheelSteps);
    void frameAll();

    // The same picture at any size without touching the screen (uses this widget's context
    // once it exists, else a private offscreen context).
    QImage renderToImage(int width, int height);
    double lastFrameMilliseconds() const { return renderer_.lastFrameMilliseconds(); }

signals:
    void lightChanged(float thetaDegrees, float phiDegrees);
    void cameraChanged();
    void errorOccurred(const QString& message);

protected:
    void initializeGL() override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;

private:
    const ViewportScene& scene() const { return renderer_.scene(); }
    ViewportScene& scene() { return renderer_.scene(); }
    void releaseGl();
    void reportError(const QString& message);

    Renderer renderer_;
    std::shared_ptr<HeightfieldMaterial> heightfieldMaterial_;
    std::shared_ptr<BtfMaterial> btfMaterial_;
    MeshKind meshKind_ = MeshKind::Sphere;
    enum class Drag { None, Orbit, Pan, Light, Split } drag_ = Drag::None;
    QPoint lastMouse_;
    bool glFailed_ = false;
};

}  // namespace mg

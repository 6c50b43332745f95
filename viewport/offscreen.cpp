#include "viewport/offscreen.h"

#include <QGuiApplication>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFunctions>

#include "graph/error.h"
#include "viewport/btf_material.h"
#include "viewport/subdivision.h"

namespace mg {

QSurfaceFormat viewportSurfaceFormat() {
    QSurfaceFormat format;
    format.setRenderableType(QSurfaceFormat::OpenGL);
    format.setVersion(4, 1);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(24);
    format.setStencilBufferSize(8);
    return format;
}

OffscreenRenderer::OffscreenRenderer() {
    if (!QGuiApplication::instance()) throw Error("offscreen rendering needs a QGuiApplication");
    context_ = std::make_unique<QOpenGLContext>();
    context_->setFormat(viewportSurfaceFormat());
    if (!context_->create())
        throw Error(
            "offscreen rendering: could not create an OpenGL 4.1 core context "
            "(no display? run under xvfb-run)");
    surface_ = std::make_unique<QOffscreenSurface>();
    surface_->setFormat(context_->format());
    surface_->create();
    if (!surface_->isValid()) throw Error("offscreen rendering: no offscreen surface");
    makeCurrent();
    const auto* name = context_->functions()->glGetString(GL_RENDERER);
    rendererName_ = name ? reinterpret_cast<const char*>(name) : "unknown";
    renderer_.initialize();
}

OffscreenRenderer::~OffscreenRenderer() {
    if (context_ && surface_ && context_->makeCurrent(surface_.get())) {
        renderer_.releaseGl();
        context_->doneCurrent();
    }
}

void OffscreenRenderer::makeCurrent() {
    if (!context_->makeCurrent(surface_.get()))
        throw Error("offscreen rendering: could not make the context current");
}

QImage OffscreenRenderer::render(int width, int height) {
    makeCurrent();
    return renderer_.renderToImage(width, height);
}

Image OffscreenRenderer::renderLinear(int width, int height) {
    makeCurrent();
    return renderer_.renderLinear(width, height);
}

QImage OffscreenRenderer::display(const Image& linearRgb) {
    makeCurrent();
    return renderer_.displayToImage(linearRgb);
}

std::string OffscreenRenderer::glRendererName() const {
    return rendererName_;
}

QImage renderHeightfieldPreview(MeshKind mesh, ImagePtr height, const HeightfieldLook& look,
                                ViewportScene scene, int width, int height_,
                                const std::string& objPath, bool frame) {
    auto surface = std::make_shared<const SurfaceMesh>(makePreviewMesh(mesh, objPath));
    if (frame) {
        glm::vec3 centre;
        float radius = 0.0f;
        surface->boundingSphere(centre, radius);
        scene.camera.frameSphere(centre, radius, float(width) / float(std::max(1, height_)));
    }
    auto material = std::make_shared<HeightfieldMaterial>();
    material->setHeightfield(std::move(height));
    material->setLook(look);
    OffscreenRenderer offscreen;
    offscreen.renderer().setMesh(surface);
    offscreen.renderer().setMaterial(material);
    offscreen.renderer().setScene(scene);
    return offscreen.render(width, height_);
}

QImage renderBtfPreview(MeshKind mesh, std::shared_ptr<const BtfShadingModel> model,
                        std::shared_ptr<const BtfReference> reference, ViewportScene scene,
                        int width, int height, const std::string& objPath, bool frame) {
    auto surface = std::make_shared<const SurfaceMesh>(makePreviewMesh(mesh, objPath));
    if (frame) {
        glm::vec3 centre;
        float radius = 0.0f;
        surface->boundingSphere(centre, radius);
        const float aspect = scene.comparison == ComparisonMode::SideBySide
                                 ? float(width / 2) / float(std::max(1, height))
                                 : float(width) / float(std::max(1, height));
        scene.camera.frameSphere(centre, radius, aspect);
    }
    auto material = std::make_shared<BtfMaterial>();
    material->setModel(std::move(model));
    material->setReference(std::move(reference));
    OffscreenRenderer offscreen;
    offscreen.renderer().setMesh(surface);
    offscreen.renderer().setMaterial(material);
    offscreen.renderer().setScene(scene);
    return offscreen.render(width, height);
}

}  // namespace mg

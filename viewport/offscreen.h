#pragma once
// Rendering without a window: a QOffscreenSurface and its own OpenGL 4.1 core context around
// a Renderer, for the command line, the docs and the tests. Needs a QGuiApplication on a
// platform that can create GL contexts (xcb under xvfb-run here; Qt's "offscreen" platform
// cannot).
#include <QImage>
#include <QSurfaceFormat>
#include <memory>

#include "viewport/btf_shading.h"
#include "viewport/renderer.h"

class QOffscreenSurface;
class QOpenGLContext;

namespace mg {

// The format every viewport context asks for: OpenGL 4.1 core, 24-bit depth.
QSurfaceFormat viewportSurfaceFormat();

class OffscreenRenderer {
public:
    // Throws mg::Error when no OpenGL 4.1 core context can be created.
    OffscreenRenderer();
    ~OffscreenRenderer();
    OffscreenRenderer(const OffscreenRenderer&) = delete;
    OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

    // Setters of the Renderer need no context; render calls make it current themselves.
    Renderer& renderer() { return renderer_; }
    QImage render(int width, int height);
    Image renderLinear(int width, int height);  // Renderer::renderLinear
    QImage display(const Image& linearRgb);
    std::string glRendererName() const;  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"

private:
    void makeCurrent();
    std::unique_ptr<QOffscreenSurface> surface_;
    std::unique_ptr<QOpenGLContext> context_;
    Renderer renderer_;
    std::string rendererName_;
};

// One-shot heightfield preview: the mesh (OBJ at objPath for MeshKind::UserObj) with `height`
// shaded by `look` under `scene`; the camera is framed on the mesh when `frame` is set.
QImage renderHeightfieldPreview(MeshKind mesh, ImagePtr height, const HeightfieldLook& look,
                                ViewportScene scene, int width, int height_,
                                const std::string& objPath = {}, bool frame = true);

// One-shot BTF render (reference: null for no comparison); same framing rule.
QImage renderBtfPreview(MeshKind mesh, std::shared_ptr<const BtfShadingModel> model,
                        std::shared_ptr<const BtfReference> reference, ViewportScene scene,
                        int width, int height, const std::string& objPath = {}, bool frame = true);

}  // namespace mg

#pragma once
// The viewport's OpenGL renderer (4.1 core), kept apart from any widget: it draws into
// whatever framebuffer it is given, in whatever context is current. Two passes:
//   1. scene: the limit-surface mesh with the current SurfaceMaterial into a scene-linear
//      RGBA16F target (multisampled, resolved), cleared to the background colour;
//   2. display: exposure + tone map, then the OCIO display/view transform as GLSL generated
//      by OpenColorIO (LUTs as textures), into the destination framebuffer.
// Every GL call needs the context current; the owner calls releaseGl() before the context dies.
#include <QImage>
#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <vector>

#include "viewport/camera.h"
#include "viewport/material.h"
#include "viewport/mesh.h"
#include "viewport/ocio_display.h"
#include "viewport/scene.h"
#include "viewport/shading.h"

class QOpenGLContext;

namespace mg {

class Renderer {
public:
    Renderer();
    ~Renderer();  // does not touch GL: call releaseGl() first with the context current
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // With a context current. Throws mg::Error when it lacks OpenGL 4.1 core.
    void initialize();
    bool initialized() const { return initialized_; }
    void releaseGl();

    void setMesh(std::shared_ptr<const SurfaceMesh> mesh);
    void setMaterial(std::shared_ptr<SurfaceMaterial> material);
    void setScene(const ViewportScene& scene) { scene_ = scene; }
    void setOcio(std::shared_ptr<const OcioDisplay> ocio);
    const ViewportScene& scene() const { return scene_; }
    ViewportScene& scene() { return scene_; }
    const std::shared_ptr<const SurfaceMesh>& mesh() const { return mesh_; }
    const std::shared_ptr<SurfaceMaterial>& material() const { return material_; }
    const std::shared_ptr<const OcioDisplay>& ocio() const { return ocio_; }

    // Draws a frame into framebuffer `targetFbo` (0: the default one) of width × height pixels.
    // Throws mg::Error on a shader or OCIO failure.
    void render(unsigned targetFbo, int width, int height);
    // Renders into an internal RGBA8 framebuffer and reads it back (top row first).
    QImage renderToImage(int width, int height);
    // The scene-linear frame (the RGBA16F scene target after the MSAA resolve, before tone
    // mapping and OCIO) as channels r, g, b, row 0 at the top.
    Image renderLinear(int width, int height);
    // The display pass alone, applied to a scene-linear RGB image (channels r, g, b or the
    // first three): what the OCIO view and tone map make of known values. For tests.
    QImage displayToImage(const Image& linearRgb);

    // Wall-clock milliseconds of the last render() including a glFinish().
    double lastFrameMilliseconds() const { return lastFrameMs_; }

private:
    struct Gl;
    void uploadMesh();
    void ensureTargets(int width, int height);
    void runDisplayPass(unsigned sourceTexture, unsigned targetFbo, int width, int height);
    void ensureDisplayProgram();

    std::unique_ptr<Gl> gl_;
    bool initialized_ = false;
    ViewportScene scene_;
    std::shared_ptr<const SurfaceMesh> mesh_;
    bool meshDirty_ = true;
    std::shared_ptr<SurfaceMaterial> material_;
    std::vector<std::shared_ptr<SurfaceMaterial>> retiredMaterials_;  // GL freed next frame
    std::shared_ptr<const OcioDisplay> ocio_;
    double lastFrameMs_ = 0.0;
    int dividerColumn_ = -1;  // only set while render() runs the display pass
};

}  // namespace mg

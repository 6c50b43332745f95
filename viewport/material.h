#pragma once
// Surface materials of the 3D viewport: the part of the fragment shading that depends on what
// is being previewed. The renderer owns geometry, camera, light, tiling and the display
// pipeline; a material supplies one GLSL function and its GPU resources. Today: the
// heightfield preview. The BTF path (issue 9, item 1) is another SurfaceMaterial whose
// shadeMaterial() turns (uv, light and view in the tangent frame) into an ABRDF lookup.
//
// GLSL contract — the renderer's prelude declares, before the material's code:
//   struct SurfacePoint { vec3 position; vec3 tangent; vec3 bitangent; vec3 normal; vec2 uv; };
//       (world space, orthonormal frame, uv already multiplied by the tiling)
//   uniform vec3 uEye;            // camera position
//   uniform vec3 uLightDir;       // unit, towards the light
//   uniform vec3 uLightRadiance;  // light colour × intensity
//   uniform vec3 uSkyColor, uGroundColor; uniform float uAmbient;
//   vec3 hemisphereAmbient(vec3 n);  // uAmbient × mix(ground, sky, n.y)
// and the material defines
//   vec3 shadeMaterial(SurfacePoint p);  // scene-linear radiance towards uEye
#include <memory>
#include <string>

#include "graph/image.h"
#include "viewport/shading.h"

class QOpenGLShaderProgram;
class QOpenGLFunctions_4_1_Core;

namespace mg {

class SurfaceMaterial {
public:
    virtual ~SurfaceMaterial() = default;
    // Identifies the GLSL (the renderer caches one program per key).
    virtual std::string shaderKey() const = 0;
    virtual std::string fragmentGlsl() const = 0;
    // With the context current: uploads whatever changed since the last call.
    virtual void prepare(QOpenGLFunctions_4_1_Core& gl) = 0;
    // Sets the material's uniforms and binds its textures from `firstTextureUnit` on.
    virtual void bind(QOpenGLFunctions_4_1_Core& gl, QOpenGLShaderProgram& program,
                      int firstTextureUnit) = 0;
    // With the context current: frees the GPU resources (the material may be prepared again).
    virtual void releaseGl(QOpenGLFunctions_4_1_Core& gl) = 0;
};

// Heightfield preview (shading.h describes the model; the GLSL mirrors shadeHeightfield()).
class HeightfieldMaterial final : public SurfaceMaterial {
public:
    void setHeightfield(ImagePtr heightfield);  // null: flat
    void setLook(const HeightfieldLook& look) { look_ = look; }
    const HeightfieldLook& look() const { return look_; }
    const HeightfieldTexture& texture() const { return texture_; }

    std::string shaderKey() const override { return "heightfield"; }
    std::string fragmentGlsl() const override;
    void prepare(QOpenGLFunctions_4_1_Core& gl) override;
    void bind(QOpenGLFunctions_4_1_Core& gl, QOpenGLShaderProgram& program,
              int firstTextureUnit) override;
    void releaseGl(QOpenGLFunctions_4_1_Core& gl) override;

private:
    HeightfieldLook look_;
    HeightfieldTexture texture_ = makeHeightfieldTexture(nullptr);
    bool textureDirty_ = true;
    unsigned textureId_ = 0;
};

}  // namespace mg

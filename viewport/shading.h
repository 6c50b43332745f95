#pragma once
// The viewport's shading model, written once in C++ and once in GLSL (renderer.cpp's
// kHeightfieldMaterialGlsl / kSurfacePreludeGlsl): a CPU reference for tests and a fallback
// for headless rendering without GL. Keep the two in step.
//
// Heightfield preview: the height image becomes a texture of slopes (central differences in
// height units per texel, wrapped) that tilts the normal in the tangent frame — for heights
// measured in texels (the crack node's unit) a strength of 1 is the true relief. Optional
// parallax offsets the lookup by the height along the view ray. Lighting: Lambert + GGX
// (Smith–Schlick masking, Schlick Fresnel) under one directional light, plus a sky/ground
// hemisphere ambient term. Output is scene-linear Rec.709; tone mapping and the OCIO view
// follow in the display pass.
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <string>
#include <vector>

#include "graph/image.h"
#include "viewport/camera.h"

namespace mg {

struct LightSettings {
    float thetaDegrees = 40.0f;  // from world +y (the plane's normal)
    float phiDegrees = 135.0f;   // azimuth from +x towards +z (the plane's tangent frame)
    glm::vec3 color{1.0f};
    float intensity = 3.0f;  // irradiance at normal incidence
    glm::vec3 skyColor{0.55f, 0.62f, 0.75f};
    glm::vec3 groundColor{0.22f, 0.20f, 0.18f};
    float ambient = 0.35f;  // scale of the hemisphere term
};

// Unit vector towards the light: (sinθ cosφ, cosθ, sinθ sinφ).
glm::vec3 lightDirection(const LightSettings& light);

struct HeightfieldLook {
    glm::vec3 albedo{0.30f, 0.14f, 0.07f};  // linear; the default reads as tan leather
    float roughness = 0.45f;                // GGX alpha = roughness²
    float specular = 0.04f;                 // F0 of a dielectric
    float bumpStrength = 1.0f;              // slope scale (1: heights are in texels)
    float cavity = 0.5f;                    // darkening of the lowest parts, 0..1
    bool parallax = false;
};

enum class ToneMap { None, Reinhard, Filmic };
const char* toneMapName(ToneMap toneMap);
ToneMap toneMapFromName(const std::string& name);  // throws mg::Error
// Exposure scale 2^exposure then the curve; None leaves values as they are.
glm::vec3 applyToneMap(const glm::vec3& linear, ToneMap toneMap, float exposure);

// The GPU texture of a heightfield: RGBA per texel = (dh/dx, dh/dy, h, (h - min)/(max - min)).
struct HeightfieldTexture {
    int width = 0, height = 0;
    std::vector<float> rgba;  // row-major, row 0 = v near 0
};
// Reads the "height" channel (else channel 0). A null or empty image gives a flat 1×1 texture.
HeightfieldTexture makeHeightfieldTexture(const Image* heightfield);
// GL_LINEAR + GL_REPEAT semantics: texel centres at (i + 0.5) / width.
glm::vec4 sampleBilinearWrapped(const HeightfieldTexture& texture, glm::vec2 uv);

struct SurfacePoint {
    glm::vec3 position, tangent, bitangent, normal;  // orthonormal frame
    glm::vec2 uv;                                    // already tiled
};

// Scene-linear radiance leaving `point` towards `eye`.
glm::vec3 shadeHeightfield(const HeightfieldTexture& texture, const HeightfieldLook& look,
                           const LightSettings& light, const SurfacePoint& point,
                           const glm::vec3& eye);

// CPU reference of the GPU renderer for the built-in plane mesh: a ray per pixel centre,
// intersected with y = 0 inside [-1,1]², uv = ((x+1)/2, (z+1)/2) × tiling. Returns linear RGB
// ("r", "g", "b"), row 0 at the top; pixels that miss the plane get `background`.
Image renderPlaneHeightfieldCpu(int width, int height, const OrbitCamera& camera,
                                const HeightfieldTexture& texture, const HeightfieldLook& look,
                                const LightSettings& light, float tiling,
                                const glm::vec3& background);

}  // namespace mg

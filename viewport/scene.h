#pragma once
// What a viewport frame is made of apart from the heavy data (mesh, material): camera, light,
// tiling, comparison layout and display settings. Plain values, no GL: the GPU renderer and
// the CPU renderer (cpu_render.h) read the same struct.
#include <glm/vec3.hpp>
#include <string>

#include "viewport/camera.h"
#include "viewport/shading.h"

namespace mg {

// Comparison of a material with its reference (for a BTF: "average BRDF + normal mapping" of
// the same heightfield, the paper's Fig. 6). Split: one picture, the reference right of a
// vertical divider at `splitPosition` (0..1 of the width). SideBySide: two half-width views of
// the same camera, material left, reference right.
enum class ComparisonMode { Off, Split, SideBySide };
const char* comparisonModeName(ComparisonMode mode);             // "off", "split", "side_by_side"
ComparisonMode comparisonModeFromName(const std::string& name);  // throws mg::Error

struct ViewportScene {
    OrbitCamera camera;
    LightSettings light;
    float tiling = 1.0f;                        // texture repeats per uv unit
    glm::vec3 background{0.18f, 0.18f, 0.19f};  // scene-linear
    ToneMap toneMap = ToneMap::Filmic;
    float exposure = 0.0f;    // stops
    std::string ocioDisplay;  // empty: the config's default display
    std::string ocioView;     // empty: the display's default view
    int samples = 4;          // MSAA samples of the scene pass (1: none)
    ComparisonMode comparison = ComparisonMode::Off;
    float splitPosition = 0.5f;
};

// The pixel column where a split comparison switches to the reference: pixels with
// x + 0.5 >= splitColumn(...) (x from the left) show it.
inline float splitColumn(const ViewportScene& scene, int width) {
    return scene.splitPosition * float(width);
}

// Sets the camera's angles so that it looks at its target from direction (θ, φ) in degrees
// (θ from world +y, φ from +x towards +z: on the plane, the BTF's tangent-frame angles).
void setCameraDirection(OrbitCamera& camera, float thetaDegrees, float phiDegrees);

}  // namespace mg

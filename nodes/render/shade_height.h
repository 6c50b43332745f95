#pragma once
// Shaded preview of a heightfield: what the 2D views, the CLI and the docs show for any stage of
// the procedural graph. Normals from wrapped central differences (so the preview tiles), then
// Lambert + a GGX specular lobe under one directional light plus a constant ambient term.
#include <glm/vec3.hpp>

#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

struct HeightShading {
    float depth = 4.0f;            // height 1.0 spans this many texels
    float lightAzimuth = 135.0f;   // degrees, from +u towards +v
    float lightElevation = 35.0f;  // degrees above the surface
    glm::vec3 albedo{0.55f, 0.36f, 0.24f};
    float ambient = 0.15f;
    float specular = 0.04f;   // F0 of the GGX lobe (0 = matte)
    float roughness = 0.45f;  // GGX alpha = roughness²
};

// Surface normal at (x, y) of channel 0 of `height` scaled by `depth` texels, wrapping.
glm::vec3 heightNormal(const Image& height, int x, int y, float depth);

// RGB image ("R", "G", "B") of channel 0 of `height`, viewed from straight above.
Image shadeHeight(const Image& height, const HeightShading& shading,
                  const CancelToken* cancel = nullptr);

}  // namespace mg

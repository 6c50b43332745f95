#pragma once
// The viewport without a GPU: a CPU rasteriser that computes the image the OpenGL renderer
// draws (same camera matrices, pixel centres, perspective-correct attribute interpolation,
// LESS depth test, the same frame rebuild as the GLSL main(), the same shading functions and
// display pass). Used by `mesograph-cli render` (which links no GL) and as the reference the
// GPU tests compare against. Differences to the GPU: no multisampling (the GPU renders with
// `samples = 1` to match), no top-left fill rule (pixel centres exactly on a shared edge go to
// the first triangle), triangles with a vertex behind the camera are dropped (not clipped).
#include <functional>
#include <glm/vec3.hpp>
#include <memory>

#include "graph/cancel.h"
#include "graph/image.h"
#include "viewport/btf_shading.h"
#include "viewport/mesh.h"
#include "viewport/ocio_display.h"
#include "viewport/scene.h"

namespace mg {

// Scene-linear radiance of a surface point; `reference` is the comparison's other side.
using CpuShadeFn =
    std::function<glm::vec3(const SurfacePoint& point, const glm::vec3& eye, bool reference)>;

// Linear RGB (channels "r", "g", "b"), row 0 at the top; background where nothing is hit.
// Honours scene.comparison (split column / side-by-side halves) and scene.tiling.
Image renderMeshCpu(const SurfaceMesh& mesh, const ViewportScene& scene, int width, int height,
                    const CpuShadeFn& shade, const CancelToken* cancel = nullptr);

// The display pass: exposure, tone map, OCIO display/view, then the split divider line.
// Display-referred RGB in [0, 1] (channels "R", "G", "B"), ready for an 8-bit PNG.
Image displayCpu(const Image& linear, const ViewportScene& scene, const OcioDisplay& ocio);

// Shading functions for the two materials.
CpuShadeFn heightfieldShadeFn(std::shared_ptr<const HeightfieldTexture> texture,
                              const HeightfieldLook& look, const LightSettings& light);
CpuShadeFn btfShadeFn(std::shared_ptr<const BtfShadingModel> model,
                      std::shared_ptr<const BtfReference> reference, const LightSettings& light);

// The divider column of a split comparison (−1 when there is none): the column whose pixels
// the display pass paints kDividerValue.
int dividerColumn(const ViewportScene& scene, int width);
inline constexpr float kDividerValue = 0.85f;

}  // namespace mg

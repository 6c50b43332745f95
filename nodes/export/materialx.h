#pragma once
// MaterialX 1.38 export of baked maps (docs/export.md): the maps as image files beside a
// `.mtlx` document whose standard_surface reads them through image nodes in a nodegraph:
//   base_color          ← <name>_albedo.png     color3, 8-bit, colorspace "srgb_texture"
//   specular_roughness  ← <name>_roughness.png  float, 8-bit linear (data: no colorspace)
//   normal              ← <name>_normal.png     vector3 through a tangent-space normalmap node
//                                               (8-bit, (n + 1) / 2, OpenGL convention: +y up
//                                               the image, so green stores −n.y of our +v-down
//                                               frame)
//   displacement        ← <name>_height.png     float, 16-bit, heights mapped to [0, 1]; the
//                                               displacement shader's scale is the height range
//                                               in units of the texture width
// File references are relative to the document; the document's colorspace is lin_rec709.
#include <filesystem>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "graph/image.h"
#include "nodes/export/bake_maps.h"

namespace mg {

struct MaterialxExportOptions {
    std::string name = "material";  // element and file name stem ([A-Za-z0-9_], others → _)
    // When the maps lack albedo or roughness (heightfield exports): these constants instead.
    glm::vec3 baseColor{0.30f, 0.14f, 0.07f};
    float roughness = 0.45f;
};

struct MaterialxExport {
    std::filesystem::path document;            // DIR/<name>.mtlx
    std::vector<std::filesystem::path> files;  // every file written, the document last
};

// Writes the maps present in `maps` (empty images are skipped) and the document into `dir`
// (created if missing). Every file is written atomically. Throws mg::Error naming the file.
MaterialxExport writeMaterialx(const BakedMaps& maps, const std::filesystem::path& dir,
                               const MaterialxExportOptions& options = {});

// The document alone (for tests): file names are relative.
std::string materialxDocument(const std::string& name, const std::string& albedoFile,
                              const std::string& roughnessFile, const std::string& normalFile,
                              const std::string& heightFile, float heightScale,
                              const MaterialxExportOptions& options);

// "Leather 02" → "Leather_02" (MaterialX names: letters, digits, underscores, not a digit first).
std::string materialxName(const std::string& text);

}  // namespace mg

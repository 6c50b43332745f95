#pragma once
// The synthetic leather database of `mesograph-cli db demo`: leather-like materials acquired
// from procedural crack heightfields (polyline sites → Voronoi cracks, nodes/procedural) with
// different BRDFs, each with trait scores. Ground truth for the database builder and the blend.
#include <filesystem>
#include <string>
#include <vector>

#include "graph/cancel.h"
#include "nodes/btf/acquire.h"
#include "nodes/database/database_builder.h"

namespace mg {

// The traits of the demo database, in order; also the sliders of `database.blend`.
const std::vector<std::string>& leatherTraitNames();  // roughness, glossiness, grain_depth, colour

struct LeatherRecipe {
    std::string name;
    bool imitation = false;  // regular, straight grain (embossed imitation) vs natural
    int sites = 40;          // grain cells per tile
    float siteLength = 0.03f;
    float regularity = 0.3f;
    float crackWidth = 0.18f;
    float grainDepth = 1.0f;  // height scale of the crack heightfield
    glm::vec3 albedo{0.5f};
    BrdfParams brdf;
    uint64_t seed = 1;
    std::vector<float> traits;  // roughness, glossiness, grain_depth, colour in [0, 1]
};

// The demo's materials (at least 6): matte/glossy, light/dark, shallow/deep, real/imitation.
std::vector<LeatherRecipe> leatherRecipes();

// The heightfield (in texels, the grain depth applied) and albedo of a recipe at size × size.
Image leatherHeightfield(const LeatherRecipe& recipe, int size, Image* albedo = nullptr);

// Acquires every recipe at size × size with `sampling` ("bonn81", "small" or a JSON file).
std::vector<DatabaseMaterialSource> acquireLeatherMaterials(int size, const std::string& sampling,
                                                            const CancelToken* cancel = nullptr,
                                                            const ProgressFn& progress = {});

// The build options of the demo database (tuned for the demo's size; docs/database.md).
DatabaseBuildOptions leatherDemoBuildOptions();

// Hash of everything the demo database depends on (recipes, size, sampling, options, code
// version): the demo skips the build when the output records the same hash.
std::string leatherDemoInputsHash(int size, const std::string& sampling,
                                  const DatabaseBuildOptions& options);

}  // namespace mg

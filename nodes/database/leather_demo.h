#pragma once
// The synthetic leather database of `mesograph-cli db demo`: leather-like materials acquired
// from procedural crack heightfields (polyline sites → Voronoi cracks, nodes/procedural) with
// different BRDFs, each with trait scores. Ground truth for the database builder and the blend.
#include <filesystem>
#include <memory>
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
// `grainScale` multiplies every recipe's grain depth (1: the demo; docs/results.md uses 0.25
// to show how the compression error depends on the meso-structure depth).
std::vector<DatabaseMaterialSource> acquireLeatherMaterials(int size, const std::string& sampling,
                                                            const CancelToken* cancel = nullptr,
                                                            const ProgressFn& progress = {},
                                                            float grainScale = 1.0f);

// The build options of the demo database (tuned for the demo's size; docs/database.md).
DatabaseBuildOptions leatherDemoBuildOptions();

// Hash of everything the demo database depends on (recipes, size, sampling, options, code
// version): the demo skips the build when the output records the same hash.
std::string leatherDemoInputsHash(int size, const std::string& sampling,
                                  const DatabaseBuildOptions& options, float grainScale = 1.0f);

// Acquires the demo materials and builds the demo database (the inputs hash recorded), i.e.
// what `mesograph-cli db demo` writes. `sources` (if given) receives the acquired materials.
BtfDatabase buildLeatherDemoDatabase(int size, const std::string& sampling,
                                     const CancelToken* cancel = nullptr,
                                     const ProgressFn& progress = {},
                                     std::vector<DatabaseMaterialSource>* sources = nullptr,
                                     float grainScale = 1.0f);

// The database at `path` when the file exists (whatever it holds: a user's database is never
// overwritten); otherwise the demo database of (size, sampling) is built and written there
// (atomically, folders created). `built` (if given) says which happened.
std::shared_ptr<const BtfDatabase> openOrBuildLeatherDemo(const std::filesystem::path& path,
                                                          int size, const std::string& sampling,
                                                          const CancelToken* cancel = nullptr,
                                                          const ProgressFn& progress = {},
                                                          bool* built = nullptr);

}  // namespace mg

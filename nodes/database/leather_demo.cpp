#include "nodes/database/leather_demo.h"

#include <cstdio>

#include "graph/error.h"
#include "graph/hash.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/sites.h"

namespace mg {

namespace {
constexpr int kDemoVersion = 1;  // bump when the recipes or the acquisition change
}

const std::vector<std::string>& leatherTraitNames() {
    static const std::vector<std::string> names = {"roughness", "glossiness", "grain_depth",
                                                   "colour"};
    return names;
}

std::vector<LeatherRecipe> leatherRecipes() {
    auto make = [](std::string name, bool imitation, int sites, float depth, glm::vec3 albedo,
                   float roughness, float specular, uint64_t seed) {
        LeatherRecipe r;
        r.name = std::move(name);
        r.imitation = imitation;
        r.sites = sites;
        r.grainDepth = depth;
        r.albedo = albedo;
        r.brdf.model = BrdfModel::Ggx;
        r.brdf.roughness = roughness;
        r.brdf.specular = specular;
        r.seed = seed;
        if (imitation) {  // embossed imitation: regular, straight, even cells
            r.siteLength = 0.0f;
            r.regularity = 1.0f;
            r.crackWidth = 0.22f;
        } else {
            r.siteLength = 0.05f;
            r.regularity = 0.2f;
            r.crackWidth = 0.16f;
        }
        // Trait scores in [0, 1]: roughness is the BRDF's; glossiness the specular strength
        // of the lobe; grain depth relative to the deepest recipe; colour the albedo lightness.
        const float lightness = 0.2126f * albedo.x + 0.7152f * albedo.y + 0.0722f * albedo.z;
        r.traits = {roughness, std::min(1.0f, specular / 0.08f * (1.0f - roughness) / 0.75f),
                    std::min(1.0f, depth / 3.0f), std::min(1.0f, lightness / 0.7f)};
        return r;
    };
    return {
        make("grey-nappa", false, 48, 1.0f, {0.50f, 0.50f, 0.52f}, 0.65f, 0.03f, 11),
        make("black-glossy", false, 40, 1.2f, {0.05f, 0.05f, 0.06f}, 0.25f, 0.06f, 12),
        make("brown-deep-grain", false, 28, 3.0f, {0.35f, 0.20f, 0.10f}, 0.50f, 0.04f, 13),
        make("tan-shallow", false, 56, 0.5f, {0.62f, 0.45f, 0.28f}, 0.45f, 0.04f, 14),
        make("beige-imitation", true, 36, 1.5f, {0.70f, 0.60f, 0.45f}, 0.30f, 0.05f, 15),
        make("red-imitation", true, 44, 1.0f, {0.50f, 0.08f, 0.06f}, 0.35f, 0.05f, 16),
    };
}

Image leatherHeightfield(const LeatherRecipe& recipe, int size, Image* albedo) {
    PolylineSiteParams sp;
    sp.count = recipe.sites;
    sp.length = recipe.siteLength;
    sp.lengthVariation = recipe.imitation ? 0.0f : 0.5f;
    sp.regularity = recipe.regularity;
    sp.vertices = recipe.siteLength > 0 ? 4 : 1;
    const SiteSet sites = generatePolylineSites(sp, nullptr, recipe.seed);
    CrackParams cp;
    cp.resolution = size;
    cp.crackWidth = recipe.crackWidth;
    cp.depth = 2.0f;
    cp.depthVariation = recipe.imitation ? 0.0f : 0.6f;
    cp.bulge = 1.0f;
    CrackMaps maps = computeVoronoiCracks(sites, cp);
    Image height = Image::single(size, size);
    for (size_t i = 0; i < height.pixelCount(); ++i)
        height.channel(0)[i] = maps.height.channel(0)[i] * recipe.grainDepth;
    if (albedo) {
        // Cracks are darker (dye pools, less light reaches them) by their ambient occlusion.
        *albedo = Image(size, size, {"R", "G", "B"});
        for (size_t i = 0; i < height.pixelCount(); ++i) {
            const float f = 0.55f + 0.45f * maps.occlusion.channel(0)[i];
            for (int c = 0; c < 3; ++c) albedo->channel(c)[i] = recipe.albedo[c] * f;
        }
    }
    return height;
}

std::vector<DatabaseMaterialSource> acquireLeatherMaterials(int size, const std::string& sampling,
                                                            const CancelToken* cancel,
                                                            const ProgressFn& progress) {
    if (size < 16 || size > 1024) throw Error("leather demo: size must be in [16, 1024]");
    const AngularSampling dirs = samplingByName(sampling);
    const auto recipes = leatherRecipes();
    std::vector<DatabaseMaterialSource> out;
    for (size_t i = 0; i < recipes.size(); ++i) {
        const auto& r = recipes[i];
        Image albedo;
        Image height = leatherHeightfield(r, size, &albedo);
        AcquireParams ap;
        ap.brdf = r.brdf;
        ap.depth = 1.0f;  // the heightfield already holds texels
        ap.shadows = true;
        auto btf = std::make_shared<BtfData>(
            acquireBtf(height, &albedo, ap, dirs, dirs, cancel, [&](float f) {
                if (progress) progress((float(i) + f) / float(recipes.size()));
            }));
        DatabaseMaterialSource s;
        s.name = r.name;
        s.btf = btf;
        s.traits = r.traits;
        s.height = std::move(height);
        out.push_back(std::move(s));
    }
    return out;
}

DatabaseBuildOptions leatherDemoBuildOptions() {
    DatabaseBuildOptions o;
    o.eigenImages = 32;
    o.clusters = 8;
    o.components = 8;
    return o;
}

std::string leatherDemoInputsHash(int size, const std::string& sampling,
                                  const DatabaseBuildOptions& o) {
    Hasher h;
    h.add("leather-demo").add(kDemoVersion).add(size).add(sampling);
    h.add(o.eigenImages).add(o.clusters).add(o.components).add(o.blockTexels)
        .add(o.powerIterations).add(o.seed);
    for (const auto& r : leatherRecipes()) {
        h.add(r.name).add(r.imitation).add(r.sites).add(r.siteLength).add(r.regularity)
            .add(r.crackWidth).add(r.grainDepth).add(r.albedo.x).add(r.albedo.y).add(r.albedo.z)
            .add(int(r.brdf.model)).add(r.brdf.roughness).add(r.brdf.specular).add(r.seed);
        for (float t : r.traits) h.add(t);
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h.value()));
    return buf;
}

}  // namespace mg

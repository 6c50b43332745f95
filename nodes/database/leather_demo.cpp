#include "nodes/database/leather_demo.h"

#include <cstdio>
#include <system_error>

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
                                                            const ProgressFn& progress,
                                                            float grainScale) {
    if (size < 16 || size > 1024) throw Error("leather demo: size must be in [16, 1024]");
    if (!(grainScale > 0) || grainScale > 16)
        throw Error("leather demo: grain scale must be in (0, 16]");
    const AngularSampling dirs = samplingByName(sampling);
    const auto recipes = leatherRecipes();
    std::vector<DatabaseMaterialSource> out;
    for (size_t i = 0; i < recipes.size(); ++i) {
        LeatherRecipe r = recipes[i];
        r.grainDepth *= grainScale;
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
    // At 64² and Bonn 81 the cluster tables dominate the size: K = 4, C = 8 is 520:1 (K = 8:
    // 295:1) at the same error as K = 2, C = 16 (docs/results.md, "Database compression").
    DatabaseBuildOptions o;
    o.eigenImages = 32;
    o.clusters = 4;
    o.components = 8;
    o.refineIterations = 1;
    return o;
}

std::string leatherDemoInputsHash(int size, const std::string& sampling,
                                  const DatabaseBuildOptions& o, float grainScale) {
    Hasher h;
    h.add("leather-demo").add(kDemoVersion).add(size).add(sampling).add(grainScale);
    h.add(o.eigenImages).add(o.clusters).add(o.components).add(o.blockTexels)
        .add(o.powerIterations).add(o.refineIterations).add(o.seed);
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

BtfDatabase buildLeatherDemoDatabase(int size, const std::string& sampling,
                                     const CancelToken* cancel, const ProgressFn& progress,
                                     std::vector<DatabaseMaterialSource>* sourcesOut,
                                     float grainScale) {
    const DatabaseBuildOptions options = leatherDemoBuildOptions();
    // Acquisition is about a third of the work, the build the rest.
    auto sources = acquireLeatherMaterials(
        size, sampling, cancel, [&](float f) { if (progress) progress(0.3f * f); }, grainScale);
    BtfDatabase db = buildBtfDatabase(sources, leatherTraitNames(), options, cancel,
                                      [&](float f) {
                                          if (progress) progress(0.3f + 0.7f * f);
                                      });
    BtfDatabase::Tables t = db.copyTables();
    t.build.inputsHash = leatherDemoInputsHash(size, sampling, options, grainScale);
    if (sourcesOut) *sourcesOut = std::move(sources);
    return BtfDatabase(std::move(t));
}

std::shared_ptr<const BtfDatabase> openOrBuildLeatherDemo(const std::filesystem::path& path,
                                                          int size, const std::string& sampling,
                                                          const CancelToken* cancel,
                                                          const ProgressFn& progress,
                                                          bool* built) {
    if (built) *built = false;
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) return BtfDatabase::open(path);
    auto db = std::make_shared<const BtfDatabase>(
        buildLeatherDemoDatabase(size, sampling, cancel, progress));
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    db->write(path);
    if (built) *built = true;
    return db;
}

}  // namespace mg

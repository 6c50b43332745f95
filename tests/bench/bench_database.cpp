// BTF database benchmarks (issue 6): ABRDF reconstruction from the compressed tables and the
// trait blend of 3 active materials over a 256² target once the syntheses are cached.
#include <benchmark/benchmark.h>

#include <glm/geometric.hpp>

#include "nodes/btf/btf_data.h"
#include "nodes/database/btf_database.h"
#include "nodes/database/database_blend.h"
#include "nodes/database/database_builder.h"
#include "nodes/database/leather_demo.h"
#include "nodes/render/render_btf.h"

namespace {

// 3 leather materials, 32² texels, Bonn 81 × 81 directions, 8 clusters × 8 components.
std::shared_ptr<const mg::BtfDatabase> benchDatabase() {
    static std::shared_ptr<const mg::BtfDatabase> db = [] {
        auto sources = mg::acquireLeatherMaterials(32, "bonn81");
        sources.resize(3);
        mg::DatabaseBuildOptions o;
        o.eigenImages = 16;
        o.clusters = 8;
        o.components = 8;
        return std::make_shared<const mg::BtfDatabase>(
            mg::buildBtfDatabase(sources, mg::leatherTraitNames(), o));
    }();
    return db;
}

// Whole ABRDFs (81 × 81 × RGB) of texels spread over the material.
void db_reconstruct_abrdf(benchmark::State& state) {
    auto db = benchDatabase();
    std::vector<float> abrdf(size_t(db->abrdfSize()));
    int t = 0;
    for (auto _ : state) {
        db->reconstructAbrdf(1, (t * 7) % 32, (t * 13) % 32, abrdf.data());
        benchmark::DoNotOptimize(abrdf.data());
        ++t;
    }
    state.SetItemsProcessed(state.iterations() * db->abrdfSize());  // values
}
BENCHMARK(db_reconstruct_abrdf)->UseRealTime()->Unit(benchmark::kMicrosecond);

// A 256² leather target, the syntheses cached by a first blend, then per iteration: the
// weights for a new slider value, the blended view of the 3 active materials and `image`, an
// image of it (what the editor and the render.btf node show after a slider change).
template <typename ImageOf>
void runBlend(benchmark::State& state, ImageOf image) {
    auto db = benchDatabase();
    mg::LeatherRecipe r = mg::leatherRecipes()[0];
    r.seed = 77;
    r.sites = 400;
    const mg::Image target = mg::leatherHeightfield(r, 256);
    mg::DatabaseSynthesisParams sp;
    std::vector<float> sliders = {0.5f, 0.5f, 0.5f, 0.5f};
    mg::blendDatabase(db, target, sliders, 1.0f, 0.0f, sp);  // warm the synthesis cache
    int i = 0;
    for (auto _ : state) {
        sliders[0] = 0.4f + 0.001f * float(i++ % 100);
        auto btf = mg::blendDatabase(db, target, sliders, 1.0f, 0.0f, sp);
        if (btf->layers().size() != 3) state.SkipWithError("expected 3 active materials");
        const mg::Image shown = image(*btf);
        benchmark::DoNotOptimize(shown.pixels().data());
    }
    state.SetItemsProcessed(state.iterations() * 256 * 256);  // target texels
}

// renderBtf locates the interpolation weights of the light/view pair once per image.
void db_blend_256_3(benchmark::State& state) {
    runBlend(state, [](const mg::Btf& btf) {
        mg::BtfRenderDirections dirs;
        dirs.lightTheta = 21.6f;  // the direction (0.3, 0.2, 0.93) of the slice variant
        dirs.lightPhi = 33.7f;
        return mg::renderBtf(btf, dirs);
    });
}
BENCHMARK(db_blend_256_3)->UseRealTime()->Unit(benchmark::kMillisecond);

// The same with the generic btfSlice (per-texel interpolation lookup), as first measured.
void db_blend_256_3_slice(benchmark::State& state) {
    runBlend(state, [](const mg::Btf& btf) {
        return mg::btfSlice(btf, glm::normalize(glm::vec3(0.3f, 0.2f, 0.93f)), {0.0f, 0.0f, 1.0f});
    });
}
BENCHMARK(db_blend_256_3_slice)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

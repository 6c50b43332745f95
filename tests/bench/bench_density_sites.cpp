// Benchmarks of the procedural density field and polyline-site distribution (issue 3).
#include <benchmark/benchmark.h>

#include "nodes/procedural/density.h"
#include "nodes/procedural/perlin.h"
#include "nodes/procedural/sites.h"

namespace {

void density_perlin_1024(benchmark::State& state) {
    mg::FractalParams params;
    params.octaves = 5;
    params.turbulence = true;
    for (auto _ : state) {
        mg::Image img = mg::fractalNoiseImage(1024, 1024, 4, params, 1234);
        benchmark::DoNotOptimize(img.pixels().data());
    }
    state.SetItemsProcessed(state.iterations() * 1024 * 1024);
}
BENCHMARK(density_perlin_1024)->UseRealTime()->Unit(benchmark::kMillisecond);

// 2000 polyline sites of 6 vertices following a 512² Perlin density (the crack benchmark's
// input). Items = sites.
void sites_polyline_2000(benchmark::State& state) {
    const mg::Image density = mg::perlinDensity(512, 512, mg::PerlinDensityParams{}, 7);
    mg::PolylineSiteParams params;
    params.count = 2000;
    params.vertices = 6;
    for (auto _ : state) {
        mg::SiteSet sites = mg::generatePolylineSites(params, &density, 99);
        benchmark::DoNotOptimize(sites.sites().data());
    }
    state.SetItemsProcessed(state.iterations() * params.count);
}
BENCHMARK(sites_polyline_2000)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

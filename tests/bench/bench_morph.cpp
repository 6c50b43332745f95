// Benchmarks of the morph family: rectangular assignment, the morph plan of two leathers and
// fitting sites to a crack heightfield.
#include <benchmark/benchmark.h>

#include <random>

#include "nodes/morph/assignment.h"
#include "nodes/morph/fit_crack.h"
#include "nodes/morph/morph_crack.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/sites.h"

namespace {

// 500×500 dense uniform random costs (as SciPy's benchmark of linear_sum_assignment).
void assign_500(benchmark::State& state) {
    const int n = 500;
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<double> cost(size_t(n) * n);
    for (double& c : cost) c = uni(rng);
    for (auto _ : state) benchmark::DoNotOptimize(mg::solveAssignment(cost, n, n).cost);
    state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(assign_500)->Unit(benchmark::kMillisecond)->UseRealTime();

mg::SiteSet leather(int count, float length, float orientation, uint64_t seed, int vertices) {
    mg::PolylineSiteParams p;
    p.count = count;
    p.length = length;
    p.orientationDeg = orientation;
    p.vertices = vertices;
    return mg::generatePolylineSites(p, nullptr, seed);
}

// Plan (cost matrix of SG distances + assignment) and one frame, 700 → 900 sites.
void morph_plan_700x900(benchmark::State& state) {
    const mg::SiteSet a = leather(700, 0.025f, 0.0f, 1, 5);
    const mg::SiteSet b = leather(900, 0.03f, 40.0f, 2, 4);
    for (auto _ : state) {
        const mg::MorphPlan plan = mg::planMorph(a, b, {});
        benchmark::DoNotOptimize(mg::morphSites(a, b, plan, 0.5).size());
    }
    state.SetItemsProcessed(state.iterations() * 700 * 900);
}
BENCHMARK(morph_plan_700x900)->Unit(benchmark::kMillisecond)->UseRealTime();

void fit_crack_512(benchmark::State& state) {
    mg::CrackParams cp;
    cp.resolution = 512;
    const mg::CrackMaps maps = mg::computeVoronoiCracks(leather(400, 0.025f, 0.0f, 3, 4), cp);
    for (auto _ : state) benchmark::DoNotOptimize(mg::fitCrackSites(maps.height, {}).sites.size());
    state.SetItemsProcessed(state.iterations() * 512 * 512);
}
BENCHMARK(fit_crack_512)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

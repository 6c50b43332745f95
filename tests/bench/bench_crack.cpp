// Voronoi crack benchmarks (issue 3): crack.voronoi at 1024² with 2000 polyline sites of
// 6 vertices, all five outputs (height, cell id, crack distance, mask, occlusion);
// crack_voronoi_1024_fading: 200 of the sites at depth 0.5 (weighted cells, weak cracks).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "graph/parallel.h"
#include "nodes/procedural/crack_voronoi.h"

namespace {

// 2000 sites on a jittered 50×40 grid, each a gently bending 6-vertex polyline about half
// a cell long (the look of the sites.polyline node's defaults).
mg::SiteSet benchSites(int vertices) {
    std::mt19937 rng(2007);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    const int gx = 50, gy = 40;
    std::vector<mg::Site> sites;
    for (int j = 0; j < gy; ++j)
        for (int i = 0; i < gx; ++i) {
            mg::Site s;
            s.id = int(sites.size());
            glm::vec2 p((float(i) + uni(rng)) / gx, (float(j) + uni(rng)) / gy);
            float angle = 6.2831853f * uni(rng);
            const float step = 0.5f / 45.0f / float(std::max(1, vertices - 1));
            s.vertices.push_back(p);
            for (int k = 1; k < vertices; ++k) {
                angle += 0.8f * (uni(rng) - 0.5f);
                p += step * glm::vec2(std::cos(angle), std::sin(angle));
                s.vertices.push_back(p);
            }
            sites.push_back(s);
        }
    return mg::SiteSet(std::move(sites));
}

// weakEvery > 0: every weakEvery-th site at depth 0.5, as while morph.crack fades sites in.
void runCracks(benchmark::State& state, int vertices, bool pointSites, int weakEvery = 0) {
    mg::SiteSet sites = benchSites(vertices);
    for (size_t i = 0; weakEvery > 0 && i < sites.size(); i += size_t(weakEvery))
        sites.sites()[i].depth = 0.5f;
    mg::CrackParams p;
    p.resolution = 1024;
    p.pointSites = pointSites;
    for (auto _ : state) {
        mg::CrackMaps maps = mg::computeVoronoiCracks(sites, p);
        benchmark::DoNotOptimize(maps.height.pixels().data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t(p.resolution) * p.resolution);
    state.counters["threads"] = mg::threadCount();
}

void crack_voronoi_1024(benchmark::State& state) { runCracks(state, 6, false); }
void crack_voronoi_1024_points(benchmark::State& state) { runCracks(state, 6, true); }
void crack_voronoi_1024_fading(benchmark::State& state) { runCracks(state, 6, false, 10); }
void crack_voronoi_1024_1thread(benchmark::State& state) {
    const int before = mg::threadCount();
    mg::setThreadCount(1);
    runCracks(state, 6, false);
    mg::setThreadCount(before);
}

}  // namespace

BENCHMARK(crack_voronoi_1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(crack_voronoi_1024_points)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(crack_voronoi_1024_1thread)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(crack_voronoi_1024_fading)->Unit(benchmark::kMillisecond)->UseRealTime();

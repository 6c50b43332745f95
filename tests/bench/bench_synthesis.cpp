// Constraint-synthesis benchmarks (issue 5). Source: a 256² polyline-crack heightfield with
// 29-channel features; targets: another crack pattern at 256², 512², 1024². Synthesis timings
// are after the source precomputation and the target projection (both reported separately);
// items/s = output texels per second of the whole multi-resolution synthesis.
#include <benchmark/benchmark.h>

#include <map>

#include "nodes/features/mesostructure.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/sites.h"
#include "nodes/synthesis/synthesis_pipeline.h"

namespace {

using namespace mg;

Image crackHeight(int resolution, int count, float length, float orientation, float spread,
                  uint64_t seed) {
    PolylineSiteParams sp;
    sp.count = count;
    sp.length = length;
    sp.orientationDeg = orientation;
    sp.orientationSpreadDeg = spread;
    CrackParams cp;
    cp.resolution = resolution;
    return computeVoronoiCracks(generatePolylineSites(sp, nullptr, seed), cp).height;
}

const Image& sourceFeatures() {
    static const Image f =
        computeMesostructureFeatures(crackHeight(256, 150, 0.04f, 0, 90, 1), {16, 1.0f});
    return f;
}

const Image& targetFeatures(int size) {
    static std::map<int, Image> cache;
    auto it = cache.find(size);
    if (it == cache.end()) {
        // The same density of cracks per texel at every size.
        const int count = 260 * (size / 256) * (size / 256);
        it = cache.emplace(size, computeMesostructureFeatures(
                                     crackHeight(size, count, 0.06f * 256 / size, 30, 25, 7),
                                     {16, 1.0f}))
                 .first;
    }
    return it->second;
}

ConstraintSynthesisOptions interactiveOptions() {
    ConstraintSynthesisOptions o;  // compact neighbourhoods, k = 4, 2 passes (the defaults)
    return o;
}

ConstraintSynthesisOptions paperOptions() {
    ConstraintSynthesisOptions o;
    o.precompute.neighbourhood = SynthesisNeighbourhood::Window5;
    o.precompute.k = 8;
    o.synthesis.correctionPasses = 1;
    return o;
}

const SynthesisSource& source(bool paper) {
    static std::map<bool, SynthesisSource> cache;
    auto it = cache.find(paper);
    if (it == cache.end())
        it = cache.emplace(paper, buildSynthesisSource(sourceFeatures(), paper ? paperOptions()
                                                                               : interactiveOptions()))
                 .first;
    return it->second;
}

void runSynthesis(benchmark::State& state, bool paper, int size) {
    const SynthesisSource& s = source(paper);
    const Image target = projectNeighbourhoods(s.appearance, targetFeatures(size));
    const SynthesisParams params = (paper ? paperOptions() : interactiveOptions()).synthesis;
    for (auto _ : state) {
        SynthesisResult r = synthesize(s.precompute, target, params);
        benchmark::DoNotOptimize(r.coords.uPlane().data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t(size) * size);
    state.counters["precompute_MB"] = double(s.precompute.memoryBytes()) / 1e6;
}

void synth_256(benchmark::State& state) { runSynthesis(state, false, 256); }
void synth_256_paper(benchmark::State& state) { runSynthesis(state, true, 256); }
void synth_512(benchmark::State& state) { runSynthesis(state, false, 512); }
void synth_1024(benchmark::State& state) { runSynthesis(state, false, 1024); }

// Appearance-space PCA of the 29-channel source, its projection, and the synthesis
// precomputation (runtime PCAs, k-coherence sets) — what the disk cache saves.
void synth_precompute_256(benchmark::State& state) {
    const Image& f = sourceFeatures();
    for (auto _ : state) {
        SynthesisSource s = buildSynthesisSource(f, interactiveOptions());
        benchmark::DoNotOptimize(s.precompute.levels.data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t(f.pixelCount()));
}

// Per-synthesis target cost outside the synthesis proper: projecting 29-channel 5×5
// neighbourhoods of a 256² target into the appearance space.
void synth_target_projection_256(benchmark::State& state) {
    const SynthesisSource& s = source(false);
    const Image& f = targetFeatures(256);
    for (auto _ : state) {
        Image t = projectNeighbourhoods(s.appearance, f);
        benchmark::DoNotOptimize(t.pixels().data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t(f.pixelCount()));
}

}  // namespace

BENCHMARK(synth_256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(synth_256_paper)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(synth_512)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(synth_1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(synth_precompute_256)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(synth_target_projection_256)->Unit(benchmark::kMillisecond)->UseRealTime();

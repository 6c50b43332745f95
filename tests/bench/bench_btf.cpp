// BTF benchmarks: synthetic acquisition (issue 4), meso-structure reconstruction, feature
// extraction. Multi-threaded benchmarks measure process CPU time (all threads) next to wall
// time: the build machine is shared, so CPU time is the steadier number.
#include <benchmark/benchmark.h>

#include <cmath>
#include <glm/geometric.hpp>

#include "nodes/btf/acquire.h"
#include "nodes/btf/reconstruct.h"
#include "nodes/features/mesostructure.h"

namespace {

// A leather-like test heightfield: crossing sinusoidal ridges plus a crack network, in [0, 1].
mg::Image benchHeightfield(int n) {
    mg::Image h = mg::Image::single(n, n);
    const float k = 2.0f * 3.14159265f / float(n);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float v = 0.5f + 0.25f * std::sin(3 * k * x + 1.3f * std::sin(2 * k * y)) *
                                 std::cos(5 * k * y + 0.7f * std::sin(3 * k * x));
            float crack = std::abs(std::sin(4 * k * (x + 0.5f * y)));
            if (crack < 0.08f) v -= 0.4f * (1 - crack / 0.08f);
            h.at(x, y) = v;
        }
    return h;
}

// 128² at 81 × 81 directions (Bonn sampling), GGX, depth 8 texels, shadows on.
void btf_acquire_128(benchmark::State& state) {
    mg::Image h = benchHeightfield(128);
    mg::AcquireParams p;
    p.depth = 8.0f;
    for (auto _ : state) {
        mg::BtfData btf = mg::acquireBtf(h, nullptr, p, mg::bonn81Sampling(), mg::bonn81Sampling());
        benchmark::DoNotOptimize(btf.values().data());
    }
    state.SetItemsProcessed(state.iterations() * 128 * 128 * 81 * 81);  // (texel, light, view)
}
BENCHMARK(btf_acquire_128)->UseRealTime()->Unit(benchmark::kSecond)->Iterations(1);

void features(benchmark::State& state, int azimuths) {
    mg::Image h = benchHeightfield(512);
    mg::MesostructureParams p;
    p.azimuths = azimuths;
    p.scale = 16.0f;
    for (auto _ : state) {
        mg::Image f = mg::computeMesostructureFeatures(h, p);
        benchmark::DoNotOptimize(f.pixels().data());
    }
    state.SetItemsProcessed(state.iterations() * 512 * 512);
}
void features_512_az32(benchmark::State& s) { features(s, 32); }
void features_512_az64(benchmark::State& s) { features(s, 64); }
BENCHMARK(features_512_az32)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK(features_512_az64)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

// Photometric stereo + Frankot–Chellappa of a 256² BTF with 81 lights at the frontal view
// (the acquisition, outside the timed loop, renders only that view).
void btf_reconstruct_256_bonn81(benchmark::State& state) {
    mg::Image h = benchHeightfield(256);
    mg::AcquireParams p;
    p.depth = 8.0f;
    mg::BtfData btf = mg::acquireBtf(h, nullptr, p, mg::bonn81Sampling(),
                                     mg::AngularSampling{{glm::vec3(0, 0, 1)}});
    for (auto _ : state) {
        mg::MesostructureReconstruction r = mg::reconstructMesostructure(btf, {});
        benchmark::DoNotOptimize(r.height.pixels().data());
    }
    state.SetItemsProcessed(state.iterations() * 256 * 256);  // texels
}
BENCHMARK(btf_reconstruct_256_bonn81)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

}  // namespace

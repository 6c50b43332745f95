// Measured-BTF import benchmarks: UBO2014 (DFMF) ABRDF reconstruction from the factors.
#include <benchmark/benchmark.h>

#include <cmath>

#include "nodes/btf/angular_sampling.h"
#include "nodes/btf/import_ubo2014.h"

namespace {

// 151 directions in θ rings up to 78.75° (UBO2014 also samples 151; its exact set does not
// matter for the cost, which is rows × components).
mg::AngularSampling rings151() {
    const int counts[] = {1, 8, 16, 20, 24, 28, 30, 24};
    mg::AngularSampling s;
    for (int r = 0; r < 8; ++r)
        for (int i = 0; i < counts[r]; ++i)
            s.directions.push_back(mg::directionFromDegrees(11.25 * r, 360.0 * i / counts[r]));
    return s;
}

// 151 × 151 directions, C = 32 components per channel, log-luminance YUV (model 11) as in the
// UBO2014 files, 64 × 8 texels.
const mg::Ubo2014Btf& benchModel() {
    static const mg::Ubo2014Btf btf = [] {
        mg::DfmfModel m;
        m.width = 64;
        m.height = 8;
        m.lights = m.views = rings151();
        m.colorModel = 11;
        m.lightCosinePower = 1;
        const size_t rows = 151 * 151, texels = 64 * 8, C = 32;
        for (int c = 0; c < 3; ++c) {
            auto& ch = m.channels[c];
            ch.components = int(C);
            ch.uByComponent.resize(rows * C);
            ch.sxv.resize(texels * C);
            for (size_t i = 0; i < ch.uByComponent.size(); ++i)
                ch.uByComponent[i] = 0.01f * float((i * 7 + c) % 13) - 0.06f;
            for (size_t i = 0; i < ch.sxv.size(); ++i)
                ch.sxv[i] = 0.02f * float((i * 5 + c) % 11) - 0.1f;
        }
        return mg::Ubo2014Btf(std::move(m));
    }();
    return btf;
}

// Batched path: one row of 64 texels per call (what slices, conversion and synthesis use).
void ubo2014_abrdf_reconstruct(benchmark::State& state) {
    const auto& btf = benchModel();
    std::vector<float> out(btf.abrdfFloatCount() * 64);
    int y = 0;
    for (auto _ : state) {
        btf.abrdfRow(y, 0, 64, out.data());
        benchmark::DoNotOptimize(out.data());
        y = (y + 1) % 8;
    }
    state.SetItemsProcessed(state.iterations() * 64);  // ABRDFs (151 × 151 RGB values each)
}
BENCHMARK(ubo2014_abrdf_reconstruct)->UseRealTime()->Unit(benchmark::kMillisecond);

// One texel at a time (the per-texel API).
void ubo2014_abrdf(benchmark::State& state) {
    const auto& btf = benchModel();
    std::vector<float> out(btf.abrdfFloatCount());
    int t = 0;
    for (auto _ : state) {
        btf.abrdf(t % 64, t / 64 % 8, out.data());
        benchmark::DoNotOptimize(out.data());
        ++t;
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(ubo2014_abrdf)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

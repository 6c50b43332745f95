// Heightfield-edit benchmarks (issue 2): Gaussian blur of a 1024² single-channel heightfield.
#include <benchmark/benchmark.h>

#include <cmath>

#include "nodes/edit/blur.h"

namespace {

mg::Image benchHeightfield(int size) {
    mg::Image img = mg::Image::single(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            img.at(x, y) = 0.5f + 0.25f * std::sin(0.05f * float(x)) * std::cos(0.07f * float(y)) +
                           0.1f * float((x * 7919 + y * 104729) % 97) / 97.0f;
    return img;
}

void runBlur(benchmark::State& state, float sigma) {
    const mg::Image img = benchHeightfield(1024);
    for (auto _ : state) {
        mg::Image out = mg::gaussianBlur(img, sigma);
        benchmark::DoNotOptimize(out.pixels().data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t(img.pixelCount()));
    state.counters["sigma"] = sigma;
}

void blur_1024(benchmark::State& state) { runBlur(state, 4.0f); }
void blur_1024_r16(benchmark::State& state) { runBlur(state, 16.0f); }

}  // namespace

BENCHMARK(blur_1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(blur_1024_r16)->Unit(benchmark::kMillisecond)->UseRealTime();

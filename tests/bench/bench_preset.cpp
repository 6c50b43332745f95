// The interactive loop a user feels: a slider drag in a preset re-evaluates everything
// downstream of the edited node, the rest comes from the cache.
#include <benchmark/benchmark.h>

#include "graph/evaluator.h"
#include "graph/graph_file.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

// presets/leather-synthesis.mgraph, dragging the target's crack width: target crack, blur,
// normalize, features, appearance projection, constraint synthesis and the key-light render of
// the synthesized BTF run again; the source (acquired BTF, its features and the synthesis
// precomputation) stays cached. One evaluation per iteration, each with a width not seen
// before; graph and cache are kept across the benchmark's runs, so the source side is computed
// once per process.
void synth_preset_drag_256(benchmark::State& state) {
    static Graph g = loadGraph(MG_PRESETS_DIR "/leather-synthesis.mgraph", builtinRegistry());
    static ValueCache cache;
    static int64_t drags = 0;
    auto evaluateOnce = [&] {
        Evaluator eval(g, cache);
        const NodeResult r = eval.evaluate("render_key");
        if (!r.ok()) state.SkipWithError(r.error.c_str());
    };
    evaluateOnce();  // the source side the first time; afterwards a cache hit
    for (auto _ : state) {
        // A width never used before in this process: a repeated one would be a cache hit.
        g.setParam("t_crack", "crack_width", 0.12 + 4e-7 * double(++drags));
        evaluateOnce();
    }
}

}  // namespace

BENCHMARK(synth_preset_drag_256)->Unit(benchmark::kMillisecond)->UseRealTime();

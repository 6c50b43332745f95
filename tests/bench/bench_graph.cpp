// Engine overhead: evaluating a graph whose values are all cached must cost next to nothing,
// since the editor re-evaluates what is visible after every edit.
#include <benchmark/benchmark.h>

#include "graph/evaluator.h"
#include "graph/image.h"

using namespace mg;

namespace {

NodeRegistry benchRegistry() {
    NodeRegistry r;
    NodeDef src;
    src.type = "bench.source";
    src.outputs = {{"out", PortType::Image}};
    src.params = {ParamSpec::floatParam("value", 1.0), ParamSpec::intParam("size", 64, 1, 4096)};
    src.compute = [](ComputeContext& ctx) {
        int n = int(ctx.getInt("size"));
        ctx.setOutput("out", std::make_shared<const Image>(Image::single(n, n, "height", float(ctx.getFloat("value")))));
    };
    r.add(src);
    NodeDef mix;
    mix.type = "bench.mix";
    mix.inputs = {{"a", PortType::Image}, {"b", PortType::Image, true}};
    mix.outputs = {{"out", PortType::Image}};
    mix.params = {ParamSpec::floatParam("weight", 0.5, 0, 1), ParamSpec::enumParam("mode", {"lerp", "add"}, "lerp"),
                  ParamSpec::vec2Param("offset", {0, 0}), ParamSpec::stringParam("note", "")};
    mix.compute = [](ComputeContext& ctx) { ctx.setOutput("out", ctx.require<Image>("a")); };
    r.add(mix);
    return r;
}

}  // namespace

// 50 nodes: one source and 49 mix nodes in a chain whose second inputs reach back two steps,
// so every node hashes two upstream results. The cache holds everything; the benchmark measures
// a full pull of the last node: hashing all 50 recipes plus one cache lookup.
static void graph_cache_hit_50(benchmark::State& state) {
    static NodeRegistry registry = benchRegistry();
    Graph g(registry);
    std::string prev = g.addNode("bench.source", "n0"), prev2 = prev;
    for (int i = 1; i < 50; ++i) {
        std::string id = g.addNode("bench.mix", "n" + std::to_string(i));
        g.connect({prev, "out"}, {id, "a"});
        g.connect({prev2, "out"}, {id, "b"});
        prev2 = prev;
        prev = id;
    }
    ValueCache cache;
    Evaluator(g, cache).evaluate(prev);
    for (auto _ : state) {
        Evaluator eval(g, cache);
        benchmark::DoNotOptimize(eval.evaluate(prev));
    }
    state.SetItemsProcessed(state.iterations() * 50);
}
BENCHMARK(graph_cache_hit_50)->UseRealTime()->Unit(benchmark::kMicrosecond);

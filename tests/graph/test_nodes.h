#pragma once
// Small node types for engine tests: they count their computes so tests can prove laziness.
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>

#include "graph/image.h"
#include "graph/parallel.h"
#include "graph/registry.h"
#include "graph/site_set.h"

namespace mgtest {

inline std::mutex gCountMutex;
inline std::map<std::string, int> gComputeCounts;  // node id -> computes

inline void countCompute(const std::string& nodeId) {
    std::lock_guard lock(gCountMutex);
    ++gComputeCounts[nodeId];
}
inline int computes(const std::string& nodeId) {
    std::lock_guard lock(gCountMutex);
    return gComputeCounts[nodeId];
}
inline void resetCounts() {
    std::lock_guard lock(gCountMutex);
    gComputeCounts.clear();
}

inline std::atomic<bool> gSlowStarted{false};

// test.source: a 4×4 image filled with `value` (+ a seeded pattern); test.scale: in × factor;
// test.add: a + b; test.slow: in + 1 after spinning until cancelled or `ms` elapsed;
// test.fail: always throws; test.noise: a seeded parallel pattern for determinism tests.
inline mg::NodeRegistry makeTestRegistry() {
    using namespace mg;
    NodeRegistry r;
    auto img = [](int w, int h, float v) { return Image::single(w, h, "height", v); };
    {
        NodeDef d;
        d.type = "test.source";
        d.outputs = {{"out", PortType::Image}};
        d.params = {ParamSpec::floatParam("value", 1.0), ParamSpec::intParam("size", 4, 1, 4096)};
        d.compute = [img](ComputeContext& ctx) {
            countCompute(ctx.nodeId());
            int n = int(ctx.getInt("size"));
            ctx.setOutput("out", std::make_shared<const Image>(img(n, n, float(ctx.getFloat("value")))));
        };
        r.add(d);
    }
    {
        NodeDef d;
        d.type = "test.scale";
        d.inputs = {{"in", PortType::Image}};
        d.outputs = {{"out", PortType::Image}};
        d.params = {ParamSpec::floatParam("factor", 2.0, -100, 100)};
        d.compute = [](ComputeContext& ctx) {
            countCompute(ctx.nodeId());
            Image out = *ctx.require<Image>("in");
            for (float& p : out.pixels()) p *= float(ctx.getFloat("factor"));
            ctx.setOutput("out", std::make_shared<const Image>(std::move(out)));
        };
        r.add(d);
    }
    {
        NodeDef d;
        d.type = "test.add";
        d.inputs = {{"a", PortType::Image}, {"b", PortType::Image, true}};
        d.outputs = {{"out", PortType::Image}};
        d.compute = [](ComputeContext& ctx) {
            countCompute(ctx.nodeId());
            Image out = *ctx.require<Image>("a");
            if (auto b = ctx.input<Image>("b"))
                for (size_t i = 0; i < out.pixels().size(); ++i) out.pixels()[i] += b->pixels()[i];
            ctx.setOutput("out", std::make_shared<const Image>(std::move(out)));
        };
        r.add(d);
    }
    {
        NodeDef d;
        d.type = "test.slow";
        d.inputs = {{"in", PortType::Image}};
        d.outputs = {{"out", PortType::Image}};
        d.params = {ParamSpec::intParam("ms", 2000, 0, 100000), ParamSpec::floatParam("add", 1.0)};
        d.compute = [](ComputeContext& ctx) {
            countCompute(ctx.nodeId());
            gSlowStarted = true;
            auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ctx.getInt("ms"));
            while (std::chrono::steady_clock::now() < until) {
                ctx.checkCancelled();
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            }
            Image out = *ctx.require<Image>("in");
            for (float& p : out.pixels()) p += float(ctx.getFloat("add"));
            ctx.setOutput("out", std::make_shared<const Image>(std::move(out)));
        };
        r.add(d);
    }
    {
        NodeDef d;
        d.type = "test.fail";
        d.inputs = {{"in", PortType::Image, true}};
        d.outputs = {{"out", PortType::Image}};
        d.compute = [](ComputeContext&) { throw Error("deliberate failure"); };
        r.add(d);
    }
    {
        NodeDef d;
        d.type = "test.sites";
        d.outputs = {{"out", PortType::SiteSet}};
        d.compute = [](ComputeContext& ctx) { ctx.setOutput("out", std::make_shared<const mg::SiteSet>()); };
        r.add(d);
    }
    {
        NodeDef d;
        d.type = "test.noise";
        d.uses = UsesSeed | UsesWorkingSize;
        d.outputs = {{"out", PortType::Image}};
        d.params = {ParamSpec::intParam("seed", 0)};
        d.compute = [](ComputeContext& ctx) {
            const int n = ctx.settings().workingSize;
            Image out = Image::single(n, n);
            const unsigned long long seed = ctx.seed();
            // A float reduction per row (order fixed within a row) written per row: the result
            // must not depend on how rows are spread over threads.
            parallelForRows(n, [&](int y0, int y1) {
                for (int y = y0; y < y1; ++y) {
                    float acc = 0.0f;
                    for (int x = 0; x < n; ++x) {
                        unsigned long long h = (seed ^ (unsigned long long)(y * 131 + x)) * 0x9E3779B97F4A7C15ull;
                        acc += float(h >> 40) * 1e-7f;
                        out.at(x, y) = std::sin(acc);
                    }
                }
            });
            ctx.setOutput("out", std::make_shared<const Image>(std::move(out)));
        };
        r.add(d);
    }
    return r;
}

}  // namespace mgtest

#pragma once
// Small node types for the editor suites, registered in a test-only registry so the tests do
// not depend on which built-in nodes exist.
#include <QElapsedTimer>
#include <QThread>
#include <atomic>

#include "graph/image.h"
#include "graph/registry.h"
#include "graph/site_set.h"

namespace mg::test {

inline std::atomic<int> slowCompleted{0};
inline std::atomic<int> slowCancelled{0};

inline NodeRegistry makeEditorTestRegistry() {
    NodeRegistry r;
    {
        NodeDef d;
        d.type = "test.constant";
        d.label = "Constant";
        d.category = "Test";
        d.description = "An 8x8 image of one value";
        d.outputs = {{"out", PortType::Image}};
        d.params = {ParamSpec::floatParam("value", 0.5, 0.0, 10.0).soft(0.0, 1.0),
                    ParamSpec::intParam("count", 3, 0, 100),
                    ParamSpec::boolParam("flag", false),
                    ParamSpec::enumParam("mode", {"alpha", "beta", "gamma"}, "alpha"),
                    ParamSpec::colorParam("tint", {1.0, 0.5, 0.25, 1.0}),
                    ParamSpec::vec2Param("offset", {0.0, 0.0}),
                    ParamSpec::stringParam("label", "hello"),
                    ParamSpec::fileParam("path", "")};
        d.compute = [](ComputeContext& ctx) {
            ctx.setOutput("out", std::make_shared<const Image>(
                                     Image::single(8, 8, "height", float(ctx.getFloat("value")))));
        };
        r.add(d);
    }
    {
        NodeDef d;
        d.type = "test.add";
        d.label = "Add";
        d.category = "Test";
        d.inputs = {{"a", PortType::Image}, {"b", PortType::Image, true}};
        d.outputs = {{"out", PortType::Image}};
        d.params = {ParamSpec::floatParam("gain", 1.0, 0.0, 4.0)};
        d.compute = [](ComputeContext& ctx) {
            auto a = ctx.require<Image>("a");
            auto b = ctx.input<Image>("b");
            Image out = *a;
            for (size_t i = 0; i < out.pixels().size(); ++i)
                out.pixels()[i] = float(ctx.getFloat("gain")) *
                                  (out.pixels()[i] + (b ? b->pixels()[i % b->pixels().size()] : 0.0f));
            ctx.setOutput("out", std::make_shared<const Image>(std::move(out)));
        };
        r.add(d);
    }
    {
        NodeDef d;
        d.type = "test.sites";
        d.label = "Sites";
        d.category = "Test";
        d.outputs = {{"sites", PortType::SiteSet}};
        d.params = {ParamSpec::intParam("count", 4, 1, 100)};
        d.compute = [](ComputeContext& ctx) {
            std::vector<Site> sites;
            for (int i = 0; i < ctx.getInt("count"); ++i)
                sites.push_back(Site{i, {{0.1f + 0.2f * i, 0.5f}, {0.2f + 0.2f * i, 0.7f}}, 1.0f});
            ctx.setOutput("sites", std::make_shared<const SiteSet>(std::move(sites)));
        };
        r.add(d);
    }
    {
        NodeDef d;
        d.type = "test.rasterize";
        d.label = "Rasterize sites";
        d.category = "Test";
        d.inputs = {{"sites", PortType::SiteSet}};
        d.outputs = {{"out", PortType::Image}};
        d.compute = [](ComputeContext& ctx) {
            auto s = ctx.require<SiteSet>("sites");
            ctx.setOutput("out", std::make_shared<const Image>(
                                     Image::single(8, 8, "height", float(s->size()))));
        };
        r.add(d);
    }
    {
        // Computes for `seconds`, polling cancellation every few milliseconds.
        NodeDef d;
        d.type = "test.slow";
        d.label = "Slow";
        d.category = "Test";
        d.inputs = {{"in", PortType::Image, true}};
        d.outputs = {{"out", PortType::Image}};
        d.params = {ParamSpec::floatParam("seconds", 2.0, 0.0, 60.0),
                    ParamSpec::floatParam("value", 1.0, 0.0, 100.0)};
        d.compute = [](ComputeContext& ctx) {
            QElapsedTimer clock;
            clock.start();
            const double ms = ctx.getFloat("seconds") * 1000.0;
            try {
                while (clock.elapsed() < ms) {
                    ctx.checkCancelled();
                    ctx.progress(float(clock.elapsed() / ms));
                    QThread::msleep(5);
                }
                ctx.checkCancelled();
            } catch (const Cancelled&) {
                ++slowCancelled;
                throw;
            }
            ++slowCompleted;
            ctx.setOutput("out", std::make_shared<const Image>(
                                     Image::single(4, 4, "height", float(ctx.getFloat("value")))));
        };
        r.add(d);
    }
    {
        NodeDef d;
        d.type = "test.fail";
        d.label = "Fail";
        d.category = "Test";
        d.outputs = {{"out", PortType::Image}};
        d.compute = [](ComputeContext&) { throw Error("this node always fails"); };
        r.add(d);
    }
    return r;
}

inline const NodeRegistry& editorTestRegistry() {
    static const NodeRegistry registry = makeEditorTestRegistry();
    return registry;
}

}  // namespace mg::test

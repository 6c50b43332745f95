// Node bindings of the morph family: morph.crack (paper §5.1.2) and fit.crack (§5.1.3).
// Algorithms: morph_crack.h, fit_crack.h; formulas and defaults in docs/morph-fit.md.
#include <memory>

#include "graph/image.h"
#include "graph/node_def.h"
#include "graph/site_set.h"
#include "nodes/morph/fit_crack.h"
#include "nodes/morph/morph_crack.h"
#include "nodes/register_all.h"

namespace mg {
namespace {

NodeDef morphCrackNode() {
    NodeDef d;
    d.type = "morph.crack";
    d.label = "Morph cracks";
    d.category = "Procedural";
    d.description =
        "Morph between two crack patterns (paper 5.1.2): the site correspondence minimising "
        "λ·|cog(a)−cog(b)| + (1−λ)·shape distance (Sederberg–Greenwood) by exact rectangular "
        "assignment; centres move along the shortest toroidal path, shapes blend along the "
        "vertex correspondence, unmatched sites split off / merge into a neighbour and fade. "
        "t = 0 gives A and t = 1 gives B exactly.";
    d.inputs = {{"a", PortType::SiteSet, false, "Sites at t = 0"},
                {"b", PortType::SiteSet, false, "Sites at t = 1"}};
    d.outputs = {{"sites", PortType::SiteSet, false,
                  "The sites at t (ids: A's for t < 0.5, B's from t = 0.5)"}};
    d.params = {
        ParamSpec::floatParam("t", 0.5, 0.0, 1.0)
            .withHint(UiHint::Slider)
            .withLabel("t")
            .describe("Morph position: 0 = A, 1 = B"),
        ParamSpec::floatParam("lambda", 0.9, 0.0, 1.0)
            .withHint(UiHint::Slider)
            .withLabel("λ (position weight)")
            .describe("Weight of the toroidal centre distance against the shape distance in "
                      "the correspondence cost"),
        ParamSpec::floatParam("stagger", 0.0, 0.0, 0.9)
            .withHint(UiHint::Slider)
            .withLabel("Spawn stagger")
            .describe("0: unmatched sites fade over the whole morph; s > 0: each fades over its "
                      "own window of length 1 − s starting at a random t in [0, s]"),
        ParamSpec::intParam("seed", 0)
            .withHint(UiHint::Seed)
            .describe("Draws the staggered fade windows"),
    };
    d.uses = UsesSeed;
    d.compute = [](ComputeContext& ctx) {
        auto a = ctx.require<SiteSet>("a");
        auto b = ctx.require<SiteSet>("b");
        const double t = ctx.getFloat("t");
        if (t <= 0.0) return ctx.setOutput("sites", a);  // exact ends, no planning
        if (t >= 1.0) return ctx.setOutput("sites", b);
        MorphParams p;
        p.lambda = ctx.getFloat("lambda");
        p.stagger = ctx.getFloat("stagger");
        p.seed = ctx.seed();
        const MorphPlan plan = planMorph(*a, *b, p, &ctx.cancelToken());
        ctx.progress(0.9f);
        ctx.setOutput("sites", std::make_shared<const SiteSet>(morphSites(*a, *b, plan, t)));
    };
    return d;
}

NodeDef fitCrackNode() {
    NodeDef d;
    d.type = "fit.crack";
    d.label = "Fit cracks";
    d.category = "Procedural";
    d.description =
        "Fit polyline sites to a heightfield's cracks (paper 5.1.3): watershed of the negated, "
        "smoothed height (Roerdink–Meijster immersion on the torus, basins kept by depth), "
        "per cell the medial axis (ridge of the border distance), simplified with "
        "Ramer–Douglas–Peucker. Feed 'sites' to crack.voronoi to regenerate the pattern.";
    d.inputs = {{"height", PortType::Image, false, "Heightfield (channel 0); cracks are low"}};
    d.outputs = {{"sites", PortType::SiteSet, false, "One site per cell, ids = cell labels"},
                 {"cells", PortType::Image, false,
                  "Cell label per texel ('cell_id'), 0 on the watershed lines"}};
    d.params = {
        ParamSpec::floatParam("smoothing", 1.0, 0.0, 64.0)
            .soft(0.0, 8.0)
            .withLabel("Smoothing σ")
            .describe("Gaussian pre-blur of the height, texels"),
        ParamSpec::floatParam("min_depth", 0.15, 0.0, 1.0)
            .withHint(UiHint::Slider)
            .withLabel("Min. cell depth")
            .describe("A basin is kept as a cell only if it lies deeper than this fraction of "
                      "the height range below the crack where it meets a neighbour"),
        ParamSpec::floatParam("core", 0.75, 0.05, 1.0)
            .withHint(UiHint::Slider)
            .withLabel("Medial core")
            .describe("The medial axis runs through texels at least this fraction of the "
                      "cell's largest border distance from the border (lower: longer sites)"),
        ParamSpec::floatParam("tolerance", 1.0, 0.0, 100.0)
            .soft(0.0, 8.0)
            .withLabel("Simplify tolerance")
            .describe("Ramer–Douglas–Peucker tolerance, texels"),
    };
    d.compute = [](ComputeContext& ctx) {
        auto height = ctx.require<Image>("height");
        FitCrackParams p;
        p.smoothing = float(ctx.getFloat("smoothing"));
        p.minDepth = float(ctx.getFloat("min_depth"));
        p.coreFraction = float(ctx.getFloat("core"));
        p.tolerance = float(ctx.getFloat("tolerance"));
        FitCrackResult fit = fitCrackSites(*height, p, &ctx.cancelToken());
        ctx.progress(1.0f);
        ctx.setOutput("sites", std::make_shared<const SiteSet>(std::move(fit.sites)));
        ctx.setOutput("cells", std::make_shared<const Image>(std::move(fit.cells)));
    };
    return d;
}

}  // namespace

void registerMorphNodes(NodeRegistry& registry) {
    registry.add(morphCrackNode());
    registry.add(fitCrackNode());
}

}  // namespace mg

// Node bindings of the synthesis family: synthesis.constraint (meso-structure constraint
// synthesis → coordinate map) and synthesis.btf_view (coordinate map + source BTF → synthesized
// BTF view). The algorithms live in synthesis_pipeline.h and constraint_synthesis.h.
#include "nodes/btf/btf_data.h"
#include "nodes/register_all.h"
#include "nodes/synthesis/synthesis_pipeline.h"
#include "nodes/synthesis/synthesized_btf.h"

namespace mg {

namespace {

SynthesisNeighbourhood neighbourhoodByName(const std::string& name) {
    if (name == "5x5") return SynthesisNeighbourhood::Window5;
    if (name == "3x3") return SynthesisNeighbourhood::Window3;
    return SynthesisNeighbourhood::Compact;
}

NodeDef constraintNode() {
    NodeDef d;
    d.type = "synthesis.constraint";
    d.label = "Constraint Synthesis";
    d.category = "Synthesis";
    d.description =
        "Meso-structure constraint synthesis (paper §4): finds for every texel of the target "
        "heightfield a source texel whose appearance-space neighbourhood (PCA of height, normal "
        "and occlusion features) matches, with k-coherence search in parallel multi-resolution "
        "synthesis. The source precomputation is cached in memory and on disk.";
    d.uses = UsesSeed;
    d.inputs = {
        {"source_height", PortType::Image, false, "heightfield of the source material"},
        {"target_height", PortType::Image, false, "the constraint: the heightfield to match"},
        {"source_features", PortType::Image, true,
         "feature image of the source (default: features.mesostructure of source_height)"},
        {"target_features", PortType::Image, true,
         "feature image of the target, same channels as source_features"},
    };
    d.outputs = {
        {"coords", PortType::CoordMap, false, "target texel → source texel, tileable"},
        {"guidance_error", PortType::Image, false,
         "per-texel appearance-space distance between target and result"},
        {"height", PortType::Image, false, "the source height read through the coordinates"},
    };
    d.params = {
        ParamSpec::floatParam("height_weight", 1.0, 0.0, 100.0).soft(0.0, 4.0)
            .withHint(UiHint::Slider).withLabel("Height weight")
            .describe("weight of the height feature group (groups are variance-balanced)"),
        ParamSpec::floatParam("normal_weight", 1.0, 0.0, 100.0).soft(0.0, 4.0)
            .withHint(UiHint::Slider).withLabel("Normal weight"),
        ParamSpec::floatParam("occlusion_weight", 1.0, 0.0, 100.0).soft(0.0, 4.0)
            .withHint(UiHint::Slider).withLabel("Occlusion weight"),
        ParamSpec::enumParam("window", {"5x5", "3x3"}, "5x5").withLabel("Feature window")
            .describe("neighbourhood of the appearance-space PCA"),
        ParamSpec::intParam("dims", 8, 1, 16).soft(2, 16).withLabel("Appearance dimensions"),
        ParamSpec::enumParam("neighbourhood", {"compact", "3x3", "5x5"}, "compact")
            .withLabel("Synthesis neighbourhood")
            .describe("compact: centre + 4 diagonals projected to 8-D (interactive); "
                      "5x5: full 5×5 × D (the paper's configuration)"),
        ParamSpec::intParam("k", 4, 1, 16).soft(1, 8).withLabel("k")
            .describe("k-coherence set size (the texel itself included)"),
        ParamSpec::intParam("passes", 2, 0, 8).withLabel("Correction passes")
            .describe("per level"),
        ParamSpec::floatParam("jitter", 0.3, 0.0, 1.0).withHint(UiHint::Slider)
            .withLabel("Jitter").describe("coordinate jitter per level, × level spacing"),
        ParamSpec::floatParam("guidance", 0.8, 0.0, 1.0).withHint(UiHint::Slider)
            .withLabel("Guidance")
            .describe("0: unconstrained synthesis … 1: match the target only"),
        ParamSpec::floatParam("coherence", 0.2, 0.0, 10.0).soft(0.0, 2.0)
            .withHint(UiHint::Slider).withLabel("Coherence weight")
            .describe("extra relative cost of candidates that break coherence"),
        ParamSpec::intParam("levels", 0, 0, 16).withLabel("Levels").describe("0: automatic"),
        ParamSpec::intParam("seed", 0).withHint(UiHint::Seed).withLabel("Seed"),
        ParamSpec::intParam("azimuths", 16, 4, 256).soft(8, 64).withLabel("Occlusion azimuths")
            .describe("when features are computed here"),
        ParamSpec::floatParam("feature_scale", 1.0, 0.0, 1000.0).soft(0.0, 32.0)
            .withLabel("Feature height scale")
            .describe("texels of height per heightfield unit, when features are computed here"),
    };
    d.compute = [](ComputeContext& ctx) {
        auto sourceHeight = ctx.require<Image>("source_height");
        auto targetHeight = ctx.require<Image>("target_height");
        auto sourceFeatures = ctx.input<Image>("source_features");
        auto targetFeatures = ctx.input<Image>("target_features");
        if (bool(sourceFeatures) != bool(targetFeatures))
            throw Error("connect both source_features and target_features, or neither");

        ConstraintSynthesisOptions o;
        o.weights.height = float(ctx.getFloat("height_weight"));
        o.weights.normals = float(ctx.getFloat("normal_weight"));
        o.weights.occlusion = float(ctx.getFloat("occlusion_weight"));
        o.window = ctx.getString("window") == "3x3" ? 3 : 5;
        o.dims = int(ctx.getInt("dims"));
        o.precompute.neighbourhood = neighbourhoodByName(ctx.getString("neighbourhood"));
        o.precompute.k = int(ctx.getInt("k"));
        o.synthesis.correctionPasses = int(ctx.getInt("passes"));
        o.synthesis.jitter = float(ctx.getFloat("jitter"));
        o.synthesis.guidance = float(ctx.getFloat("guidance"));
        o.synthesis.coherence = float(ctx.getFloat("coherence"));
        o.synthesis.levels = int(ctx.getInt("levels"));
        o.synthesis.seed = ctx.seed();
        o.features.azimuths = int(ctx.getInt("azimuths"));
        o.features.scale = float(ctx.getFloat("feature_scale"));

        ConstraintSynthesisOutput out = runConstraintSynthesis(
            *sourceHeight, sourceFeatures.get(), *targetHeight, targetFeatures.get(), o,
            &ctx.cancelToken(), [&ctx](float f) { ctx.progress(f); });
        Image height = lookupThroughCoords(*sourceHeight, out.result.coords);
        ctx.setOutput("height", std::make_shared<const Image>(std::move(height)));
        ctx.setOutput("guidance_error",
                      std::make_shared<const Image>(std::move(out.result.guidanceError)));
        ctx.setOutput("coords", std::make_shared<const CoordMap>(std::move(out.result.coords)));
    };
    return d;
}

NodeDef btfViewNode() {
    NodeDef d;
    d.type = "synthesis.btf_view";
    d.label = "Synthesized BTF";
    d.category = "Synthesis";
    d.description =
        "The synthesized BTF: a view of the source BTF through a coordinate map (no copy of "
        "the data). The preview is the image for the sampled light and view closest to frontal.";
    d.inputs = {{"coords", PortType::CoordMap, false, "from synthesis.constraint"},
                {"source_btf", PortType::Btf, false, "the BTF the coordinates index"}};
    d.outputs = {{"btf", PortType::Btf, false, "the synthesized BTF (a view)"},
                 {"preview", PortType::Image, false, "RGB image, frontal light and view"}};
    d.compute = [](ComputeContext& ctx) {
        auto btf = std::make_shared<const SynthesizedBtf>(ctx.require<CoordMap>("coords"),
                                                          ctx.require<Btf>("source_btf"));
        ctx.checkCancelled();
        ctx.setOutput("preview", std::make_shared<const Image>(btfFrontalImage(*btf)));
        ctx.setOutput("btf", btf);
    };
    return d;
}

}  // namespace

void registerSynthesisNodes(NodeRegistry& registry) {
    registry.add(constraintNode());
    registry.add(btfViewNode());
}

}  // namespace mg

// Node bindings of the heightfield edits: ports, parameter schemas and calls into the pure
// algorithms of this folder. Every edit works on all channels, keeps their names and wraps
// around the borders, so tileable inputs give tileable outputs.
#include <memory>

#include "nodes/edit/blend.h"
#include "nodes/edit/blur.h"
#include "nodes/edit/constant.h"
#include "nodes/edit/invert.h"
#include "nodes/edit/levels.h"
#include "nodes/edit/normalize.h"
#include "nodes/edit/transform.h"
#include "nodes/edit/warp.h"
#include "nodes/register_all.h"

namespace mg {
namespace {

const char* const kCategory = "Heightfield edit";

PortSpec imageIn(const std::string& name, std::string description, bool optional = false) {
    return PortSpec{name, PortType::Image, optional, std::move(description)};
}
PortSpec imageOut(std::string description) {
    return PortSpec{"out", PortType::Image, false, std::move(description)};
}

void publish(ComputeContext& ctx, Image&& img) {
    ctx.setOutput("out", std::make_shared<const Image>(std::move(img)));
}

const CancelToken* cancelOf(const ComputeContext& ctx) { return &ctx.cancelToken(); }

NodeDef blurNode() {
    NodeDef d;
    d.type = "height.blur";
    d.label = "Blur";
    d.category = kCategory;
    d.description =
        "Gaussian blur of every channel with wrap-around borders (a tileable image stays "
        "tileable). Exact sampled Gaussian, truncated at 4 sigma and normalised; separable.";
    d.inputs = {imageIn("in", "Image to blur (any number of channels).")};
    d.outputs = {imageOut("Blurred image, same size and channels.")};
    d.params = {ParamSpec::floatParam("radius", 2.0, 0.0, 1024.0)
                    .soft(0.0, 32.0)
                    .withLabel("Radius (sigma)")
                    .describe("Standard deviation of the Gaussian in texels; 0 passes the "
                              "input through unchanged.")};
    d.compute = [](ComputeContext& ctx) {
        auto in = ctx.require<Image>("in");
        publish(ctx, gaussianBlur(*in, float(ctx.getFloat("radius")), cancelOf(ctx)));
    };
    return d;
}

NodeDef levelsNode() {
    NodeDef d;
    d.type = "height.levels";
    d.label = "Levels";
    d.category = kCategory;
    d.description =
        "Remaps [in_low, in_high] to [out_low, out_high] with a gamma curve: "
        "t = (v - in_low)/(in_high - in_low), optionally clamped to [0,1], t' = t^(1/gamma), "
        "out = out_low + (out_high - out_low)·t'. in_low = in_high is a hard threshold.";
    d.inputs = {imageIn("in", "Image to remap (every channel alike).")};
    d.outputs = {imageOut("Remapped image.")};
    d.params = {
        ParamSpec::floatParam("in_low", 0.0).soft(0.0, 1.0).withLabel("Input low").describe(
            "Input value mapped to out_low."),
        ParamSpec::floatParam("in_high", 1.0).soft(0.0, 1.0).withLabel("Input high").describe(
            "Input value mapped to out_high."),
        ParamSpec::floatParam("gamma", 1.0, 0.01, 100.0)
            .soft(0.1, 10.0)
            .withLabel("Gamma")
            .describe("Mid-tone curve: > 1 lifts, < 1 lowers, 1 is linear. Values below "
                      "in_low (unclamped) use the mirrored curve."),
        ParamSpec::floatParam("out_low", 0.0).soft(0.0, 1.0).withLabel("Output low").describe(
            "Output value for in_low."),
        ParamSpec::floatParam("out_high", 1.0).soft(0.0, 1.0).withLabel("Output high").describe(
            "Output value for in_high."),
        ParamSpec::boolParam("clamp", true)
            .withLabel("Clamp")
            .describe("Clamp the result to [out_low, out_high]; off extrapolates linearly "
                      "(through the gamma curve)."),
    };
    d.compute = [](ComputeContext& ctx) {
        auto in = ctx.require<Image>("in");
        LevelsParams p;
        p.inLow = float(ctx.getFloat("in_low"));
        p.inHigh = float(ctx.getFloat("in_high"));
        p.outLow = float(ctx.getFloat("out_low"));
        p.outHigh = float(ctx.getFloat("out_high"));
        p.gamma = float(ctx.getFloat("gamma"));
        p.clamp = ctx.getBool("clamp");
        publish(ctx, levels(*in, p, cancelOf(ctx)));
    };
    return d;
}

NodeDef invertNode() {
    NodeDef d;
    d.type = "height.invert";
    d.label = "Invert";
    d.category = kCategory;
    d.description =
        "Mirrors values about a pivot: out = 2·pivot - in. The default pivot 0.5 gives 1 - in "
        "(peaks become valleys; a [0,1] range stays [0,1]).";
    d.inputs = {imageIn("in", "Image to invert (every channel alike).")};
    d.outputs = {imageOut("Inverted image.")};
    d.params = {ParamSpec::floatParam("pivot", 0.5).soft(0.0, 1.0).withLabel("Pivot").describe(
        "Value that stays fixed; 0.5 gives 1 - in, 0 gives -in.")};
    d.compute = [](ComputeContext& ctx) {
        auto in = ctx.require<Image>("in");
        publish(ctx, invert(*in, float(ctx.getFloat("pivot")), cancelOf(ctx)));
    };
    return d;
}

NodeDef blendNode() {
    NodeDef d;
    d.type = "height.blend";
    d.label = "Blend";
    d.category = kCategory;
    d.description =
        "Combines a and b: out = lerp(a, op(a, b), m) with m = opacity·mask (opacity alone when "
        "no mask is connected). Modes: add a+b, subtract a-b, multiply a·b, max, min, "
        "lerp (mix a to b by m), screen 1-(1-a)(1-b), overlay. b may have 1 channel (applied to "
        "every channel of a) or as many as a.";
    d.inputs = {imageIn("a", "Base image; the output has its size and channels."),
                imageIn("b", "Blend layer: 1 channel or as many as a."),
                imageIn("mask", "Optional 1-channel weight, multiplied by opacity.", true)};
    d.outputs = {imageOut("Blended image.")};
    d.params = {
        ParamSpec::enumParam("mode", blendModeNames(), "lerp")
            .withLabel("Mode")
            .describe("Blend operation op(a, b)."),
        ParamSpec::floatParam("opacity", 1.0).soft(0.0, 1.0).withLabel("Opacity").describe(
            "Weight of op(a, b) against a; multiplies the mask. Not clamped."),
        ParamSpec::boolParam("resample", false)
            .withLabel("Resample b and mask")
            .describe("If b or the mask differ in size from a, resample them to a's size "
                      "(bilinear, wrapping); off makes a size mismatch an error."),
    };
    d.compute = [](ComputeContext& ctx) {
        auto a = ctx.require<Image>("a");
        auto b = ctx.require<Image>("b");
        auto mask = ctx.input<Image>("mask");
        BlendOptions o;
        o.mode = blendModeFromName(ctx.getString("mode"));
        o.opacity = float(ctx.getFloat("opacity"));
        o.resample = ctx.getBool("resample");
        publish(ctx, blend(*a, *b, mask.get(), o, cancelOf(ctx)));
    };
    return d;
}

NodeDef transformNode() {
    NodeDef d;
    d.type = "height.transform";
    d.label = "Transform";
    d.category = kCategory;
    d.description =
        "Scales, rotates and offsets the image about the tile centre, with wrap-around "
        "(bilinear sampling). With keep_tiling the scale/rotation is snapped to the nearest map "
        "of the torus onto itself (whole repeat counts, 90° turns, lattice rotations such as "
        "45° with scale 1/sqrt(2)), so the output always tiles. Whole-texel offsets are exact.";
    d.inputs = {imageIn("in", "Image to transform (every channel alike).")};
    d.outputs = {imageOut("Transformed image, same size and channels.")};
    d.params = {
        ParamSpec::vec2Param("scale", {1.0, 1.0})
            .soft(0.125, 4.0)
            .withLabel("Scale")
            .describe("Content zoom per axis: 0.5 shows the tile twice across, 2 magnifies. "
                      "Must be non-zero; negative mirrors."),
        ParamSpec::floatParam("rotation", 0.0)
            .soft(-180.0, 180.0)
            .withHint(UiHint::Angle)
            .withLabel("Rotation")
            .describe("Rotation of the content in degrees about the tile centre; positive turns "
                      "clockwise as displayed (y down)."),
        ParamSpec::vec2Param("offset", {0.0, 0.0})
            .soft(-1.0, 1.0)
            .withLabel("Offset")
            .describe("Translation of the content in tile units (1 = one tile)."),
        ParamSpec::boolParam("keep_tiling", true)
            .withLabel("Keep tiling")
            .describe("Snap scale and rotation to a tiling-preserving map (on), or use them "
                      "exactly and accept seams (off)."),
    };
    d.compute = [](ComputeContext& ctx) {
        auto in = ctx.require<Image>("in");
        TransformParams p;
        p.scale = ctx.getVec2("scale");
        p.rotationDegrees = ctx.getFloat("rotation");
        p.offset = ctx.getVec2("offset");
        p.keepTiling = ctx.getBool("keep_tiling");
        publish(ctx, transformImage(*in, p, cancelOf(ctx)));
    };
    return d;
}

NodeDef warpNode() {
    NodeDef d;
    d.type = "height.warp";
    d.label = "Warp";
    d.category = kCategory;
    d.description =
        "Displaces the image: out(p) = in(p - amount·d(p)), bilinear with wrap-around. "
        "d is in tile units and comes from the 2-channel 'field' input (mode field) or from "
        "periodic improved-Perlin noise (mode noise), which tiles for any seed and scale.";
    d.inputs = {imageIn("in", "Image to warp (every channel alike)."),
                imageIn("field",
                        "Displacement (dx, dy) in tile units: the first two channels. Used in "
                        "mode 'field'.",
                        true)};
    d.outputs = {imageOut("Warped image, same size and channels.")};
    d.params = {
        ParamSpec::enumParam("mode", {"field", "noise"}, "field")
            .withLabel("Mode")
            .describe("field: displace by the 'field' input; noise: by built-in tileable "
                      "noise."),
        ParamSpec::floatParam("amount", 0.05)
            .soft(-0.25, 0.25)
            .withLabel("Amount")
            .describe("Factor on the displacement, in tile units (noise mode: the largest "
                      "displacement)."),
        ParamSpec::intParam("noise_scale", 4, 1, 256)
            .soft(1, 32)
            .withLabel("Noise scale")
            .describe("Noise mode: lattice periods per tile (an integer, so the noise tiles)."),
        ParamSpec::intParam("octaves", 1, 1, 8)
            .soft(1, 8)
            .withLabel("Noise octaves")
            .describe("Noise mode: fBm octaves, each twice the frequency at half the "
                      "amplitude."),
        ParamSpec::intParam("seed", 0).withHint(UiHint::Seed).withLabel("Seed").describe(
            "Noise mode: random seed, combined with the graph seed."),
        ParamSpec::boolParam("resample", false)
            .withLabel("Resample field")
            .describe("Field mode: resample a field of another size to the image's size "
                      "(bilinear, wrapping); off makes a size mismatch an error."),
    };
    d.uses = UsesSeed;
    d.compute = [](ComputeContext& ctx) {
        auto in = ctx.require<Image>("in");
        const float amount = float(ctx.getFloat("amount"));
        if (ctx.getString("mode") == "noise") {
            NoiseWarpParams p;
            p.periods = int(ctx.getInt("noise_scale"));
            p.octaves = int(ctx.getInt("octaves"));
            p.amount = amount;
            p.seed = ctx.seed();
            publish(ctx, warpByNoise(*in, p, cancelOf(ctx)));
            return;
        }
        auto field = ctx.input<Image>("field");
        if (!field) throw Error("input 'field' is not connected (needed in mode 'field')");
        publish(ctx, warpByField(*in, *field, amount, ctx.getBool("resample"), cancelOf(ctx)));
    };
    return d;
}

NodeDef normalizeNode() {
    NodeDef d;
    d.type = "height.normalize";
    d.label = "Normalize";
    d.category = kCategory;
    d.description =
        "Rescales each channel linearly so that its minimum becomes 'low' and its maximum "
        "'high'. A constant channel becomes 'low'. Non-finite values pass through.";
    d.inputs = {imageIn("in", "Image to normalise (each channel on its own range).")};
    d.outputs = {imageOut("Normalised image.")};
    d.params = {
        ParamSpec::floatParam("low", 0.0).soft(0.0, 1.0).withLabel("Low").describe(
            "Value of each channel's minimum."),
        ParamSpec::floatParam("high", 1.0).soft(0.0, 1.0).withLabel("High").describe(
            "Value of each channel's maximum."),
    };
    d.compute = [](ComputeContext& ctx) {
        auto in = ctx.require<Image>("in");
        publish(ctx, normalizeRange(*in, float(ctx.getFloat("low")), float(ctx.getFloat("high")),
                                    cancelOf(ctx)));
    };
    return d;
}

NodeDef constantNode() {
    NodeDef d;
    d.type = "height.constant";
    d.label = "Constant";
    d.category = kCategory;
    d.description =
        "A square 1-channel image ('height') with the same value everywhere, at the graph's "
        "working size unless 'size' is set.";
    d.outputs = {imageOut("Constant heightfield.")};
    d.params = {
        ParamSpec::floatParam("value", 0.5).soft(0.0, 1.0).withLabel("Value").describe(
            "The value of every texel."),
        ParamSpec::intParam("size", 0, 0, 65536)
            .soft(0, 4096)
            .withLabel("Size")
            .describe("Width and height in texels; 0 uses the graph's working size."),
    };
    d.uses = UsesWorkingSize;
    d.compute = [](ComputeContext& ctx) {
        const long long size = ctx.getInt("size");
        const int n = size > 0 ? int(size) : ctx.settings().workingSize;
        publish(ctx, constantImage(n, float(ctx.getFloat("value"))));
    };
    return d;
}

}  // namespace

void registerEditNodes(NodeRegistry& registry) {
    registry.add(blurNode());
    registry.add(levelsNode());
    registry.add(invertNode());
    registry.add(blendNode());
    registry.add(transformNode());
    registry.add(warpNode());
    registry.add(normalizeNode());
    registry.add(constantNode());
}

}  // namespace mg

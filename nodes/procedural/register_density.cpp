// Node bindings of the density fields: density.perlin, density.image.
#include "graph/image.h"
#include "graph/node_def.h"
#include "nodes/procedural/density.h"
#include "nodes/procedural/register_procedural.h"

namespace mg {

namespace {

void computePerlinDensity(ComputeContext& ctx) {
    PerlinDensityParams p;
    p.scale = int(ctx.getInt("scale"));
    p.fractal.octaves = int(ctx.getInt("octaves"));
    p.fractal.lacunarity = float(ctx.getFloat("lacunarity"));
    p.fractal.gain = float(ctx.getFloat("gain"));
    p.fractal.turbulence = ctx.getString("mode") == "turbulence";
    p.contrast = float(ctx.getFloat("contrast"));
    p.randomness = float(ctx.getFloat("randomness"));
    const int size = ctx.getInt("size") > 0 ? int(ctx.getInt("size")) : ctx.settings().workingSize;
    const CancelToken token = ctx.cancelToken();
    Image img = perlinDensity(size, size, p, ctx.seed(), &token);
    ctx.setOutput("density", std::make_shared<const Image>(std::move(img)));
}

void computeImageDensity(ComputeContext& ctx) {
    const auto image = ctx.require<Image>("image");
    const CancelToken token = ctx.cancelToken();
    Image img = densityFromImage(*image, int(ctx.getInt("channel")), ctx.getBool("invert"), &token);
    ctx.setOutput("density", std::make_shared<const Image>(std::move(img)));
}

}  // namespace

void registerDensityNodes(NodeRegistry& registry) {
    NodeDef perlin;
    perlin.type = "density.perlin";
    perlin.label = "Perlin density";
    perlin.category = "Procedural";
    perlin.description =
        "Tileable improved-Perlin turbulence or fBm as a site density in [0,1] (paper 5.1).";
    perlin.uses = UsesWorkingSize | UsesSeed;
    perlin.outputs = {{"density", PortType::Image, false, "1-channel density in [0,1]"}};
    perlin.params = {
        ParamSpec::intParam("scale", 4, 1, 1024)
            .soft(1, 32)
            .describe("Noise periods per tile (first octave); larger = finer spots"),
        ParamSpec::intParam("octaves", 5, 1, 16).soft(1, 8).describe("Number of noise octaves"),
        ParamSpec::floatParam("lacunarity", 2.0, 0.1, 8.0)
            .soft(1.5, 3.0)
            .describe("Period ratio between octaves (periods are rounded so each tiles)"),
        ParamSpec::floatParam("gain", 0.5, 0.0, 1.0)
            .soft(0.2, 0.8)
            .withHint(UiHint::Slider)
            .describe("Amplitude ratio between octaves"),
        ParamSpec::enumParam("mode", {"turbulence", "fbm"}, "turbulence")
            .describe("turbulence = sum of |noise| (veiny), fbm = sum of noise (cloudy)"),
        ParamSpec::floatParam("contrast", 1.0, 0.0, 16.0)
            .soft(0.0, 4.0)
            .withHint(UiHint::Slider)
            .describe("Gain around 0.5 after mapping the noise to [0,1]; clamped"),
        ParamSpec::floatParam("randomness", 1.0, 0.0, 1.0)
            .withHint(UiHint::Slider)
            .describe("Spottiness: 0 = uniform density 0.5, 1 = full noise (linear mix)"),
        ParamSpec::intParam("seed", 0).withHint(UiHint::Seed).describe("Noise seed"),
        ParamSpec::intParam("size", 0, 0, 16384).describe("Resolution (0 = working size)"),
    };
    perlin.compute = computePerlinDensity;
    registry.add(std::move(perlin));

    NodeDef fromImage;
    fromImage.type = "density.image";
    fromImage.label = "Image density";
    fromImage.category = "Procedural";
    fromImage.description = "Any image channel as a site density, normalised to [0,1] by min/max.";
    fromImage.inputs = {
        {"image", PortType::Image, false, "Image whose channel becomes the density"}};
    fromImage.outputs = {{"density", PortType::Image, false, "1-channel density in [0,1]"}};
    fromImage.params = {
        ParamSpec::intParam("channel", 0, 0, 63).describe("Channel index (0 = first)"),
        ParamSpec::boolParam("invert", false).describe("Use 1 - density (dark = dense)"),
    };
    fromImage.compute = computeImageDensity;
    registry.add(std::move(fromImage));
}

}  // namespace mg

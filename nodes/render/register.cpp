#include "nodes/register_all.h"
#include "nodes/render/shade_height.h"

namespace mg {

void registerRenderNodes(NodeRegistry& registry) {
    NodeDef d;
    d.type = "render.height";
    d.label = "Shade Heightfield";
    d.category = "Render";
    d.description =
        "Shaded preview of a heightfield seen from above: Lambert + GGX specular under one "
        "directional light plus ambient. Normals use wrapped differences, so the preview tiles.";
    d.inputs = {{"height", PortType::Image, false, "heightfield (channel 0)"}};
    d.outputs = {{"image", PortType::Image, false, "linear RGB"}};
    d.params = {
        ParamSpec::floatParam("depth", 4.0, 0.0, 1000.0).soft(0.0, 32.0).describe("texels spanned by a height of 1"),
        ParamSpec::floatParam("light_azimuth", 135.0, -360.0, 360.0).withHint(UiHint::Angle).describe("light direction in the tile plane, degrees from +u towards +v"),
        ParamSpec::floatParam("light_elevation", 35.0, 0.0, 90.0).withHint(UiHint::Angle).describe("light elevation above the surface, degrees"),
        ParamSpec::colorParam("albedo", {0.55, 0.36, 0.24, 1.0}).describe("diffuse colour (linear)"),
        ParamSpec::floatParam("ambient", 0.15, 0.0, 1.0).describe("constant light added to the diffuse term"),
        ParamSpec::floatParam("specular", 0.04, 0.0, 1.0).describe("GGX reflectance at normal incidence (0 = matte)"),
        ParamSpec::floatParam("roughness", 0.45, 0.01, 1.0).describe("GGX roughness (alpha = roughness²)"),
    };
    d.compute = [](ComputeContext& ctx) {
        HeightShading s;
        s.depth = float(ctx.getFloat("depth"));
        s.lightAzimuth = float(ctx.getFloat("light_azimuth"));
        s.lightElevation = float(ctx.getFloat("light_elevation"));
        const glm::dvec4 c = ctx.getColor("albedo");
        s.albedo = glm::vec3(c.r, c.g, c.b);
        s.ambient = float(ctx.getFloat("ambient"));
        s.specular = float(ctx.getFloat("specular"));
        s.roughness = float(ctx.getFloat("roughness"));
        auto image = shadeHeight(*ctx.require<Image>("height"), s, &ctx.cancelToken());
        ctx.setOutput("image", std::make_shared<const Image>(std::move(image)));
    };
    registry.add(d);
}

}  // namespace mg

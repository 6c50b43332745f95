// Node bindings of the render family: render.height (shaded heightfield preview) and render.btf
// (a BTF under a point light and a view direction, or a contact sheet of several). The
// algorithms live in shade_height.h and render_btf.h.
#include "nodes/register_all.h"
#include "nodes/render/render_btf.h"
#include "nodes/render/shade_height.h"

namespace mg {

namespace {

NodeDef renderBtfNode() {
    NodeDef d;
    d.type = "render.btf";
    d.label = "Render BTF";
    d.category = "Render";
    d.description =
        "Renders any BTF (loaded, acquired, synthesized, blended) seen along one view direction "
        "under one distant point light, with the BTF's barycentric angular interpolation "
        "(3 light × 3 view sampled directions). Contact-sheet modes tile several renders into "
        "one image with thin separators: 4 view elevations (0, 30, 45, 60°) or 6 light "
        "azimuths (the light φ + 0, 60, …, 300°).";
    d.inputs = {{"btf", PortType::Btf, false, "the BTF to render"}};
    d.outputs = {{"image", PortType::Image, false, "linear RGB (R, G, B)"}};
    d.params = {
        ParamSpec::enumParam("mode", {"single", "view_elevations", "light_azimuths"}, "single")
            .withLabel("Mode")
            .describe("single: one render; view_elevations: 4×1 sheet, view θ = 0/30/45/60°; "
                      "light_azimuths: 3×2 sheet, light φ + 0/60/…/300°"),
        ParamSpec::floatParam("light_theta", 30.0, 0.0, 90.0).withHint(UiHint::Angle)
            .withLabel("Light θ").describe("light angle from the surface normal, degrees"),
        ParamSpec::floatParam("light_phi", 0.0, -360.0, 360.0).withHint(UiHint::Angle)
            .withLabel("Light φ").describe("light azimuth from +u towards +v, degrees"),
        ParamSpec::floatParam("view_theta", 0.0, 0.0, 90.0).withHint(UiHint::Angle)
            .withLabel("View θ").describe("view angle from the surface normal, degrees"),
        ParamSpec::floatParam("view_phi", 0.0, -360.0, 360.0).withHint(UiHint::Angle)
            .withLabel("View φ").describe("view azimuth from +u towards +v, degrees"),
        ParamSpec::floatParam("intensity", 3.14159265, 0.0, 1000.0).soft(0.0, 10.0)
            .withLabel("Intensity")
            .describe("irradiance of the light; π (default) renders a white Lambertian surface "
                      "facing the light as 1"),
        ParamSpec::floatParam("exposure", 0.0, -20.0, 20.0).soft(-4.0, 4.0)
            .withHint(UiHint::Slider).withLabel("Exposure").describe("stops: × 2^exposure"),
        ParamSpec::intParam("separator", 2, 0, 64).withLabel("Separator")
            .describe("contact sheets: width in pixels of the white lines between cells"),
    };
    d.compute = [](ComputeContext& ctx) {
        auto btf = ctx.require<Btf>("btf");
        BtfRenderDirections dirs;
        dirs.lightTheta = float(ctx.getFloat("light_theta"));
        dirs.lightPhi = float(ctx.getFloat("light_phi"));
        dirs.viewTheta = float(ctx.getFloat("view_theta"));
        dirs.viewPhi = float(ctx.getFloat("view_phi"));
        BtfRenderSettings settings;
        settings.intensity = float(ctx.getFloat("intensity"));
        settings.exposure = float(ctx.getFloat("exposure"));
        const std::string& mode = ctx.getString("mode");
        Image image;
        if (mode == "single") {
            image = renderBtf(*btf, dirs, settings, &ctx.cancelToken());
        } else {
            const auto sheet = mode == "view_elevations" ? BtfContactSheet::ViewElevations
                                                         : BtfContactSheet::LightAzimuths;
            image = renderBtfContactSheet(*btf, contactSheetLayout(sheet, dirs), settings,
                                          int(ctx.getInt("separator")), 1.0f,
                                          &ctx.cancelToken(),
                                          [&ctx](float f) { ctx.progress(f); });
        }
        ctx.setOutput("image", std::make_shared<const Image>(std::move(image)));
    };
    return d;
}

NodeDef shadeHeightNode() {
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
    return d;
}

}  // namespace

void registerRenderNodes(NodeRegistry& registry) {
    registry.add(shadeHeightNode());
    registry.add(renderBtfNode());
}

}  // namespace mg

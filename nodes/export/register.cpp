// Node bindings of the export family: export.bake_maps (a BTF → the maps renderers without
// BTF support use). The algorithms live in bake_maps.h; the MaterialX and Bonn writers
// (materialx.h, bonn_export.h) are driven by `mesograph-cli export` and the editor.
#include "nodes/export/bake_maps.h"
#include "nodes/register_all.h"

namespace mg {

namespace {

NodeDef bakeMapsNode() {
    NodeDef d;
    d.type = "export.bake_maps";
    d.label = "Bake Maps";
    d.category = "Export";
    d.description =
        "Bakes a BTF into height and normal (meso-structure reconstruction), average albedo "
        "(per-view Lambert fits with the specular lobe removed, averaged) and a GGX roughness "
        "estimate from the width of the ABRDF's specular lobe (docs/export.md).";
    d.inputs = {{"btf", PortType::Btf, false, "the BTF to bake"}};
    d.outputs = {{"height", PortType::Image, false, "heightfield in texels, mean zero"},
                 {"normal", PortType::Image, false, "unit normals (normal.x, .y, .z)"},
                 {"albedo", PortType::Image, false, "average albedo (R, G, B), linear"},
                 {"roughness", PortType::Image, false, "perceptual GGX roughness"}};
    d.params = {
        ParamSpec::intParam("size", 0, 0, 16384)
            .withLabel("Size")
            .describe("output size N × N (wrap-bilinear resampling); 0 keeps the BTF's size"),
        ParamSpec::floatParam("maxTheta", 65.0, 15.0, 89.0)
            .withHint(UiHint::Angle)
            .withLabel("Max. angle")
            .describe("light and view directions beyond this polar angle are not fitted"),
    };
    d.compute = [](ComputeContext& ctx) {
        auto btf = ctx.require<Btf>("btf");
        BakeParams p;
        p.size = int(ctx.getInt("size"));
        p.maxThetaDegrees = float(ctx.getFloat("maxTheta"));
        BakedMaps maps =
            bakeBtfMaps(*btf, p, &ctx.cancelToken(), [&ctx](float f) { ctx.progress(f); });
        ctx.setOutput("height", std::make_shared<const Image>(std::move(maps.height)));
        ctx.setOutput("normal", std::make_shared<const Image>(std::move(maps.normal)));
        ctx.setOutput("albedo", std::make_shared<const Image>(std::move(maps.albedo)));
        ctx.setOutput("roughness", std::make_shared<const Image>(std::move(maps.roughness)));
    };
    return d;
}

}  // namespace

void registerExportNodes(NodeRegistry& registry) {
    registry.add(bakeMapsNode());
}

}  // namespace mg

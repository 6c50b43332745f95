// Node bindings of the feature family: features.mesostructure (height, normals and SH
// view-dependent occlusion, 29 channels). The algorithm lives in mesostructure.h.
#include "nodes/features/mesostructure.h"
#include "nodes/register_all.h"

namespace mg {

void registerFeatureNodes(NodeRegistry& registry) {
    NodeDef d;
    d.type = "features.mesostructure";
    d.label = "Meso-structure Features";
    d.category = "Features";
    d.description =
        "29 channels from a heightfield: height, normal.x/y/z and the view-dependent "
        "visibility in real spherical harmonics l <= 4 (occ.sh00 ... occ.sh24, index l(l+1)+m), "
        "from horizon angles over N azimuths.";
    d.inputs = {{"height", PortType::Image, false, "heightfield (channel 0)"}};
    d.outputs = {{"features", PortType::Image, false, "29-channel feature image"}};
    d.params = {
        ParamSpec::intParam("azimuths", 32, 4, 1024).soft(8, 128).withLabel("Azimuths")
            .describe("horizon directions for the occlusion"),
        ParamSpec::floatParam("scale", 1.0, 0.0, 1000.0).soft(0.0, 32.0).withLabel("Height scale")
            .describe("texels of height per heightfield unit (for normals and occlusion)"),
    };
    d.compute = [](ComputeContext& ctx) {
        auto height = ctx.require<Image>("height");
        MesostructureParams p;
        p.azimuths = int(ctx.getInt("azimuths"));
        p.scale = float(ctx.getFloat("scale"));
        ctx.setOutput("features", std::make_shared<const Image>(computeMesostructureFeatures(
                                      *height, p, &ctx.cancelToken(),
                                      [&ctx](float f) { ctx.progress(f); })));
    };
    registry.add(std::move(d));
}

}  // namespace mg

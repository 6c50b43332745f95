// Node binding of the Voronoi crack pattern (paper §5.1.1): ports, parameter schema and the
// call into nodes/procedural/crack_voronoi.h. Formulas: docs/procedural.md, "Voronoi cracks".
#include <memory>

#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/register_procedural.h"

namespace mg {
namespace {

NodeDef crackVoronoiNode() {
    NodeDef d;
    d.type = "crack.voronoi";
    d.label = "Voronoi cracks";
    d.category = "Procedural";
    d.description =
        "Generalized Voronoi diagram of polyline sites on the torus (tileable): per texel the "
        "nearest site, the exact distance to the cell border, and a leather heightfield whose "
        "crack depth follows the distance between the centres of the two neighbouring sites, "
        "with a depth-dependent Gaussian profile and domed cells.";
    d.inputs = {PortSpec{"sites", PortType::SiteSet, false,
                         "Polyline sites in the unit torus (ids go to the cell-id map)."}};
    auto image = [](const char* name, const char* text) {
        return PortSpec{name, PortType::Image, false, text};
    };
    d.outputs = {
        image("height", "Heightfield in texels: 0 = flat cell level, cracks below, domes above."),
        image("cell_id", "Id of the nearest site per texel (−1 without sites)."),
        image("crack_distance",
              "Distance in texels to the nearest Voronoi border (the resolution if none)."),
        image("crack_mask", "1 inside the crack width, with a 1-texel anti-aliased edge."),
        image("occlusion", "Analytic ambient occlusion of the crack grooves, in [0,1]."),
    };
    d.params = {
        ParamSpec::intParam("resolution", 0, 0, 16384)
            .soft(0, 2048)
            .withLabel("Resolution")
            .describe("Output size in texels (square, at least 8); 0 uses the graph's working size."),
        ParamSpec::floatParam("crack_width", 0.12, 0.0, 2.0)
            .soft(0.0, 0.5)
            .withLabel("Crack width")
            .describe("Full width of a crack of depth factor 1 (where it is half deep), as a "
                      "fraction of the mean site spacing resolution/sqrt(site count)."),
        ParamSpec::floatParam("depth", 2.0, 0.0, 100.0)
            .soft(0.0, 8.0)
            .withLabel("Depth")
            .describe("Depth of a crack of depth factor 1, in multiples of its half-width."),
        ParamSpec::floatParam("depth_variation", 0.6, 0.0, 1.0)
            .withLabel("Depth variation")
            .describe("How much the crack depth follows the distance r between the centres of "
                      "the two sites (relative to the mean spacing): depth factor "
                      "(1 − v) + v·min(r, 2)²."),
        ParamSpec::floatParam("sharpness", 0.5, 0.0, 1.0)
            .withLabel("Profile sharpness")
            .describe("Crack profile exp(−ln2·(d/h)^κ), κ = 4^sharpness: 0 V-shaped, 0.5 "
                      "Gaussian, 1 steep walls and a flat floor."),
        ParamSpec::floatParam("bulge", 1.0, 0.0, 100.0)
            .soft(0.0, 4.0)
            .withLabel("Cell bulge")
            .describe("Height of the cell domes, in multiples of the base crack half-width."),
        ParamSpec::boolParam("point_sites", false)
            .withLabel("Point sites")
            .describe("Replace every site by its centroid: classic Worley cells, for "
                      "comparison."),
    };
    d.uses = UsesWorkingSize;
    d.compute = [](ComputeContext& ctx) {
        auto sites = ctx.require<SiteSet>("sites");
        CrackParams p;
        const long long resolution = ctx.getInt("resolution");
        p.resolution = resolution > 0 ? int(resolution) : ctx.settings().workingSize;
        p.crackWidth = float(ctx.getFloat("crack_width"));
        p.depth = float(ctx.getFloat("depth"));
        p.depthVariation = float(ctx.getFloat("depth_variation"));
        p.sharpness = float(ctx.getFloat("sharpness"));
        p.bulge = float(ctx.getFloat("bulge"));
        p.pointSites = ctx.getBool("point_sites");
        CrackMaps maps = computeVoronoiCracks(*sites, p, &ctx.cancelToken());
        ctx.progress(1.0f);
        auto publish = [&](const char* port, Image&& img) {
            ctx.setOutput(port, std::make_shared<const Image>(std::move(img)));
        };
        publish("height", std::move(maps.height));
        publish("cell_id", std::move(maps.cellId));
        publish("crack_distance", std::move(maps.crackDistance));
        publish("crack_mask", std::move(maps.crackMask));
        publish("occlusion", std::move(maps.occlusion));
    };
    return d;
}

}  // namespace

void registerCrackNodes(NodeRegistry& registry) { registry.add(crackVoronoiNode()); }

}  // namespace mg

// Node bindings of the polyline sites and their files: sites.polyline, io.sites_write,
// io.sites_read.
#include "graph/image.h"
#include "graph/node_def.h"
#include "graph/site_set.h"
#include "nodes/procedural/register_procedural.h"
#include "nodes/procedural/site_file.h"
#include "nodes/procedural/sites.h"

namespace mg {

namespace {

NodeDef polylineSitesNode() {
    NodeDef def;
    def.type = "sites.polyline";
    def.label = "Polyline sites";
    def.category = "Procedural";
    def.description =
        "Blue-noise polyline Voronoi sites on the torus following a density (weighted sample "
        "elimination); paper 5.1.";
    def.uses = UsesSeed;
    def.inputs = {{"density", PortType::Image, true,
                   "Density (channel 0, any resolution, wraps); uniform when unconnected"}};
    def.outputs = {{"sites", PortType::SiteSet, false, "The sites, ids 1..count"}};
    def.params = {
        ParamSpec::intParam("count", 400, 0, 200000)
            .soft(10, 5000)
            .withLabel("Site count")
            .describe("Exact number of sites"),
        ParamSpec::floatParam("length", 0.03, 0.0, 1.0)
            .soft(0.0, 0.2)
            .withHint(UiHint::Slider)
            .describe("Mean polyline length in tile units (0 = point sites, Worley cells)"),
        ParamSpec::floatParam("length_variation", 0.3, 0.0, 1.0)
            .withHint(UiHint::Slider)
            .describe("Length uniform in [L(1-v), L(1+v)]"),
        ParamSpec::floatParam("orientation", 0.0, -360.0, 360.0)
            .withHint(UiHint::Angle)
            .describe("Preferred direction, degrees from +u towards +v (clockwise on screen)"),
        ParamSpec::floatParam("orientation_spread", 90.0, 0.0, 90.0)
            .withHint(UiHint::Slider)
            .describe("Direction uniform in orientation +- spread: 0 = all aligned "
                      "(anisotropic), 90 = isotropic"),
        ParamSpec::floatParam("regularity", 0.5, 0.0, 1.0)
            .withHint(UiHint::Slider)
            .describe("0 = curvy, unevenly spaced vertices; 1 = straight, evenly spaced"),
        ParamSpec::intParam("vertices", 4, 1, 64)
            .soft(1, 12)
            .describe("Vertices per polyline (1 = point site)"),
        ParamSpec::intParam("seed", 0).withHint(UiHint::Seed).describe("Distribution seed"),
    };
    def.compute = [](ComputeContext& ctx) {
        PolylineSiteParams p;
        p.count = int(ctx.getInt("count"));
        p.length = float(ctx.getFloat("length"));
        p.lengthVariation = float(ctx.getFloat("length_variation"));
        p.orientationDeg = float(ctx.getFloat("orientation"));
        p.orientationSpreadDeg = float(ctx.getFloat("orientation_spread"));
        p.regularity = float(ctx.getFloat("regularity"));
        p.vertices = int(ctx.getInt("vertices"));
        const auto density = ctx.input<Image>("density");
        const CancelToken token = ctx.cancelToken();
        SiteSet sites = generatePolylineSites(p, density.get(), ctx.seed(), &token);
        ctx.setOutput("sites", std::make_shared<const SiteSet>(std::move(sites)));
    };
    return def;
}

NodeDef sitesWriteNode() {
    NodeDef def;
    def.type = "io.sites_write";
    def.label = "Sites Write";
    def.category = "Input/Output";
    def.description =
        "Output node: passes its sites through; drivers write them as JSON to the file the "
        "name pattern gives and, with 'svg', an SVG beside it (cracks drawn from 'cells').";
    def.isOutput = true;
    def.inputs = {{"sites", PortType::SiteSet, false, "The sites to write"},
                  {"cells", PortType::Image, true,
                   "Optional cell-id map (crack.voronoi) whose borders the SVG draws"}};
    // Drivers write the first output. For the SVG they evaluate what feeds 'cells'
    // (Graph::sourceOf) themselves: an output port must always carry a value.
    def.outputs = {{"sites", PortType::SiteSet, false, "The input, unchanged"}};
    def.params = {
        ParamSpec::stringParam("filename", "{graph}_{node}.json")
            .withLabel("File name")
            .describe("Pattern of the JSON file name inside the output folder. {graph} = graph "
                      "name, {node} = node id, {name} = node name (or id)"),
        ParamSpec::boolParam("svg", false)
            .withLabel("Also SVG")
            .describe("Also write <file>.svg: polylines and, with 'cells', crack lines"),
        ParamSpec::intParam("svg_size", 1024, 16, 16384)
            .withLabel("SVG size")
            .describe("Width and height of the SVG drawing in pixels"),
    };
    // No file is written here: computes are side-effect free, the driver writes.
    def.compute = [](ComputeContext& ctx) {
        ctx.setOutput("sites", ctx.require<SiteSet>("sites"));
    };
    return def;
}

NodeDef sitesReadNode() {
    NodeDef def;
    def.type = "io.sites_read";
    def.label = "Sites Read";
    def.category = "Input/Output";
    def.description = "Reads a MesoGraph site JSON file (as io.sites_write writes it).";
    def.outputs = {{"sites", PortType::SiteSet, false, "The file's sites"}};
    def.params = {
        ParamSpec::fileParam("file").withLabel("File").describe(
            "The .json site file; relative to the graph file's folder"),
    };
    def.compute = [](ComputeContext& ctx) {
        const std::string path = ctx.getFile("file");
        if (path.empty()) throw Error("parameter 'file' is empty; choose a .json site file");
        ctx.setOutput("sites", std::make_shared<const SiteSet>(readSiteSetJson(path)));
    };
    return def;
}

}  // namespace

void registerSiteNodes(NodeRegistry& registry) {
    registry.add(polylineSitesNode());
    registry.add(sitesWriteNode());
    registry.add(sitesReadNode());
}

}  // namespace mg

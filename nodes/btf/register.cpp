// Node bindings of the BTF family: btf.source (load a BTF file) and btf.acquire (render one
// from a heightfield). The algorithms live in btf_file.h and acquire.h.
#include "nodes/btf/acquire.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/btf_loader.h"
#include "nodes/btf/reconstruct.h"
#include "nodes/register_all.h"

namespace mg {

namespace {

AngularSampling samplingFromParams(const ComputeContext& ctx) {
    const std::string& choice = ctx.getString("sampling");
    if (choice != "file") return samplingByName(choice);
    std::string file = ctx.getFile("samplingFile");
    if (file.empty()) throw Error("parameter 'samplingFile' is empty but sampling is 'file'");
    return samplingFromJsonFile(file);
}

NodeDef sourceNode() {
    NodeDef d;
    d.type = "btf.source";
    d.label = "BTF Source";
    d.category = "BTF";
    d.description = "Loads a BTF: native .mgbtf (memory-mapped), Bonn UBO2014 .btf (DFMF "
                    "factors kept, values reconstructed on demand) or a folder of Bonn "
                    "UBO2003/ATRIUM or UTIA images; the preview is the image for the sampled "
                    "light and view closest to frontal.";
    d.outputs = {{"btf", PortType::Btf, false, "the BTF"},
                 {"preview", PortType::Image, false, "RGB image, frontal light and view"}};
    d.params = {ParamSpec::fileParam("file").withLabel("File").describe(
                    "BTF file (.mgbtf, .btf) or folder of measured images to load")};
    d.compute = [](ComputeContext& ctx) {
        std::string file = ctx.getFile("file");
        if (file.empty()) throw Error("parameter 'file' is empty");
        BtfLoadOptions options;
        options.cancel = &ctx.cancelToken();
        options.progress = [&ctx](float f) { ctx.progress(f); };
        auto btf = loadBtf(file, options);
        ctx.checkCancelled();
        ctx.setOutput("preview", std::make_shared<const Image>(btfFrontalImage(*btf)));
        ctx.setOutput("btf", btf);
    };
    return d;
}

NodeDef acquireNode() {
    NodeDef d;
    d.type = "btf.acquire";
    d.label = "Synthetic Acquisition";
    d.category = "BTF";
    d.description =
        "Renders a heightfield + albedo + BRDF under every sampled light and view (parallax, "
        "masking, self-shadowing, optional diffuse bounce). Values: radiance under unit "
        "irradiance, cosine included (a flat white Lambertian under a frontal light gives 1/π).";
    d.inputs = {{"height", PortType::Image, false, "heightfield in texels (× depth)"},
                {"albedo", PortType::Image, true, "RGB or grey albedo, same size as height"}};
    d.outputs = {{"btf", PortType::Btf, false, "the rendered BTF"},
                 {"preview", PortType::Image, false, "RGB image, frontal light and view"}};
    d.params = {
        ParamSpec::enumParam("brdf", {"lambert", "ggx"}, "ggx").withLabel("BRDF"),
        ParamSpec::floatParam("roughness", 0.4, 0.0, 1.0).withHint(UiHint::Slider)
            .withLabel("Roughness").describe("perceptual GGX roughness (α = roughness²)"),
        ParamSpec::floatParam("specular", 0.04, 0.0, 1.0).withHint(UiHint::Slider)
            .withLabel("Specular").describe("Fresnel reflectance at normal incidence"),
        ParamSpec::colorParam("tint", {1, 1, 1, 1}).withLabel("Specular tint"),
        ParamSpec::colorParam("albedo", {0.8, 0.8, 0.8, 1}).withLabel("Albedo")
            .describe("used when the albedo input is not connected"),
        ParamSpec::floatParam("depth", 1.0, 0.0, 1000.0).soft(0.0, 20.0).withLabel("Depth")
            .describe("height scale: texels of height per heightfield unit"),
        ParamSpec::enumParam("sampling", {"bonn81", "small", "file"}, "bonn81")
            .withLabel("Angular sampling")
            .describe("bonn81: 81 directions; small: 13; file: [[theta, phi], ...] degrees"),
        ParamSpec::fileParam("samplingFile").withLabel("Sampling file"),
        ParamSpec::boolParam("shadows", true).withLabel("Self-shadowing"),
        ParamSpec::boolParam("interreflection", false).withLabel("Inter-reflection")
            .describe("one bounce of diffuse light between surface points"),
    };
    d.compute = [](ComputeContext& ctx) {
        auto height = ctx.require<Image>("height");
        auto albedo = ctx.input<Image>("albedo");
        AcquireParams p;
        p.brdf.model = ctx.getString("brdf") == "lambert" ? BrdfModel::Lambert : BrdfModel::Ggx;
        p.brdf.roughness = float(ctx.getFloat("roughness"));
        p.brdf.specular = float(ctx.getFloat("specular"));
        glm::dvec4 tint = ctx.getColor("tint"), rho = ctx.getColor("albedo");
        p.brdf.tint = glm::vec3(tint);
        p.albedo = glm::vec3(rho);
        p.depth = float(ctx.getFloat("depth"));
        p.shadows = ctx.getBool("shadows");
        p.interreflection = ctx.getBool("interreflection");
        AngularSampling sampling = samplingFromParams(ctx);
        auto btf = std::make_shared<const BtfData>(
            acquireBtf(*height, albedo.get(), p, sampling, sampling, &ctx.cancelToken(),
                       [&ctx](float f) { ctx.progress(f); }));
        ctx.setOutput("preview", std::make_shared<const Image>(btfFrontalImage(*btf)));
        ctx.setOutput("btf", btf);
    };
    return d;
}

NodeDef reconstructNode() {
    NodeDef d;
    d.type = "btf.reconstruct";
    d.label = "Meso-structure Reconstruction";
    d.category = "BTF";
    d.description =
        "Photometric stereo over the lights at the view closest to frontal (least squares on "
        "the luminance, rejecting shadowed and specular samples), then Frankot–Chellappa "
        "integration of the normals on the periodic domain: heightfield, normals, albedo.";
    d.inputs = {{"btf", PortType::Btf, false, "the BTF to reconstruct"}};
    d.outputs = {{"height", PortType::Image, false, "heightfield in texels, mean zero"},
                 {"normals", PortType::Image, false, "unit normals (normal.x, .y, .z)"},
                 {"albedo", PortType::Image, false, "Lambertian albedo (R, G, B)"}};
    d.params = {
        ParamSpec::floatParam("rejectLow", 0.2, 0.0, 0.89).withHint(UiHint::Slider)
            .withLabel("Reject shadows")
            .describe("fraction of each texel's lowest values discarded before the first fit"),
        ParamSpec::floatParam("rejectHigh", 0.1, 0.0, 0.89).withHint(UiHint::Slider)
            .withLabel("Reject highlights")
            .describe("fraction of each texel's highest values discarded before the first fit"),
        ParamSpec::floatParam("rejectDark", 0.03, 0.0, 0.99).withLabel("Shadow threshold")
            .describe("values below this fraction of the texel's brightest kept value count as "
                      "shadowed and are discarded (unless fewer than 3 lights would remain)"),
        ParamSpec::intParam("refineIterations", 2, 0, 20).withLabel("Refinement passes")
            .describe("re-selections of the lights from the current normal (drops attached and "
                      "cast shadows and highlights: values outside 0.5–1.5× the prediction)"),
        ParamSpec::floatParam("heightScale", 1.0, -1000.0, 1000.0).soft(0.0, 4.0)
            .withLabel("Height scale").describe("multiplies the integrated height (texels)"),
        ParamSpec::enumParam("normalisation", {"none", "unit_range"}, "none")
            .withLabel("Normalisation")
            .describe("none: texels × height scale, mean zero; unit_range: mapped to [0, 1]"),
    };
    d.compute = [](ComputeContext& ctx) {
        auto btf = ctx.require<Btf>("btf");
        ReconstructParams p;
        p.rejectLow = float(ctx.getFloat("rejectLow"));
        p.rejectHigh = float(ctx.getFloat("rejectHigh"));
        p.rejectDark = float(ctx.getFloat("rejectDark"));
        p.refineIterations = int(ctx.getInt("refineIterations"));
        p.heightScale = float(ctx.getFloat("heightScale"));
        p.normalisation = ctx.getString("normalisation") == "unit_range"
                              ? HeightNormalisation::UnitRange
                              : HeightNormalisation::None;
        MesostructureReconstruction r = reconstructMesostructure(
            *btf, p, &ctx.cancelToken(), [&ctx](float f) { ctx.progress(f); });
        ctx.setOutput("height", std::make_shared<const Image>(std::move(r.height)));
        ctx.setOutput("normals", std::make_shared<const Image>(std::move(r.normals)));
        ctx.setOutput("albedo", std::make_shared<const Image>(std::move(r.albedo)));
    };
    return d;
}

}  // namespace

void registerBtfNodes(NodeRegistry& registry) {
    registry.add(sourceNode());
    registry.add(acquireNode());
    registry.add(reconstructNode());
}

}  // namespace mg

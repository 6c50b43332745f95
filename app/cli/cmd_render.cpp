// `mesograph-cli render`: a graph output on a preview mesh, as the viewport shows it, without a
// display: the CPU renderer of viewport/cpu_render.h (GL-free; see docs/viewport.md, "Headless
// rendering"). Image outputs get the heightfield preview, Btf outputs the BTF shading.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "graph/cache.h"
#include "graph/evaluator.h"
#include "graph/parallel.h"
#include "nodes/btf/reconstruct.h"
#include "nodes/io/image_file.h"
#include "viewport/cpu_render.h"
#include "viewport/subdivision.h"

namespace mg::cli {

namespace {

const char* const kUsage =
    R"(usage: mesograph-cli render GRAPH --output NODE.PORT -o OUT.png [options]

Renders a graph output on a preview mesh the way the 3D viewport shows it, on the CPU (no
display or GPU needed): a heightfield (Image output) with the heightfield preview shading, a
BTF (Btf output: single, synthesized view or database blend) with BTF shading.

options:
  --output NODE.PORT      the output port to show (Image or Btf)
  -o, --out FILE.png      the picture (8-bit PNG, display-referred)
  --mesh NAME             plane, sphere, cube (rounded cube), cylinder, or obj:FILE.obj
                          (default sphere)
  --light THETA,PHI       light direction in degrees, θ from the mesh's up axis (+y, the
                          plane's normal), φ from +x towards +z (default 40,135)
  --view THETA,PHI        camera direction, same angles (default 65,60); the camera is framed
                          on the mesh
  --size W,H              picture size in pixels (default 640,480)
  --tiling T              texture repeats per uv unit (default 1)
  --compare MODE          off, split or side_by_side: BTF vs "average BRDF + normal mapping"
                          (default off; Btf outputs only)
  --reference-height NODE.PORT
                          the heightfield of the comparison's normal mapping (default: the
                          BTF's meso-structure reconstruction)
  --bump K                normal-map strength of heightfields (default 1)
  --exposure STOPS        (default 0)
  --tonemap NAME          none, reinhard, filmic (default filmic)
  --ocio-view VIEW        view of the OCIO display, e.g. sRGB or Raw (default: the config's)
  --intensity E           light irradiance at normal incidence (default 3)
  --ambient A             sky/ground ambient scale (default 0.35)
  --set NODE.PARAM=VALUE  change a parameter before evaluating (repeatable)
  --threads N             worker threads

The CPU renderer computes what the GPU renderer does, without multisampling (docs/viewport.md).
)";

float parseFloatOption(std::string_view option, const std::string& text) {
    try {
        size_t used = 0;
        const float v = std::stof(text, &used);
        if (used == text.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    throw UsageError(std::string(option) + " expects a number, got '" + text + "'");
}

struct RenderOptions {
    std::string output, outFile, referenceHeight;
    std::string mesh = "sphere", ocioView;
    glm::dvec2 light{40.0, 135.0}, view{65.0, 60.0};
    int width = 640, height = 480;
    float tiling = 1.0f, bump = 1.0f, exposure = 0.0f, intensity = 3.0f, ambient = 0.35f;
    ToneMap toneMap = ToneMap::Filmic;
    ComparisonMode compare = ComparisonMode::Off;
    GraphRunArgs run;  // GRAPH, --set, --threads
};

RenderOptions parseOptions(const std::vector<std::string>& args) {
    RenderOptions o;
    ArgReader r(args);
    while (!r.atEnd()) {
        std::string v;
        if (r.option("--output", v)) {
            o.output = v;
        } else if (r.option("-o", v) || r.option("--out", v)) {
            o.outFile = v;
        } else if (r.option("--mesh", v)) {
            o.mesh = v;
        } else if (r.option("--light", v)) {
            o.light = parseNumberPair("--light", v);
        } else if (r.option("--view", v)) {
            o.view = parseNumberPair("--view", v);
        } else if (r.option("--size", v)) {
            const glm::dvec2 s = parseNumberPair("--size", v);
            if (s.x < 1 || s.y < 1 || s.x > 16384 || s.y > 16384 || s.x != std::floor(s.x) ||
                s.y != std::floor(s.y))
                throw UsageError("--size expects W,H in [1, 16384], got '" + v + "'");
            o.width = int(s.x);
            o.height = int(s.y);
        } else if (r.option("--tiling", v)) {
            o.tiling = parseFloatOption("--tiling", v);
            if (o.tiling <= 0.0f) throw UsageError("--tiling must be positive");
        } else if (r.option("--compare", v)) {
            try {
                o.compare = comparisonModeFromName(v);
            } catch (const Error& e) {
                throw UsageError(std::string("--compare: ") + e.what());
            }
        } else if (r.option("--reference-height", v)) {
            o.referenceHeight = v;
        } else if (r.option("--bump", v)) {
            o.bump = parseFloatOption("--bump", v);
        } else if (r.option("--exposure", v)) {
            o.exposure = parseFloatOption("--exposure", v);
        } else if (r.option("--intensity", v)) {
            o.intensity = parseFloatOption("--intensity", v);
        } else if (r.option("--ambient", v)) {
            o.ambient = parseFloatOption("--ambient", v);
        } else if (r.option("--tonemap", v)) {
            try {
                o.toneMap = toneMapFromName(v);
            } catch (const Error& e) {
                throw UsageError(std::string("--tonemap: ") + e.what());
            }
        } else if (r.option("--ocio-view", v)) {
            o.ocioView = v;
        } else {
            o.run.take(r);
        }
    }
    o.run.graphPath();  // GRAPH given, and only one
    if (o.output.empty()) throw UsageError("missing --output NODE.PORT");
    if (o.outFile.empty()) throw UsageError("missing -o OUT.png");
    if (std::filesystem::path(o.outFile).extension() != ".png")
        throw UsageError("-o: the picture is written as PNG; give it a .png extension");
    for (double theta : {o.light.x, o.view.x})
        if (theta < 0.0 || theta > 180.0)
            throw UsageError("--light/--view: θ must be in [0, 180] degrees");
    if (o.view.x > 90.0) throw UsageError("--view: θ must be in [0, 90] degrees");
    return o;
}

SurfaceMesh meshFromOption(const std::string& name) {
    if (name.rfind("obj:", 0) == 0) return makePreviewMesh(MeshKind::UserObj, name.substr(4));
    if (name == "cube") return makePreviewMesh(MeshKind::RoundedCube);
    try {
        return makePreviewMesh(meshKindFromName(name));
    } catch (const Error&) {
        throw UsageError("--mesh: unknown mesh '" + name +
                         "' (plane, sphere, cube, cylinder, obj:FILE.obj)");
    }
}

int runRender(const std::vector<std::string>& args) {
    const RenderOptions o = parseOptions(args);
    if (o.run.threads) setThreadCount(int(*o.run.threads));
    const SurfaceMesh mesh = meshFromOption(o.mesh);
    const auto ocio = OcioDisplay::fromEnvironment();
    if (!ocio->warning().empty()) printWarning(ocio->warning());

    ViewportScene scene;
    scene.tiling = o.tiling;
    scene.toneMap = o.toneMap;
    scene.exposure = o.exposure;
    scene.ocioView = o.ocioView;
    scene.comparison = o.compare;
    scene.light.thetaDegrees = float(o.light.x);
    scene.light.phiDegrees = float(o.light.y);
    scene.light.intensity = o.intensity;
    scene.light.ambient = o.ambient;
    if (!o.ocioView.empty()) {
        const std::string display = ocio->defaultDisplay();
        const auto views = ocio->views(display);
        if (std::find(views.begin(), views.end(), o.ocioView) == views.end()) {
            std::string known;
            for (const auto& v : views) known += (known.empty() ? "" : ", ") + v;
            throw UsageError("--ocio-view: unknown view '" + o.ocioView + "' (" + known + ")");
        }
    }
    setCameraDirection(scene.camera, float(o.view.x), float(o.view.y));
    glm::vec3 centre;
    float radius = 0.0f;
    mesh.boundingSphere(centre, radius);
    const int viewWidth = o.compare == ComparisonMode::SideBySide ? o.width / 2 : o.width;
    scene.camera.frameSphere(centre, radius, float(std::max(1, viewWidth)) / float(o.height));

    const auto t0 = std::chrono::steady_clock::now();
    PortType type = PortType::Image;
    const DataPtr value = evaluateGraphOutput(o.run.graphPath(), o.output, o.run.sets, &type);
    const auto t1 = std::chrono::steady_clock::now();

    CpuShadeFn shade;
    std::string what;
    if (type == PortType::Image) {
        if (o.compare != ComparisonMode::Off)
            printWarning("--compare applies to Btf outputs; rendering the heightfield alone");
        scene.comparison = ComparisonMode::Off;
        auto texture = std::make_shared<const HeightfieldTexture>(
            makeHeightfieldTexture(static_cast<const Image*>(value.get())));
        HeightfieldLook look;
        look.bumpStrength = o.bump;
        shade = heightfieldShadeFn(texture, look, scene.light);
        what = "heightfield preview";
    } else if (type == PortType::Btf) {
        const auto& btf = static_cast<const Btf&>(*value);
        auto model = buildBtfShadingModel(btf);
        std::shared_ptr<BtfReference> reference;
        if (o.compare != ComparisonMode::Off) {
            reference = std::make_shared<BtfReference>();
            reference->bumpStrength = o.bump;
            if (!o.referenceHeight.empty()) {
                PortType refType = PortType::Image;
                const DataPtr height =
                    evaluateGraphOutput(o.run.graphPath(), o.referenceHeight, o.run.sets, &refType);
                if (refType != PortType::Image)
                    throw Error("--reference-height " + o.referenceHeight + " is not an Image");
                reference->height = makeHeightfieldTexture(static_cast<const Image*>(height.get()));
            } else {
                const MesostructureReconstruction r = reconstructMesostructure(btf, {});
                reference->height = makeHeightfieldTexture(&r.height);
            }
        }
        shade = btfShadeFn(model, reference, scene.light);
        what = "BTF shading (" + model->describe() + ")";
    } else {
        throw Error("--output " + o.output + " is a " + std::string(portTypeName(type)) +
                    " output; render shows Image and Btf outputs");
    }
    const Image linear = renderMeshCpu(mesh, scene, o.width, o.height, shade);
    const Image picture = displayCpu(linear, scene, *ocio);
    ImageWriteOptions png;
    png.depth = ImageWriteOptions::Depth::U8;
    writeImageFile(picture, o.outFile, png);
    const auto t2 = std::chrono::steady_clock::now();
    std::cerr << kProgram << ": rendered " << o.output << " (" << what << ") on " << o.mesh << ", "
              << o.width << "x" << o.height << " in "
              << std::chrono::duration<double, std::milli>(t2 - t1).count() << " ms (graph "
              << std::chrono::duration<double, std::milli>(t1 - t0).count() << " ms) -> "
              << o.outFile << "\n";
    return kExitOk;
}

}  // namespace

int runRenderCommand(const std::vector<std::string>& args) {
    try {
        return runRender(args);
    } catch (const EvaluationFailed& e) {
        printError(e.what());
        return kExitEvalFailed;
    }
}

extern const Command kRenderCommand;
const Command kRenderCommand{"render", "render a graph output on a preview mesh (CPU, no display)",
                             kUsage, runRenderCommand};

}  // namespace mg::cli

// `mesograph-cli db ...`: build, inspect and compare jointly compressed BTF databases.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "graph/atomic_file.h"
#include "graph/parallel.h"
#include "nodes/btf/btf_file.h"
#include "nodes/database/btf_database.h"
#include "nodes/database/database_blend.h"
#include "nodes/database/database_builder.h"
#include "nodes/database/leather_demo.h"
#include "nodes/io/image_file.h"
#include "nodes/render/render_btf.h"

namespace mg::cli {
namespace {

const char* const kUsage =
    R"(usage: mesograph-cli db SUBCOMMAND ...

  db build MANIFEST.json -o DB.mgdb [--clusters K] [--components C] [--eigen-images M]
           [--refine R] [--threads N]
      jointly compresses the manifest's BTF materials into one database (per-material PCA,
      k-means clustering of all texels, PCA per cluster). Manifest:
        {"traits": ["roughness", ...],
         "materials": [{"name": "a", "file": "a.mgbtf", "height": "a.exr",
                        "traits": {"roughness": 0.2, ...}}, ...],
         "options": {"eigen_images": 32, "clusters": 8, "components": 8}}
      relative paths are resolved against the manifest's folder; "height" is optional (the
      source heightfield that database.blend synthesizes from). Options on the command line
      override the manifest's.
  db demo -o DB.mgdb [--size N] [--sampling bonn81|small|FILE.json] [--materials DIR]
          [--grain-scale S] [--force] [--threads N]
      acquires the synthetic leather materials (default 64² texels, bonn81) and builds the
      demo database; skipped when DB.mgdb exists and records the same inputs. --materials
      also writes each material (.mgbtf, height .exr) and a manifest.json to DIR.
      --grain-scale multiplies every recipe's grain depth (1; an experiment knob).
  db info DB.mgdb [--json]
      materials, traits, clusters, sizes, compression ratio and measured errors
  db compare MANIFEST.json [--clusters K1,K2,...] [--separate-clusters K1,K2,...]
           [--components C] [--eigen-images M] [--refine R] [--threads N]
      joint compression of all materials vs each material compressed alone, for each
      cluster count: total bytes, ratio and relative RMSE (docs/results.md)
  db strip DB.mgdb --trait NAME -o STRIP.png [--target HEIGHT.exr] [--size N] [--steps S]
           [--kernel-width W] [--threshold T] [--light-theta DEG] [--light-phi DEG]
           [--view-theta DEG] [--exposure STOPS] [--threads N]
      renders the blended material along one trait axis (paper Fig. 8/10): S (default 5)
      slider values 0 ... 1 of NAME with every other trait at 0.5, each the database blend
      synthesized on the same target heightfield (in texels; default: a built-in crack
      pattern of N² texels, N = 128) and rendered under one light (default θ 45°, φ 135°,
      frontal view), tiled left to right with 2-pixel white separators (sRGB PNG). Prints
      every step's material weights.

Sizes are compared with the sources stored as half RGB (2 bytes per value).
)";

std::string needArg(ArgReader& r, const char* what) {
    if (r.atEnd() || r.nextIsOption()) throw UsageError(std::string("missing ") + what);
    return r.take();
}

float parseFloatOption(std::string_view option, const std::string& text, float lo, float hi) {
    try {
        size_t used = 0;
        const float v = std::stof(text, &used);
        if (used == text.size() && std::isfinite(v) && v >= lo && v <= hi) return v;
    } catch (const std::exception&) {
    }
    throw UsageError(std::string(option) + " expects a number in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got '" + text + "'");
}

std::vector<int> parseList(std::string_view option, const std::string& text) {
    std::vector<int> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ','))
        out.push_back(int(parseIntOption(option, item, 1, 65535)));
    if (out.empty()) throw UsageError(std::string(option) + " expects K1,K2,...");
    return out;
}

ProgressFn stderrProgress(const std::string& label) {
    auto last = std::make_shared<int>(-1);
    return [label, last](float f) {
        const int pct = int(f * 100.0f);
        if (pct / 10 != *last / 10) {
            *last = pct;
            std::fprintf(stderr, "%s: %d%%\n", label.c_str(), pct);
        }
    };
}

std::string humanBytes(double b) {
    char buf[64];
    if (b >= 1 << 20) std::snprintf(buf, sizeof buf, "%.2f MiB", b / double(1 << 20));
    else std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
    return buf;
}

void printSummary(const BtfDatabase& db, std::ostream& out) {
    const double ratio = double(db.sourceBytes()) / double(db.compressedBytes());
    out << "materials " << db.materialCount() << ", traits";
    for (const auto& t : db.traitNames()) out << " " << t;
    out << "\nsampling " << db.lights().directions.size() << " lights x "
        << db.views().directions.size() << " views (ABRDF " << db.abrdfSize() << " values)\n"
        << "clusters " << db.clusterCount() << ", components " << db.componentCount()
        << ", eigen-images " << db.buildInfo().eigenImages << "\n"
        << "compressed " << humanBytes(double(db.compressedBytes())) << " of "
        << humanBytes(double(db.sourceBytes())) << " (" << std::round(ratio * 10) / 10
        << ":1), built in " << std::round(db.buildInfo().buildSeconds * 10) / 10 << " s\n";
    for (int i = 0; i < db.materialCount(); ++i) {
        const auto& m = db.material(i);
        out << "  " << m.name << "  " << m.width << "x" << m.height << "  rel. RMSE "
            << std::round(m.relativeRmse * 10000) / 100 << " %  traits";
        for (float s : m.traits) out << " " << std::round(s * 1000) / 1000;
        out << (db.heightfield(i) ? "  (height)" : "") << "\n";
    }
}

void readCommon(ArgReader& r, std::string& output, DatabaseBuildOptions* options) {
    std::string v;
    if (r.option("-o", v) || r.option("--output", v)) output = v;
    else if (r.option("--threads", v)) setThreadCount(int(parseIntOption("--threads", v, 1, 256)));
    else if (options && r.option("--clusters", v))
        options->clusters = int(parseIntOption("--clusters", v, 1, 65535));
    else if (options && r.option("--components", v))
        options->components = int(parseIntOption("--components", v, 0, 64));
    else if (options && r.option("--eigen-images", v))
        options->eigenImages = int(parseIntOption("--eigen-images", v, 1, 1024));
    else if (options && r.option("--refine", v))
        options->refineIterations = int(parseIntOption("--refine", v, 0, 16));
    else throw UsageError("unknown option '" + r.peek() + "'");
}

int runBuild(ArgReader& r) {
    const std::string manifestPath = needArg(r, "MANIFEST.json");
    DatabaseManifest man = readDatabaseManifest(manifestPath);
    std::string output;
    DatabaseBuildOptions opt = man.options;
    while (!r.atEnd()) {
        if (!r.nextIsOption()) throw UsageError("unexpected argument '" + r.peek() + "'");
        readCommon(r, output, &opt);
    }
    if (output.empty()) throw UsageError("missing -o DB.mgdb");
    man.options = opt;
    const std::filesystem::path parent = std::filesystem::path(output).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    const auto sources = loadManifestMaterials(man);
    BtfDatabase db = buildBtfDatabase(sources, man.traits, opt, nullptr, stderrProgress("build"));
    BtfDatabase::Tables t = db.copyTables();
    t.build.inputsHash = hashManifestInputs(man);
    BtfDatabase final(std::move(t));
    final.write(output);
    printSummary(final, std::cout);
    return kExitOk;
}

void writeMaterials(const std::vector<DatabaseMaterialSource>& sources,
                    const std::filesystem::path& dir) {
    std::filesystem::create_directories(dir);
    Json mats = Json::array();
    for (const auto& s : sources) {
        writeMgbtf(dir / (s.name + ".mgbtf"), *s.btf);
        writeImageFile(s.height, (dir / (s.name + "_height.exr")).string());
        Json traits = Json::object();
        for (size_t i = 0; i < s.traits.size(); ++i)
            traits.set(leatherTraitNames()[i], double(s.traits[i]));
        mats.push(Json::object()
                      .set("name", s.name)
                      .set("file", s.name + ".mgbtf")
                      .set("height", s.name + "_height.exr")
                      .set("traits", std::move(traits)));
    }
    Json traitList = Json::array();
    for (const auto& t : leatherTraitNames()) traitList.push(t);
    const auto o = leatherDemoBuildOptions();
    Json root = Json::object();
    root.set("traits", std::move(traitList));
    root.set("materials", std::move(mats));
    root.set("options", Json::object()
                            .set("eigen_images", o.eigenImages)
                            .set("clusters", o.clusters)
                            .set("components", o.components)
                            .set("refine_iterations", o.refineIterations));
    writeFileAtomic(dir / "manifest.json", root.dump() + "\n");
}

int runDemo(ArgReader& r) {
    std::string output, materialsDir, sampling = "bonn81", v;
    int size = 64;
    float grainScale = 1.0f;
    bool force = false;
    while (!r.atEnd()) {
        if (!r.nextIsOption()) throw UsageError("unexpected argument '" + r.peek() + "'");
        if (r.option("--size", v)) size = int(parseIntOption("--size", v, 16, 1024));
        else if (r.option("--sampling", v)) sampling = v;
        else if (r.option("--materials", v)) materialsDir = v;
        else if (r.option("--grain-scale", v))
            grainScale = parseFloatOption("--grain-scale", v, 0.01f, 16.0f);
        else if (r.flag("--force")) force = true;
        else readCommon(r, output, nullptr);
    }
    if (output.empty()) throw UsageError("missing -o DB.mgdb");
    const DatabaseBuildOptions opt = leatherDemoBuildOptions();
    const std::string hash = leatherDemoInputsHash(size, sampling, opt, grainScale);
    if (!force && materialsDir.empty() && std::filesystem::exists(output)) {
        try {
            auto existing = BtfDatabase::open(output);
            if (existing->buildInfo().inputsHash == hash) {
                std::cerr << "db demo: '" << output << "' is up to date (inputs " << hash
                          << "), skipped\n";
                return kExitOk;
            }
        } catch (const Error& e) {
            printWarning(std::string("rebuilding: ") + e.what());
        }
    }
    // The output's folder first: a minutes-long build must not fail at the end for want of it.
    const std::filesystem::path parent = std::filesystem::path(output).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    std::vector<DatabaseMaterialSource> sources;
    const BtfDatabase db = buildLeatherDemoDatabase(size, sampling, nullptr,
                                                    stderrProgress("demo"), &sources, grainScale);
    if (!materialsDir.empty()) writeMaterials(sources, materialsDir);
    db.write(output);
    printSummary(db, std::cout);
    return kExitOk;
}

int runInfo(ArgReader& r) {
    const std::string path = needArg(r, "DB.mgdb");
    bool json = false;
    while (!r.atEnd()) {
        if (r.flag("--json")) json = true;
        else throw UsageError("unexpected argument '" + r.peek() + "'");
    }
    auto db = BtfDatabase::open(path);
    if (!json) {
        printSummary(*db, std::cout);
        return kExitOk;
    }
    Json root = Json::object();
    root.set("format", "mgdb").set("version", int(kMgdbVersion));
    Json traits = Json::array();
    for (const auto& t : db->traitNames()) traits.push(t);
    root.set("traits", std::move(traits));
    root.set("lights", db->lights().directions.size()).set("views", db->views().directions.size());
    root.set("clusters", db->clusterCount()).set("components", db->componentCount());
    root.set("eigen_images", db->buildInfo().eigenImages);
    root.set("compressed_bytes", size_t(db->compressedBytes()));
    root.set("source_bytes", size_t(db->sourceBytes()));
    root.set("compression_ratio", double(db->sourceBytes()) / double(db->compressedBytes()));
    root.set("inputs_hash", db->buildInfo().inputsHash);
    Json mats = Json::array();
    for (int i = 0; i < db->materialCount(); ++i) {
        const auto& m = db->material(i);
        Json scores = Json::object();
        for (size_t k = 0; k < m.traits.size(); ++k)
            scores.set(db->traitNames()[k], double(m.traits[k]));
        mats.push(Json::object()
                      .set("name", m.name)
                      .set("width", m.width)
                      .set("height", m.height)
                      .set("relative_rmse", m.relativeRmse)
                      .set("has_heightfield", db->heightfield(i) != nullptr)
                      .set("traits", std::move(scores)));
    }
    root.set("materials", std::move(mats));
    std::cout << root.dump() << "\n";
    return kExitOk;
}

int runCompare(ArgReader& r) {
    const std::string manifestPath = needArg(r, "MANIFEST.json");
    DatabaseManifest man = readDatabaseManifest(manifestPath);
    std::vector<int> joint = {2, 4, 6, 8, 12, 16}, separate = {1, 2, 3, 4};
    DatabaseBuildOptions opt = man.options;
    std::string v, unused;
    while (!r.atEnd()) {
        if (r.option("--clusters", v)) joint = parseList("--clusters", v);
        else if (r.option("--separate-clusters", v)) separate = parseList("--separate-clusters", v);
        else readCommon(r, unused, &opt);
    }
    const auto sources = loadManifestMaterials(man);
    std::cout << "| mode | clusters | compressed | ratio | rel. RMSE | build s |\n"
              << "|---|---|---|---|---|---|\n";
    auto row = [&](const char* mode, const std::string& k, uint64_t bytes, uint64_t src,
                   double err, double seconds) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "| %s | %s | %s | %.0f:1 | %.2f %% | %.1f |\n", mode,
                      k.c_str(), humanBytes(double(bytes)).c_str(), double(src) / double(bytes),
                      100.0 * err, seconds);
        std::cout << buf << std::flush;
    };
    for (int k : joint) {
        DatabaseBuildOptions o = opt;
        o.clusters = k;
        BtfDatabase db = buildBtfDatabase(sources, man.traits, o);
        ReconstructionError e;
        for (int i = 0; i < db.materialCount(); ++i) {
            auto ei = databaseReconstructionError(db, i, *sources[size_t(i)].btf);
            e.squaredError += ei.squaredError;
            e.squaredReference += ei.squaredReference;
        }
        row("joint", std::to_string(k), db.compressedBytes(), db.sourceBytes(), e.relative(),
            db.buildInfo().buildSeconds);
    }
    for (int k : separate) {
        DatabaseBuildOptions o = opt;
        o.clusters = k;
        uint64_t bytes = 0, src = 0;
        double seconds = 0;
        ReconstructionError e;
        for (size_t i = 0; i < sources.size(); ++i) {
            BtfDatabase db = buildBtfDatabase({sources[i]}, man.traits, o);
            auto ei = databaseReconstructionError(db, 0, *sources[i].btf);
            e.squaredError += ei.squaredError;
            e.squaredReference += ei.squaredReference;
            bytes += db.compressedBytes();
            src += db.sourceBytes();
            seconds += db.buildInfo().buildSeconds;
        }
        row("separate", std::to_string(k) + " per material", bytes, src, e.relative(), seconds);
    }
    return kExitOk;
}

// The crack pattern of `db strip` when no target is given: a natural-grain recipe with its
// own seed (not one of the database's materials).
Image stripTarget(int size) {
    LeatherRecipe r = leatherRecipes()[0];
    r.seed = 7;
    r.sites = std::max(8, 48 * size * size / (96 * 96));
    r.grainDepth = 1.2f;
    return leatherHeightfield(r, size);
}

int runStrip(ArgReader& r) {
    const std::string path = needArg(r, "DB.mgdb");
    std::string output, trait, targetPath, v;
    int size = 128, steps = 5;
    float kernelWidth = 0.25f, threshold = 0.05f, exposure = 0.0f;
    BtfRenderDirections dirs;
    dirs.lightTheta = 45.0f;
    dirs.lightPhi = 135.0f;
    while (!r.atEnd()) {
        if (!r.nextIsOption()) throw UsageError("unexpected argument '" + r.peek() + "'");
        if (r.option("--trait", v)) trait = v;
        else if (r.option("--target", v)) targetPath = v;
        else if (r.option("--size", v)) size = int(parseIntOption("--size", v, 16, 2048));
        else if (r.option("--steps", v)) steps = int(parseIntOption("--steps", v, 2, 32));
        else if (r.option("--kernel-width", v))
            kernelWidth = parseFloatOption("--kernel-width", v, 0.001f, 10.0f);
        else if (r.option("--threshold", v))
            threshold = parseFloatOption("--threshold", v, 0.0f, 1.0f);
        else if (r.option("--light-theta", v))
            dirs.lightTheta = parseFloatOption("--light-theta", v, 0.0f, 90.0f);
        else if (r.option("--light-phi", v))
            dirs.lightPhi = parseFloatOption("--light-phi", v, -360.0f, 360.0f);
        else if (r.option("--view-theta", v))
            dirs.viewTheta = parseFloatOption("--view-theta", v, 0.0f, 90.0f);
        else if (r.option("--exposure", v))
            exposure = parseFloatOption("--exposure", v, -20.0f, 20.0f);
        else readCommon(r, output, nullptr);
    }
    if (output.empty()) throw UsageError("missing -o STRIP.png");
    if (trait.empty()) throw UsageError("missing --trait NAME");
    auto db = BtfDatabase::open(path);
    const auto& names = db->traitNames();
    const auto it = std::find(names.begin(), names.end(), trait);
    if (it == names.end()) {
        std::string list;
        for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
        throw UsageError("the database has no trait '" + trait + "' (it has " + list + ")");
    }
    const size_t axis = size_t(it - names.begin());
    Image target;
    if (targetPath.empty()) {
        target = stripTarget(size);
    } else {
        const Image file = readImageFile(targetPath);
        target = Image::single(file.width(), file.height());
        std::copy(file.channel(0), file.channel(0) + file.pixelCount(), target.channel(0));
    }

    BtfRenderSettings settings;
    settings.intensity = 3.14159265f;
    settings.exposure = exposure;
    constexpr int kSeparator = 2;
    const int w = target.width(), h = target.height();
    Image strip(steps * w + (steps - 1) * kSeparator, h, {"R", "G", "B"});
    for (int c = 0; c < 3; ++c) std::fill_n(strip.channel(c), strip.pixelCount(), 1.0f);
    std::cout << "| " << trait << " |";
    for (int i = 0; i < db->materialCount(); ++i) std::cout << " " << db->material(i).name << " |";
    std::cout << "\n|---|";
    for (int i = 0; i < db->materialCount(); ++i) std::cout << "---|";
    std::cout << "\n";
    for (int s = 0; s < steps; ++s) {
        std::vector<float> sliders(names.size(), 0.5f);
        sliders[axis] = float(s) / float(steps - 1);
        std::vector<float> weights;
        auto btf = blendDatabase(db, target, sliders, kernelWidth, threshold,
                                 DatabaseSynthesisParams{}, &weights);
        const Image cell = renderBtf(*btf, dirs, settings);
        for (int c = 0; c < 3; ++c)
            for (int y = 0; y < h; ++y)
                std::copy_n(cell.channel(c) + size_t(y) * w, w,
                            strip.channel(c) + size_t(y) * strip.width() + s * (w + kSeparator));
        char buf[32];
        std::snprintf(buf, sizeof buf, "| %.2f |", double(sliders[axis]));
        std::cout << buf;
        for (float x : weights) {
            std::snprintf(buf, sizeof buf, " %.3f |", double(x));
            std::cout << buf;
        }
        std::cout << "\n" << std::flush;
    }
    ImageWriteOptions wo;
    wo.depth = ImageWriteOptions::Depth::U8;
    wo.srgb = true;
    writeImageFile(strip, output, wo);
    std::cerr << "db strip: wrote " << output << "\n";
    return kExitOk;
}

int runDb(const std::vector<std::string>& args) {
    ArgReader r(args);
    if (r.atEnd()) throw UsageError("missing subcommand (build, demo, info, compare, strip)");
    const std::string sub = r.take();
    if (sub == "build") return runBuild(r);
    if (sub == "demo") return runDemo(r);
    if (sub == "info") return runInfo(r);
    if (sub == "compare") return runCompare(r);
    if (sub == "strip") return runStrip(r);
    throw UsageError("unknown subcommand '" + sub + "'");
}

}  // namespace

extern const Command kDbCommand;
const Command kDbCommand = {"db", "build, inspect and compare jointly compressed BTF databases",
                            kUsage, runDb};

}  // namespace mg::cli

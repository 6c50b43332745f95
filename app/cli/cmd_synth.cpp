// `mesograph-cli synth`: meso-structure constraint synthesis for scripts. Source BTF (any
// format loadBtf reads) + its heightfield (given, or reconstructed by photometric stereo) +
// a target heightfield → the synthesized BTF in the native format, optionally the coordinate
// map and a Bonn-named image set.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>

#include "cli_common.h"
#include "graph/hash.h"
#include "graph/parallel.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/btf_loader.h"
#include "nodes/btf/reconstruct.h"
#include "nodes/export/bonn_export.h"
#include "nodes/io/image_file.h"
#include "nodes/synthesis/synthesis_pipeline.h"
#include "nodes/synthesis/synthesized_btf.h"

namespace mg::cli {
namespace {

const char* const kUsage =
    R"(usage: mesograph-cli synth SOURCE_BTF TARGET_HEIGHT.exr -o OUT.mgbtf [options]

Constraint synthesis (docs/synthesis.md): for every texel of the target heightfield, a texel of
the source BTF whose meso-structure neighbourhood (height, normals, occlusion in the
appearance space) matches; writes the source BTF read through that coordinate map.

  SOURCE_BTF              any BTF mesograph-cli reads (.mgbtf, UBO2014 .btf, image folder)
  TARGET_HEIGHT.exr       the constraint: a heightfield (channel 0; .exr or .png), any size,
                          in the same height units as the source height
  -o, --output FILE       the synthesized BTF, native format (.mgbtf)

options:
  --source-height H.exr   the source's heightfield (channel 0, the BTF's size); default:
                          reconstructed from the BTF by photometric stereo + Frankot-Chellappa
                          (btf.reconstruct, heights in texels, mean zero)
  --coords COORDS.exr     also write the coordinate map: float EXR, channels u, v (source
                          texel of every target texel)
  --bonn DIR              also write the synthesized BTF as a Bonn-named image set into DIR
                          (must not exist or be empty)
  --bonn-encoding E       srgb8 (default), srgb16 or exr (linear half, unclamped)
  --seed N                synthesis seed (default 0); the same coordinates as a
                          synthesis.constraint node with seed N in a graph of seed 0
  --k N                   k-coherence set size, 1-16 (default 4)
  --passes N              correction passes per level, 0-8 (default 2)
  --window 3|5            appearance-space PCA neighbourhood (default 5)
  --neighbourhood M       compact (default, interactive), 3x3 or 5x5 (the paper's)
  --guidance G            0 (unconstrained) .. 1 (target only), default 0.8
  --target-scale S        multiply the target heights by S (default 1), e.g. to bring a
                          [0, 1] target to the texel heights of a reconstructed source
  --match-height          affinely map the target heights to the mean and standard deviation
                          of the source height (after --target-scale): for targets whose
                          units differ from the source's, e.g. a [0, 1] procedural target
                          and a reconstructed source (texels, mean zero)
  --feature-scale S       texels of height per heightfield unit for normals and occlusion
                          (default 1: right for reconstructed heights, which are in texels)
  --threads N             worker threads (default: all cores)

Prints the files written on stdout, progress and a summary on stderr. The source side of the
synthesis is cached on disk ($XDG_CACHE_HOME/mesograph/synthesis), so a second run with the
same source only repeats the synthesis.
Exit codes: 0 success, 1 synthesis or writing failed, 2 bad usage or bad input file.
)";

double parseNumber(std::string_view option, const std::string& text, double lo, double hi) {
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !(x >= lo && x <= hi)) {
        char range[64];
        std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
        throw UsageError(std::string(option) + " expects a number in " + range + ", got '" + text +
                         "'");
    }
    return x;
}

bool hasExtension(const std::string& path, const char* ext) {
    std::string e = std::filesystem::path(path).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e == ext;
}

Image readHeight(const std::string& path, const char* what) {
    if (!std::filesystem::exists(path))
        throw Error(std::string(what) + " '" + path + "' does not exist");
    Image image = readImageFile(path);
    if (image.channelCount() == 1) return image;
    Image one(image.width(), image.height(), {"height"});
    std::copy(image.channel(0), image.channel(0) + image.pixelCount(), one.channel(0));
    return one;
}

// Maps channel 0 of `image` affinely to the mean and standard deviation of channel 0 of `ref`
// (a flat image only moves to the mean).
void matchMeanAndDeviation(Image& image, const Image& ref) {
    auto moments = [](const Image& img) {
        double sum = 0.0, sq = 0.0;
        const float* p = img.channel(0);
        for (size_t i = 0; i < img.pixelCount(); ++i) sum += p[i], sq += double(p[i]) * p[i];
        const double n = double(img.pixelCount()), mean = sum / n;
        return std::pair{mean, std::sqrt(std::max(0.0, sq / n - mean * mean))};
    };
    const auto [mean, dev] = moments(image);
    const auto [refMean, refDev] = moments(ref);
    const double gain = dev > 0.0 ? refDev / dev : 0.0;
    float* p = image.channel(0);
    for (size_t i = 0; i < image.pixelCount(); ++i) p[i] = float(refMean + (p[i] - mean) * gain);
}

// Progress on stderr in whole percent, one line redrawn; callable from any thread.
class ProgressLine {
public:
    explicit ProgressLine(std::string label) : label_(std::move(label)) {}
    void operator()(float f) {
        std::lock_guard lock(mutex_);
        const int percent = int(std::clamp(f, 0.0f, 1.0f) * 100.0f);
        if (percent <= last_) return;
        last_ = percent;
        std::cerr << "\r" << label_ << " " << percent << "%" << std::flush;
    }
    void done() {
        if (last_ >= 0) std::cerr << "\r" << label_ << " done\n";
    }

private:
    std::string label_;
    std::mutex mutex_;
    int last_ = -1;
};

double secondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

const char* originName(SynthesisCacheOrigin o) {
    switch (o) {
        case SynthesisCacheOrigin::Memory:
            return "memory cache";
        case SynthesisCacheOrigin::Disk:
            return "disk cache";
        case SynthesisCacheOrigin::Built:
            return "built";
    }
    return "?";
}

int runSynth(const std::vector<std::string>& args) {
    ArgReader r(args);
    std::string sourceFile, targetFile, out, sourceHeightFile, coordsFile, bonnDir;
    BonnEncoding bonnEncoding = BonnEncoding::Srgb8;
    ConstraintSynthesisOptions o;
    double targetScale = 1.0;
    bool matchHeight = false;
    long long seed = 0;
    std::vector<std::string> positional;
    std::string v;
    while (!r.atEnd()) {
        if (r.option("-o", v) || r.option("--output", v))
            out = v;
        else if (r.option("--source-height", v))
            sourceHeightFile = v;
        else if (r.option("--coords", v))
            coordsFile = v;
        else if (r.option("--bonn", v))
            bonnDir = v;
        else if (r.option("--bonn-encoding", v)) {
            if (v != "srgb8" && v != "srgb16" && v != "exr")
                throw UsageError("--bonn-encoding expects srgb8, srgb16 or exr, got '" + v + "'");
            bonnEncoding = bonnEncodingFromName(v);
        } else if (r.option("--seed", v)) {
            seed = parseIntOption("--seed", v, -(1LL << 62), 1LL << 62);
        } else if (r.option("--k", v))
            o.precompute.k = int(parseIntOption("--k", v, 1, 16));
        else if (r.option("--passes", v))
            o.synthesis.correctionPasses = int(parseIntOption("--passes", v, 0, 8));
        else if (r.option("--window", v)) {
            if (v != "3" && v != "5") throw UsageError("--window expects 3 or 5, got '" + v + "'");
            o.window = v == "3" ? 3 : 5;
        } else if (r.option("--neighbourhood", v) || r.option("--neighborhood", v)) {
            if (v == "compact")
                o.precompute.neighbourhood = SynthesisNeighbourhood::Compact;
            else if (v == "3x3")
                o.precompute.neighbourhood = SynthesisNeighbourhood::Window3;
            else if (v == "5x5")
                o.precompute.neighbourhood = SynthesisNeighbourhood::Window5;
            else
                throw UsageError("--neighbourhood expects compact, 3x3 or 5x5, got '" + v + "'");
        } else if (r.option("--guidance", v))
            o.synthesis.guidance = float(parseNumber("--guidance", v, 0.0, 1.0));
        else if (r.option("--target-scale", v))
            targetScale = parseNumber("--target-scale", v, -1000.0, 1000.0);
        else if (r.flag("--match-height"))
            matchHeight = true;
        else if (r.option("--feature-scale", v))
            o.features.scale = float(parseNumber("--feature-scale", v, 0.0, 1000.0));
        else if (r.option("--threads", v))
            setThreadCount(int(parseIntOption("--threads", v, 1, 1024)));
        else if (r.nextIsOption())
            throw UsageError("unknown option '" + r.peek() + "'");
        else
            positional.push_back(r.take());
    }
    if (positional.size() < 2) throw UsageError("missing SOURCE_BTF and TARGET_HEIGHT");
    if (positional.size() > 2) throw UsageError("unexpected argument '" + positional[2] + "'");
    // The seed a synthesis.constraint node with this `seed` gets in a graph of seed 0
    // (ComputeContext::seed), so the CLI reproduces a graph's coordinates.
    o.synthesis.seed = Hasher().add("seed").add(0LL).add(seed).value();
    sourceFile = positional[0];
    targetFile = positional[1];
    if (out.empty()) throw UsageError("-o OUT.mgbtf is required");
    if (!hasExtension(out, ".mgbtf"))
        throw UsageError("-o '" + out + "': the synthesized BTF is written as .mgbtf");
    if (!coordsFile.empty() && !hasExtension(coordsFile, ".exr"))
        throw UsageError("--coords '" + coordsFile +
                         "': the coordinate map is written as float EXR (.exr)");
    if (!bonnDir.empty() && std::filesystem::exists(bonnDir) &&
        !(std::filesystem::is_directory(bonnDir) && std::filesystem::is_empty(bonnDir)))
        throw UsageError("--bonn '" + bonnDir + "' exists and is not an empty folder");

    // Inputs: every problem here is a bad input file (exit 2, through main).
    const auto start = std::chrono::steady_clock::now();
    if (!std::filesystem::exists(sourceFile))
        throw Error("source BTF '" + sourceFile + "' does not exist");
    BtfLoadOptions load;
    ProgressLine loadProgress("synth: loading " + sourceFile);
    load.progress = [&](float f) { loadProgress(f); };
    const BtfPtr source = loadBtf(sourceFile, load);
    loadProgress.done();
    Image target = readHeight(targetFile, "target heightfield");
    if (targetScale != 1.0)
        for (float& h : target.pixels()) h = float(h * targetScale);

    Image sourceHeight;
    if (!sourceHeightFile.empty()) {
        sourceHeight = readHeight(sourceHeightFile, "--source-height");
        if (sourceHeight.width() != source->width() || sourceHeight.height() != source->height())
            throw Error("--source-height '" + sourceHeightFile + "' is " +
                        std::to_string(sourceHeight.width()) + "x" +
                        std::to_string(sourceHeight.height()) + " but the source BTF '" +
                        sourceFile + "' is " + std::to_string(source->width()) + "x" +
                        std::to_string(source->height()));
    }

    try {
        double reconstructSeconds = 0.0;
        if (sourceHeightFile.empty()) {
            const auto t = std::chrono::steady_clock::now();
            ProgressLine progress("synth: reconstructing the source heightfield");
            sourceHeight =
                reconstructMesostructure(*source, ReconstructParams{}, nullptr, [&](float f) {
                    progress(f);
                }).height;
            progress.done();
            reconstructSeconds = secondsSince(t);
        }

        if (matchHeight) matchMeanAndDeviation(target, sourceHeight);

        const auto t = std::chrono::steady_clock::now();
        ProgressLine progress("synth: synthesizing");
        ConstraintSynthesisOutput result = runConstraintSynthesis(
            sourceHeight, nullptr, target, nullptr, o, nullptr, [&](float f) { progress(f); });
        progress.done();
        const double synthSeconds = secondsSince(t);

        auto coords = std::make_shared<const CoordMap>(std::move(result.result.coords));
        const SynthesizedBtf view(coords, source);
        std::vector<std::string> written;
        writeMgbtf(out, view);
        written.push_back(out);
        if (!coordsFile.empty()) {
            Image uv(coords->width(), coords->height(), {"u", "v"});
            std::copy(coords->uPlane().begin(), coords->uPlane().end(), uv.channel(0));
            std::copy(coords->vPlane().begin(), coords->vPlane().end(), uv.channel(1));
            ImageWriteOptions options;
            options.depth = ImageWriteOptions::Depth::Float;
            writeImageFile(uv, coordsFile, options);
            written.push_back(coordsFile);
        }
        if (!bonnDir.empty()) {
            ProgressLine bonnProgress("synth: writing the image set " + bonnDir);
            const BonnExportResult b = exportBonnImageSet(view, bonnDir, bonnEncoding, nullptr,
                                                          [&](float f) { bonnProgress(f); });
            bonnProgress.done();
            written.push_back(bonnDir);
            if (b.clippedValues > 0)
                printWarning("--bonn: " + std::to_string(b.clippedValues) +
                             " values outside [0, 1] were clamped (use --bonn-encoding exr to "
                             "keep them)");
        }

        double errorSum = 0.0;
        const Image& err = result.result.guidanceError;
        for (size_t i = 0; i < err.pixelCount(); ++i) errorSum += err.channel(0)[i];
        char line[512];
        std::snprintf(line, sizeof line,
                      "synth: %dx%d target from a %dx%d source (%zu lights x %zu views), "
                      "%d levels, source side %s; reconstruction %.2f s, synthesis %.2f s, "
                      "total %.2f s (%d threads); mean guidance error %.4g\n",
                      coords->width(), coords->height(), source->width(), source->height(),
                      source->lights().directions.size(), source->views().directions.size(),
                      result.result.levelsUsed, originName(result.origin), reconstructSeconds,
                      synthSeconds, secondsSince(start), threadCount(),
                      err.pixelCount() ? errorSum / double(err.pixelCount()) : 0.0);
        std::cerr << line;
        for (const auto& f : written) std::cout << f << "\n";
    } catch (const Error& e) {
        printError(std::string("synth: ") + e.what());
        return kExitEvalFailed;
    }
    return kExitOk;
}

}  // namespace

extern const Command kSynthCommand;
const Command kSynthCommand{"synth", "constraint synthesis: source BTF + target heightfield -> BTF",
                            kUsage, runSynth};

}  // namespace mg::cli

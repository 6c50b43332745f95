// `mesograph-cli btf ...`: inspect, sample, slice, convert and synthesise BTF files.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "graph/parallel.h"
#include "nodes/btf/acquire.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/btf_loader.h"
#include "nodes/io/image_file.h"

namespace mg::cli {
namespace {

const char* const kUsage =
    R"(usage: mesograph-cli btf SUBCOMMAND ...

  btf info FILE [--json]
      what FILE holds: format, spatial size, light and view directions, channels
  btf sample FILE --texel X,Y --light THETA,PHI --view THETA,PHI
      the linear RGB value at texel (X, Y) (wraps), interpolated between the sampled
      directions (degrees; 3 light × 3 view barycentric weights); prints "R G B"
  btf slice FILE --light THETA,PHI --view THETA,PHI -o IMAGE.exr
      the whole spatial image (R, G, B) for one light/view pair
  btf convert IN OUT
      converts any supported BTF file to the native format (.mgbtf)
  btf acquire --height H.exr [--albedo A.exr] [--brdf lambert|ggx] [--roughness R]
              [--specular S] [--depth SCALE] [--sampling bonn81|small|FILE.json]
              [--no-shadows] [--interreflection] [--threads N] -o OUT.mgbtf
      renders a synthetic BTF from a heightfield (in texels of height × SCALE) and an
      optional albedo (RGB or grey, same size); defaults: ggx, roughness 0.4, specular 0.04,
      depth 1, albedo 0.8, sampling bonn81. Prints its wall time on stderr.

Values are radiance under unit irradiance with the light's cosine included (a white
Lambertian under a frontal light stores 1/pi). Formats: docs/formats.md, "BTF files".
)";


glm::vec3 parseDirection(std::string_view option, const std::string& text) {
    glm::dvec2 tp = parseNumberPair(option, text);
    if (tp.x < 0.0 || tp.x > 90.0)
        throw UsageError(std::string(option) + ": theta " + text + " outside [0, 90] degrees");
    return directionFromDegrees(tp.x, tp.y);
}

std::string needFile(ArgReader& r, const char* what) {
    if (r.atEnd() || r.nextIsOption()) throw UsageError(std::string("missing ") + what);
    return r.take();
}

void rejectExtra(ArgReader& r) {
    if (!r.atEnd()) throw UsageError("unexpected argument '" + r.peek() + "'");
}

Json directionsJson(const AngularSampling& s) {
    Json list = Json::array();
    for (const auto& d : s.directions) {
        glm::dvec2 deg = directionToDegrees(d);
        list.push(Json::array().push(std::round(deg.x * 1e4) / 1e4).push(std::round(deg.y * 1e4) / 1e4));
    }
    return list;
}

std::string ringSummary(const AngularSampling& s) {
    // "θ 0 (1), 15 (6), ..." grouping directions by polar angle rounded to 0.1°.
    std::vector<std::pair<double, int>> rings;
    for (const auto& d : s.directions) {
        double t = std::round(directionToDegrees(d).x * 10) / 10;
        auto it = std::find_if(rings.begin(), rings.end(), [&](auto& r) { return r.first == t; });
        if (it == rings.end()) rings.push_back({t, 1});
        else ++it->second;
    }
    std::sort(rings.begin(), rings.end());
    std::ostringstream out;
    out << "theta";
    for (size_t i = 0; i < rings.size(); ++i) out << (i ? ", " : " ") << rings[i].first << " (" << rings[i].second << ")";
    return out.str();
}

int runInfo(ArgReader& r) {
    std::string file = needFile(r, "FILE");
    bool json = false;
    while (!r.atEnd()) {
        if (r.flag("--json")) json = true;
        else throw UsageError("unexpected argument '" + r.peek() + "'");
    }
    const BtfSummary info = summarizeBtf(file);
    if (json) {
        Json out = Json::object();
        out.set("file", file)
            .set("format", info.format)
            .set("format_description", info.description)
            .set("width", info.width)
            .set("height", info.height)
            .set("channels", Json::array().push("R").push("G").push("B"))
            .set("storage", "half")
            .set("bytes", size_t(info.bytes))
            .set("light_count", info.lights.directions.size())
            .set("view_count", info.views.directions.size())
            .set("lights", directionsJson(info.lights))
            .set("views", directionsJson(info.views));
        std::cout << out.dump() << "\n";
    } else {
        std::cout << file << "\n"
                  << "  format    " << info.description << "\n"
                  << "  size      " << info.width << " x " << info.height << " texels\n"
                  << "  channels  R G B (linear, half storage)\n"
                  << "  lights    " << info.lights.directions.size() << ": " << ringSummary(info.lights) << "\n"
                  << "  views     " << info.views.directions.size() << ": " << ringSummary(info.views) << "\n"
                  << "  bytes     " << info.bytes << "\n";
    }
    return kExitOk;
}

int runSample(ArgReader& r) {
    std::string file = needFile(r, "FILE");
    std::optional<glm::dvec2> texel;
    std::optional<glm::vec3> light, view;
    std::string v;
    while (!r.atEnd()) {
        if (r.option("--texel", v)) texel = parseNumberPair("--texel", v);
        else if (r.option("--light", v)) light = parseDirection("--light", v);
        else if (r.option("--view", v)) view = parseDirection("--view", v);
        else throw UsageError("unexpected argument '" + r.peek() + "'");
    }
    if (!texel || !light || !view) throw UsageError("--texel, --light and --view are required");
    if (texel->x != std::floor(texel->x) || texel->y != std::floor(texel->y))
        throw UsageError("--texel expects integer coordinates X,Y");
    auto btf = loadBtf(file);
    BtfInterpolator interp(*btf);
    glm::vec3 c = interp.sample(int(texel->x), int(texel->y), *light, *view);
    char line[128];
    std::snprintf(line, sizeof line, "%.7g %.7g %.7g\n", c.x, c.y, c.z);
    std::cout << line;
    return kExitOk;
}

int runSlice(ArgReader& r) {
    std::string file = needFile(r, "FILE");
    std::optional<glm::vec3> light, view;
    std::string out, v;
    while (!r.atEnd()) {
        if (r.option("--light", v)) light = parseDirection("--light", v);
        else if (r.option("--view", v)) view = parseDirection("--view", v);
        else if (r.option("-o", v) || r.option("--output", v)) out = v;
        else throw UsageError("unexpected argument '" + r.peek() + "'");
    }
    if (!light || !view || out.empty()) throw UsageError("--light, --view and -o are required");
    imageFormatForPath(out);  // refuse an unknown extension before the work
    auto btf = loadBtf(file);
    writeImageFile(btfSlice(*btf, *light, *view), out);
    std::cerr << "wrote " << out << " (" << btf->width() << " x " << btf->height() << ")\n";
    return kExitOk;
}

int runConvert(ArgReader& r) {
    std::string in = needFile(r, "IN"), out = needFile(r, "OUT");
    rejectExtra(r);
    auto btf = loadBtf(in);
    writeMgbtf(out, *btf);
    std::cerr << "wrote " << out << "\n";
    return kExitOk;
}

int runAcquire(ArgReader& r) {
    std::string heightFile, albedoFile, out, v, sampling = "bonn81";
    AcquireParams p;
    auto number = [](std::string_view option, const std::string& text, double lo, double hi) {
        char* end = nullptr;
        double x = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !(x >= lo && x <= hi))
            throw UsageError(std::string(option) + " expects a number in [" + std::to_string(lo) +
                             ", " + std::to_string(hi) + "], got '" + text + "'");
        return float(x);
    };
    while (!r.atEnd()) {
        if (r.option("--height", v)) heightFile = v;
        else if (r.option("--albedo", v)) albedoFile = v;
        else if (r.option("--brdf", v)) {
            if (v == "lambert") p.brdf.model = BrdfModel::Lambert;
            else if (v == "ggx") p.brdf.model = BrdfModel::Ggx;
            else throw UsageError("--brdf expects lambert or ggx, got '" + v + "'");
        } else if (r.option("--roughness", v)) p.brdf.roughness = number("--roughness", v, 0, 1);
        else if (r.option("--specular", v)) p.brdf.specular = number("--specular", v, 0, 1);
        else if (r.option("--depth", v)) p.depth = number("--depth", v, 0, 1000);
        else if (r.option("--sampling", v)) sampling = v;
        else if (r.flag("--no-shadows")) p.shadows = false;
        else if (r.flag("--interreflection")) p.interreflection = true;
        else if (r.option("--threads", v)) setThreadCount(int(parseIntOption("--threads", v, 1, 1024)));
        else if (r.option("-o", v) || r.option("--output", v)) out = v;
        else throw UsageError("unexpected argument '" + r.peek() + "'");
    }
    if (heightFile.empty() || out.empty()) throw UsageError("--height and -o are required");
    AngularSampling directions = samplingByName(sampling);
    Image height = readImageFile(heightFile);
    std::optional<Image> albedo;
    if (!albedoFile.empty()) albedo = readImageFile(albedoFile);

    auto start = std::chrono::steady_clock::now();
    int lastTenth = -1;
    std::mutex progressMutex;
    BtfData btf = acquireBtf(height, albedo ? &*albedo : nullptr, p, directions, directions, nullptr,
                             [&](float f) {
                                 std::lock_guard lock(progressMutex);
                                 int tenth = int(f * 10);
                                 if (tenth > lastTenth) {
                                     lastTenth = tenth;
                                     std::cerr << "\racquire " << tenth * 10 << "%" << std::flush;
                                 }
                             });
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    writeMgbtf(out, btf);
    char line[256];
    std::snprintf(line, sizeof line,
                  "\racquired %d x %d texels at %zu lights x %zu views in %.2f s (%d threads); wrote %s\n",
                  btf.width(), btf.height(), directions.directions.size(),
                  directions.directions.size(), seconds, threadCount(), out.c_str());
    std::cerr << line;
    return kExitOk;
}

int runBtf(const std::vector<std::string>& args) {
    if (args.empty()) throw UsageError("missing subcommand (info, sample, slice, convert, acquire)");
    ArgReader r(std::vector<std::string>(args.begin() + 1, args.end()));
    const std::string& sub = args[0];
    if (sub == "info") return runInfo(r);
    if (sub == "sample") return runSample(r);
    if (sub == "slice") return runSlice(r);
    if (sub == "convert") return runConvert(r);
    if (sub == "acquire") return runAcquire(r);
    throw UsageError("unknown subcommand '" + sub + "' (info, sample, slice, convert, acquire)");
}

}  // namespace

extern const Command kBtfCommand;
const Command kBtfCommand{"btf", "inspect, sample, slice, convert and synthesise BTF files",
                          kUsage, runBtf};

}  // namespace mg::cli

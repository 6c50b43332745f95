#include "nodes/synthesis/transfer_experiment.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonParseError>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/edit/blur.h"
#include "nodes/edit/normalize.h"
#include "nodes/io/image_file.h"
#include "nodes/procedural/density.h"
#include "nodes/synthesis/baselines.h"

namespace mg {

const char* transferMethodName(TransferMethod m) {
    switch (m) {
        case TransferMethod::Full:
            return "full";
        case TransferMethod::HeightOnly:
            return "height_only";
        case TransferMethod::NormalMapping:
            return "normal_mapping";
        case TransferMethod::Unconstrained:
            return "unconstrained";
    }
    return "?";
}

const char* transferMethodLabel(TransferMethod m) {
    switch (m) {
        case TransferMethod::Full:
            return "full features";
        case TransferMethod::HeightOnly:
            return "height only";
        case TransferMethod::NormalMapping:
            return "average BRDF + normal map";
        case TransferMethod::Unconstrained:
            return "unconstrained";
    }
    return "?";
}

namespace {

constexpr TransferMethod kAllMethods[] = {TransferMethod::Full, TransferMethod::HeightOnly,
                                          TransferMethod::NormalMapping,
                                          TransferMethod::Unconstrained};

// θ rings 0/20/40/60/75° with 1/6/8/10/12 azimuths from φ = 0: 37 directions, a third of the
// Bonn set's 81 but with the same θ range, so that 37 × 37 acquisitions of 128² stay cheap.
AngularSampling experimentSampling() {
    AngularSampling s;
    const double thetas[] = {0, 20, 40, 60, 75};
    const int counts[] = {1, 6, 8, 10, 12};
    for (int r = 0; r < 5; ++r)
        for (int k = 0; k < counts[r]; ++k)
            s.directions.push_back(directionFromDegrees(thetas[r], 360.0 * k / counts[r]));
    return s;
}

std::vector<glm::vec3> degreesList(std::initializer_list<std::pair<double, double>> list) {
    std::vector<glm::vec3> out;
    for (auto [t, p] : list) out.push_back(directionFromDegrees(t, p));
    return out;
}

// Evenly spread indices of a sampling: at most `count` directions.
std::vector<glm::vec3> spreadSubset(const AngularSampling& s, int count) {
    const int n = int(s.directions.size());
    std::vector<glm::vec3> out;
    if (n <= count) return s.directions;
    for (int i = 0; i < count; ++i) out.push_back(s.directions[size_t(i) * (n - 1) / (count - 1)]);
    return out;
}

int sampledIndex(const AngularSampling& s, const glm::vec3& d) {
    const int i = nearestDirection(s, d);
    // Within 0.5°.
    return glm::dot(s.directions[i], d) > std::cos(0.5 * 3.14159265358979 / 180.0) ? i : -1;
}

std::string degreesText(const glm::vec3& d) {
    const glm::dvec2 a = directionToDegrees(d);
    char buf[64];
    std::snprintf(buf, sizeof buf, "(%.0f°, %.0f°)", a.x, a.y);
    return buf;
}

// ---------------------------------------------------------------- JSON configuration

class ConfigReader {
public:
    ConfigReader(std::string file, std::filesystem::path baseDir)
        : file_(std::move(file)), baseDir_(std::move(baseDir)) {}

    [[noreturn]] void fail(const std::string& path, const std::string& what) const {
        throw Error("experiment config '" + file_ + "': " + path + ": " + what);
    }

    void checkKeys(const QJsonObject& o, const std::string& path,
                   std::initializer_list<const char*> allowed) const {
        for (auto it = o.begin(); it != o.end(); ++it) {
            const std::string key = it.key().toStdString();
            if (std::none_of(allowed.begin(), allowed.end(),
                             [&](const char* a) { return key == a; })) {
                std::string list;
                for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
                fail(path + "." + key, "unknown key (expected one of: " + list + ")");
            }
        }
    }

    QJsonObject object(const QJsonValue& v, const std::string& path) const {
        if (!v.isObject()) fail(path, "expected an object");
        return v.toObject();
    }

    void number(const QJsonObject& o, const char* key, const std::string& path, double lo,
                double hi, float& out) const {
        double d = out;
        number(o, key, path, lo, hi, d);
        out = float(d);
    }
    void number(const QJsonObject& o, const char* key, const std::string& path, double lo,
                double hi, double& out) const {
        if (!o.contains(key)) return;
        const QJsonValue v = o[key];
        const std::string p = path + "." + key;
        if (!v.isDouble() || !std::isfinite(v.toDouble())) fail(p, "expected a number");
        const double d = v.toDouble();
        if (d < lo || d > hi)
            fail(p, "expected a number in [" + shortNumber(lo) + ", " + shortNumber(hi) +
                        "], got " + shortNumber(d));
        out = d;
    }
    template <typename Int>
    void integer(const QJsonObject& o, const char* key, const std::string& path, long long lo,
                 long long hi, Int& out) const {
        if (!o.contains(key)) return;
        const QJsonValue v = o[key];
        const std::string p = path + "." + key;
        const double d = v.toDouble();
        if (!v.isDouble() || d != std::floor(d)) fail(p, "expected an integer");
        if (d < double(lo) || d > double(hi))
            fail(p, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                        "], got " + shortNumber(d));
        out = Int(d);
    }
    void boolean(const QJsonObject& o, const char* key, const std::string& path, bool& out) const {
        if (!o.contains(key)) return;
        if (!o[key].isBool()) fail(path + "." + key, "expected true or false");
        out = o[key].toBool();
    }
    std::string string(const QJsonValue& v, const std::string& path) const {
        if (!v.isString() || v.toString().isEmpty()) fail(path, "expected a non-empty string");
        return v.toString().toStdString();
    }
    glm::vec3 colour(const QJsonValue& v, const std::string& path) const {
        const QJsonArray a = v.toArray();
        if (!v.isArray() || a.size() != 3) fail(path, "expected [r, g, b]");
        glm::vec3 c;
        for (int i = 0; i < 3; ++i) {
            if (!a[i].isDouble() || !(a[i].toDouble() >= 0.0 && a[i].toDouble() <= 1.0))
                fail(path + "[" + std::to_string(i) + "]", "expected a number in [0, 1]");
            c[i] = float(a[i].toDouble());
        }
        return c;
    }
    glm::vec3 direction(const QJsonValue& v, const std::string& path) const {
        const QJsonArray a = v.toArray();
        if (!v.isArray() || a.size() != 2 || !a[0].isDouble() || !a[1].isDouble())
            fail(path, "expected [theta, phi] in degrees");
        const double t = a[0].toDouble(), p = a[1].toDouble();
        if (!(t >= 0.0 && t < 90.0) || !std::isfinite(p))
            fail(path, "theta must lie in [0, 90) degrees, got " + shortNumber(t));
        return directionFromDegrees(t, p);
    }
    std::vector<glm::vec3> directions(const QJsonValue& v, const std::string& path) const {
        if (!v.isArray() || v.toArray().isEmpty())
            fail(path, "expected a non-empty list of [theta, phi] pairs");
        std::vector<glm::vec3> out;
        const QJsonArray a = v.toArray();
        for (qsizetype i = 0; i < a.size(); ++i)
            out.push_back(direction(a[i], path + "[" + std::to_string(i) + "]"));
        return out;
    }
    AngularSampling sampling(const QJsonValue& v, const std::string& path) const {
        AngularSampling s;
        if (v.isString()) {
            const std::string name = v.toString().toStdString();
            if (name == "default") return experimentSampling();
            if (name == "bonn81" || name == "small") return samplingByName(name);
            std::filesystem::path p(name);
            if (p.is_relative()) p = baseDir_ / p;
            try {
                s = samplingFromJsonFile(p);
            } catch (const Error& e) {
                fail(path, e.what());
            }
        } else if (v.isArray()) {
            s.directions = directions(v, path);
        } else {
            fail(path,
                 "expected \"default\", \"small\", \"bonn81\", a sampling file or a list "
                 "of [theta, phi] pairs");
        }
        try {
            validateSampling(s, "sampling");
        } catch (const Error& e) {
            fail(path, e.what());
        }
        return s;
    }

    void pattern(const QJsonObject& o, const std::string& path, TransferPattern& p) const {
        checkKeys(
            o, path,
            {"seed", "count", "length", "length_variation", "orientation", "orientation_spread",
             "regularity", "vertices", "spottiness", "density_scale", "density_seed", "crack_width",
             "depth", "depth_variation", "sharpness", "bulge", "blur"});
        integer(o, "seed", path, 0, (1LL << 53), p.seed);
        integer(o, "count", path, 1, 20000, p.sites.count);
        number(o, "length", path, 0.0, 0.5, p.sites.length);
        number(o, "length_variation", path, 0.0, 1.0, p.sites.lengthVariation);
        number(o, "orientation", path, -360.0, 360.0, p.sites.orientationDeg);
        number(o, "orientation_spread", path, 0.0, 90.0, p.sites.orientationSpreadDeg);
        number(o, "regularity", path, 0.0, 1.0, p.sites.regularity);
        integer(o, "vertices", path, 1, 64, p.sites.vertices);
        number(o, "spottiness", path, 0.0, 1.0, p.spottiness);
        integer(o, "density_scale", path, 1, 64, p.densityScale);
        integer(o, "density_seed", path, 0, (1LL << 53), p.densitySeed);
        number(o, "crack_width", path, 0.0, 2.0, p.crack.crackWidth);
        number(o, "depth", path, 0.0, 100.0, p.crack.depth);
        number(o, "depth_variation", path, 0.0, 1.0, p.crack.depthVariation);
        number(o, "sharpness", path, 0.0, 1.0, p.crack.sharpness);
        number(o, "bulge", path, 0.0, 100.0, p.crack.bulge);
        number(o, "blur", path, 0.0, 16.0, p.blur);
    }

    TransferMaterial material(const QJsonObject& o, const std::string& path) const {
        checkKeys(o, path,
                  {"name", "brdf", "roughness", "specular", "albedo", "crack_albedo", "depth",
                   "shadows", "interreflection"});
        TransferMaterial m;
        m.name = string(o["name"], path + ".name");
        for (char c : m.name)
            if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'))
                fail(path + ".name", "use letters, digits, '-' and '_' only (it names files)");
        m.acquire.depth = 4.0f;
        if (o.contains("brdf")) {
            const std::string b = string(o["brdf"], path + ".brdf");
            if (b == "lambert")
                m.acquire.brdf.model = BrdfModel::Lambert;
            else if (b == "ggx")
                m.acquire.brdf.model = BrdfModel::Ggx;
            else
                fail(path + ".brdf", "expected \"lambert\" or \"ggx\", got \"" + b + "\"");
        }
        number(o, "roughness", path, 0.01, 1.0, m.acquire.brdf.roughness);
        number(o, "specular", path, 0.0, 1.0, m.acquire.brdf.specular);
        if (o.contains("albedo")) m.acquire.albedo = colour(o["albedo"], path + ".albedo");
        if (o.contains("crack_albedo"))
            m.crackAlbedo = colour(o["crack_albedo"], path + ".crack_albedo");
        number(o, "depth", path, 0.0, 64.0, m.acquire.depth);
        boolean(o, "shadows", path, m.acquire.shadows);
        boolean(o, "interreflection", path, m.acquire.interreflection);
        return m;
    }

    void synthesis(const QJsonObject& o, const std::string& path,
                   ConstraintSynthesisOptions& s) const {
        checkKeys(o, path,
                  {"height_weight", "normal_weight", "occlusion_weight", "window", "dims",
                   "neighbourhood", "k", "passes", "jitter", "guidance", "coherence", "seed",
                   "levels", "azimuths"});
        number(o, "height_weight", path, 0.0, 100.0, s.weights.height);
        number(o, "normal_weight", path, 0.0, 100.0, s.weights.normals);
        number(o, "occlusion_weight", path, 0.0, 100.0, s.weights.occlusion);
        integer(o, "window", path, 3, 5, s.window);
        if (s.window != 3 && s.window != 5) fail(path + ".window", "expected 3 or 5");
        integer(o, "dims", path, 1, 16, s.dims);
        if (o.contains("neighbourhood")) {
            const std::string n = string(o["neighbourhood"], path + ".neighbourhood");
            if (n == "compact")
                s.precompute.neighbourhood = SynthesisNeighbourhood::Compact;
            else if (n == "3x3")
                s.precompute.neighbourhood = SynthesisNeighbourhood::Window3;
            else if (n == "5x5")
                s.precompute.neighbourhood = SynthesisNeighbourhood::Window5;
            else
                fail(path + ".neighbourhood", "expected \"compact\", \"3x3\" or \"5x5\"");
        }
        integer(o, "k", path, 1, 16, s.precompute.k);
        integer(o, "passes", path, 0, 8, s.synthesis.correctionPasses);
        number(o, "jitter", path, 0.0, 1.0, s.synthesis.jitter);
        number(o, "guidance", path, 0.0, 1.0, s.synthesis.guidance);
        number(o, "coherence", path, 0.0, 10.0, s.synthesis.coherence);
        integer(o, "seed", path, 0, (1LL << 53), s.synthesis.seed);
        integer(o, "levels", path, 0, 16, s.synthesis.levels);
        integer(o, "azimuths", path, 4, 256, s.features.azimuths);
    }

private:
    static std::string shortNumber(double d) {
        std::ostringstream s;
        s << d;
        return s.str();
    }
    std::string file_;
    std::filesystem::path baseDir_;
};

// ---------------------------------------------------------------- pictures

// Box mean over the wrapped window [−w/2, w − 1 − w/2]² of one plane.
void boxMean(const float* in, float* out, int width, int height, int w, std::vector<double>& tmp) {
    const int lo = -(w / 2), hi = w - 1 - w / 2;
    tmp.assign(size_t(width) * height, 0.0);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            double s = 0;
            for (int d = lo; d <= hi; ++d) s += in[size_t(y) * width + wrapIndex(x + d, width)];
            tmp[size_t(y) * width + x] = s;
        }
    const double inv = 1.0 / (double(w) * w);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            double s = 0;
            for (int d = lo; d <= hi; ++d) s += tmp[size_t(wrapIndex(y + d, height)) * width + x];
            out[size_t(y) * width + x] = float(s * inv);
        }
}

// Linear RGB → display: × exposure, clamped later by the PNG writer (sRGB encoded there).
Image exposed(const Image& img, float exposure, int scale) {
    Image out(img.width() * scale, img.height() * scale, {"R", "G", "B"});
    for (int c = 0; c < 3; ++c)
        for (int y = 0; y < out.height(); ++y)
            for (int x = 0; x < out.width(); ++x)
                out.at(x, y, c) = img.at(x / scale, y / scale, c) * exposure;
    return out;
}

// Exposure that maps the 99th percentile of the luminance of `img` to 0.85.
float exposureFor(const Image& img) {
    std::vector<float> lum(img.pixelCount());
    for (size_t i = 0; i < lum.size(); ++i)
        lum[i] =
            0.2126f * img.channel(0)[i] + 0.7152f * img.channel(1)[i] + 0.0722f * img.channel(2)[i];
    const size_t k = std::min(lum.size() - 1, size_t(0.99 * double(lum.size())));
    std::nth_element(lum.begin(), lum.begin() + k, lum.end());
    return lum[k] > 1e-6f ? 0.85f / lum[k] : 1.0f;
}

// Tiles (all the same size) in a grid with `gap` texels of background between them.
Image montage(const std::vector<std::vector<Image>>& rows, int gap, float background) {
    const int tw = rows[0][0].width(), th = rows[0][0].height();
    const int cols = int(rows[0].size()), nrows = int(rows.size());
    const int channels = rows[0][0].channelCount();
    Image out(cols * tw + (cols - 1) * gap, nrows * th + (nrows - 1) * gap,
              rows[0][0].channelNames(), background);
    for (int r = 0; r < nrows; ++r)
        for (int c = 0; c < cols; ++c)
            for (int ch = 0; ch < channels; ++ch)
                for (int y = 0; y < th; ++y)
                    for (int x = 0; x < tw; ++x)
                        out.at(c * (tw + gap) + x, r * (th + gap) + y, ch) =
                            rows[r][c].at(x, y, ch);
    return out;
}

Image albedoImage(const TransferMaterial& m, const Image& mask) {
    const glm::vec3 cell = m.acquire.albedo;
    const glm::vec3 crack = m.crackAlbedo.x < 0.0f ? cell : m.crackAlbedo;
    Image a(mask.width(), mask.height(), {"R", "G", "B"});
    for (size_t i = 0; i < mask.pixelCount(); ++i) {
        const float t = std::clamp(mask.channel(0)[i], 0.0f, 1.0f);
        for (int c = 0; c < 3; ++c) a.channel(c)[i] = cell[c] + t * (crack[c] - cell[c]);
    }
    return a;
}

std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

}  // namespace

// ---------------------------------------------------------------- configuration

TransferConfig defaultTransferConfig() {
    TransferConfig c;
    c.resolution = 128;
    c.sampling = experimentSampling();
    c.evalLights = degreesList(
        {{0, 0}, {20, 120}, {40, 45}, {40, 225}, {60, 0}, {60, 144}, {60, 252}, {75, 300}});
    c.evalViews = degreesList({{0, 0}, {20, 240}, {40, 90}, {60, 216}, {75, 30}});
    c.pictureLights = degreesList({{20, 120}, {60, 0}, {75, 300}});
    c.pictureView = directionFromDegrees(40, 90);

    TransferPattern& a = c.source;
    a.seed = 11;
    a.sites.count = 50;
    a.sites.length = 0.06f;
    a.sites.lengthVariation = 0.4f;
    a.sites.orientationDeg = 0.0f;
    a.sites.orientationSpreadDeg = 90.0f;
    a.sites.regularity = 0.5f;
    a.sites.vertices = 4;
    a.crack.crackWidth = 0.2f;
    a.crack.depth = 2.0f;
    a.crack.depthVariation = 0.6f;
    a.blur = 0.8f;

    TransferPattern& b = c.target;
    b = a;
    b.seed = 23;
    b.sites.count = 80;
    b.sites.length = 0.08f;
    b.sites.orientationDeg = 35.0f;
    b.sites.orientationSpreadDeg = 25.0f;
    b.sites.regularity = 0.6f;
    b.spottiness = 0.5f;
    b.densitySeed = 5;

    TransferMaterial matte;
    matte.name = "matte";
    matte.acquire.brdf.model = BrdfModel::Lambert;
    matte.acquire.albedo = {0.60f, 0.42f, 0.30f};
    matte.crackAlbedo = {0.32f, 0.20f, 0.13f};
    matte.acquire.depth = 4.0f;

    TransferMaterial glossy;
    glossy.name = "glossy";
    glossy.acquire.brdf = {BrdfModel::Ggx, 0.25f, 0.06f, glm::vec3(1.0f)};
    glossy.acquire.albedo = {0.10f, 0.08f, 0.07f};
    glossy.acquire.depth = 4.0f;

    TransferMaterial deep;
    deep.name = "deep-cracked";
    deep.acquire.brdf = {BrdfModel::Ggx, 0.45f, 0.04f, glm::vec3(1.0f)};
    deep.acquire.albedo = {0.55f, 0.40f, 0.28f};
    deep.crackAlbedo = {0.22f, 0.13f, 0.08f};
    deep.acquire.depth = 12.0f;

    c.materials = {matte, glossy, deep};
    c.methods.assign(std::begin(kAllMethods), std::end(kAllMethods));
    c.synthesis.features.azimuths = 16;
    return c;
}

TransferConfig parseTransferConfig(const std::string& json, const std::string& fileName) {
    const ConfigReader r(fileName, std::filesystem::path(fileName).parent_path());
    QJsonParseError err{};
    const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(json), &err);
    if (err.error != QJsonParseError::NoError)
        throw Error("experiment config '" + fileName + "': " + err.errorString().toStdString() +
                    " at offset " + std::to_string(err.offset));
    if (!doc.isObject()) r.fail("$", "expected a JSON object");
    const QJsonObject root = doc.object();
    r.checkKeys(
        root, "$",
        {"resolution", "sampling", "eval_lights", "eval_views", "picture_lights", "picture_view",
         "picture_scale", "stats_window", "source", "target", "materials", "methods", "synthesis"});
    TransferConfig c = defaultTransferConfig();
    r.integer(root, "resolution", "$", 16, 1024, c.resolution);
    const bool ownSampling = root.contains("sampling");
    if (ownSampling) c.sampling = r.sampling(root["sampling"], "$.sampling");
    if (root.contains("eval_lights"))
        c.evalLights = r.directions(root["eval_lights"], "$.eval_lights");
    else if (ownSampling)
        c.evalLights = spreadSubset(c.sampling, 8);
    if (root.contains("eval_views"))
        c.evalViews = r.directions(root["eval_views"], "$.eval_views");
    else if (ownSampling)
        c.evalViews = spreadSubset(c.sampling, 5);
    const bool ownEval = root.contains("eval_lights") || ownSampling;
    if (root.contains("picture_lights"))
        c.pictureLights = r.directions(root["picture_lights"], "$.picture_lights");
    else if (ownEval)
        c.pictureLights = spreadSubset(AngularSampling{c.evalLights}, 3);
    if (root.contains("picture_view"))
        c.pictureView = r.direction(root["picture_view"], "$.picture_view");
    else if (root.contains("eval_views") || ownSampling)
        c.pictureView = c.evalViews[c.evalViews.size() / 2];
    r.integer(root, "picture_scale", "$", 1, 8, c.pictureScale);
    r.integer(root, "stats_window", "$", 2, 64, c.statsWindow);
    if (root.contains("source"))
        r.pattern(r.object(root["source"], "$.source"), "$.source", c.source);
    if (root.contains("target"))
        r.pattern(r.object(root["target"], "$.target"), "$.target", c.target);
    if (root.contains("materials")) {
        const QJsonValue v = root["materials"];
        if (!v.isArray() || v.toArray().isEmpty())
            r.fail("$.materials", "expected a non-empty list of material objects");
        c.materials.clear();
        const QJsonArray a = v.toArray();
        std::set<std::string> names;
        for (qsizetype i = 0; i < a.size(); ++i) {
            const std::string p = "$.materials[" + std::to_string(i) + "]";
            c.materials.push_back(r.material(r.object(a[i], p), p));
            if (!names.insert(c.materials.back().name).second)
                r.fail(p + ".name", "duplicate material name '" + c.materials.back().name + "'");
        }
    }
    if (root.contains("methods")) {
        const QJsonValue v = root["methods"];
        if (!v.isArray() || v.toArray().isEmpty())
            r.fail("$.methods", "expected a non-empty list of method names");
        c.methods.clear();
        const QJsonArray a = v.toArray();
        for (qsizetype i = 0; i < a.size(); ++i) {
            const std::string p = "$.methods[" + std::to_string(i) + "]";
            const std::string name = r.string(a[i], p);
            auto it = std::find_if(std::begin(kAllMethods), std::end(kAllMethods),
                                   [&](TransferMethod m) { return name == transferMethodName(m); });
            if (it == std::end(kAllMethods))
                r.fail(p, "unknown method '" + name +
                              "' (expected full, height_only, normal_mapping, unconstrained)");
            if (std::find(c.methods.begin(), c.methods.end(), *it) != c.methods.end())
                r.fail(p, "method '" + name + "' listed twice");
            c.methods.push_back(*it);
        }
    }
    if (root.contains("synthesis"))
        r.synthesis(r.object(root["synthesis"], "$.synthesis"), "$.synthesis", c.synthesis);
    try {
        validateTransferConfig(c);
    } catch (const Error& e) {
        throw Error("experiment config '" + fileName + "': " + e.what());
    }
    return c;
}

void validateTransferConfig(const TransferConfig& c) {
    if (c.resolution < 16 || c.resolution > 1024)
        throw Error("$.resolution: expected 16..1024, got " + std::to_string(c.resolution));
    validateSampling(c.sampling, "$.sampling");
    auto inSampling = [&](const std::vector<glm::vec3>& list, const char* what) {
        for (size_t i = 0; i < list.size(); ++i)
            if (sampledIndex(c.sampling, list[i]) < 0)
                throw Error(std::string(what) + "[" + std::to_string(i) +
                            "]: " + degreesText(list[i]) + " is not a direction of $.sampling");
    };
    if (c.evalLights.empty()) throw Error("$.eval_lights: empty");
    if (c.evalViews.empty()) throw Error("$.eval_views: empty");
    inSampling(c.evalLights, "$.eval_lights");
    inSampling(c.evalViews, "$.eval_views");
    for (size_t i = 0; i < c.pictureLights.size(); ++i)
        if (sampledIndex(AngularSampling{c.evalLights}, c.pictureLights[i]) < 0)
            throw Error("$.picture_lights[" + std::to_string(i) +
                        "]: " + degreesText(c.pictureLights[i]) + " is not one of $.eval_lights");
    if (sampledIndex(AngularSampling{c.evalViews}, c.pictureView) < 0)
        throw Error("$.picture_view: " + degreesText(c.pictureView) +
                    " is not one of $.eval_views");
    if (c.statsWindow < 2 || c.statsWindow > c.resolution)
        throw Error("$.stats_window: expected 2..resolution, got " + std::to_string(c.statsWindow));
    if (c.pictureScale < 1 || c.pictureScale > 8) throw Error("$.picture_scale: expected 1..8");
    if (c.materials.empty()) throw Error("$.materials: empty");
    if (c.methods.empty()) throw Error("$.methods: empty");
}

// ---------------------------------------------------------------- measures

double rmseBetween(const Image& a, const Image& b) {
    if (!a.sameShape(b)) throw Error("rmseBetween: images differ in size or channels");
    double s = 0;
    for (size_t i = 0; i < a.pixels().size(); ++i) {
        const double d = double(a.pixels()[i]) - double(b.pixels()[i]);
        s += d * d;
    }
    return std::sqrt(s / double(std::max<size_t>(1, a.pixels().size())));
}

double localStatsError(const Image& a, const Image& b, int window) {
    if (!a.sameShape(b)) throw Error("localStatsError: images differ in size or channels");
    if (window < 1) throw Error("localStatsError: window must be >= 1");
    const int w = a.width(), h = a.height();
    const size_t n = a.pixelCount();
    std::vector<float> sq(n), meanA(n), meanB(n), sqA(n), sqB(n);
    std::vector<double> tmp;
    double s = 0;
    for (int c = 0; c < a.channelCount(); ++c) {
        const float* pa = a.channel(c);
        const float* pb = b.channel(c);
        boxMean(pa, meanA.data(), w, h, window, tmp);
        boxMean(pb, meanB.data(), w, h, window, tmp);
        for (size_t i = 0; i < n; ++i) sq[i] = pa[i] * pa[i];
        boxMean(sq.data(), sqA.data(), w, h, window, tmp);
        for (size_t i = 0; i < n; ++i) sq[i] = pb[i] * pb[i];
        boxMean(sq.data(), sqB.data(), w, h, window, tmp);
        for (size_t i = 0; i < n; ++i) {
            const double sa =
                std::sqrt(std::max(0.0, double(sqA[i]) - double(meanA[i]) * meanA[i]));
            const double sb =
                std::sqrt(std::max(0.0, double(sqB[i]) - double(meanB[i]) * meanB[i]));
            const double dm = double(meanA[i]) - meanB[i], ds = sa - sb;
            s += dm * dm + ds * ds;
        }
    }
    return std::sqrt(s / double(std::max<size_t>(1, n * a.channelCount())));
}

Image btfIndexedSlice(const Btf& btf, int light, int view) {
    Image img(btf.width(), btf.height(), {"R", "G", "B"});
    parallelForRows(btf.height(), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < btf.width(); ++x) {
                const glm::vec3 c = btf.value(x, y, light, view);
                img.at(x, y, 0) = c.x, img.at(x, y, 1) = c.y, img.at(x, y, 2) = c.z;
            }
    });
    return img;
}

PatternMaps makeTransferPattern(const TransferPattern& p, int resolution,
                                const CancelToken* cancel) {
    Image density;
    if (p.spottiness > 0.0f) {
        PerlinDensityParams dp;
        dp.scale = p.densityScale;
        dp.randomness = p.spottiness;
        density = perlinDensity(resolution, resolution, dp, p.densitySeed, cancel);
    }
    const SiteSet sites =
        generatePolylineSites(p.sites, density.empty() ? nullptr : &density, p.seed, cancel);
    CrackParams cp = p.crack;
    cp.resolution = resolution;
    CrackMaps maps = computeVoronoiCracks(sites, cp, cancel);
    PatternMaps out;
    Image h = p.blur > 0.0f ? gaussianBlur(maps.height, p.blur, cancel) : std::move(maps.height);
    out.height = normalizeRange(h, 0.0f, 1.0f, cancel);
    out.height.setChannelName(0, "height");
    out.crackMask = std::move(maps.crackMask);
    return out;
}

// ---------------------------------------------------------------- the experiment

TransferResult runTransferExperiment(const TransferConfig& config,
                                     const std::filesystem::path& outDir,
                                     const std::function<void(const std::string&)>& log,
                                     const CancelToken* cancel) {
    validateTransferConfig(config);
    const auto start = std::chrono::steady_clock::now();
    auto say = [&](const std::string& m) {
        if (!log) return;
        const double t =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        log("[" + fixed(t, 1) + " s] " + m);
    };
    const bool write = !outDir.empty();
    if (write) {
        std::error_code ec;
        std::filesystem::create_directories(outDir, ec);
        if (ec) throw Error("cannot create '" + outDir.string() + "': " + ec.message());
    }
    const int res = config.resolution;
    say("patterns " + std::to_string(res) + "²");
    const PatternMaps a = makeTransferPattern(config.source, res, cancel);
    const PatternMaps b = makeTransferPattern(config.target, res, cancel);

    const AngularSampling evalLights{config.evalLights}, evalViews{config.evalViews};
    std::vector<std::pair<int, int>> srcPairs, gtPairs;  // (light, view) indices
    for (size_t v = 0; v < config.evalViews.size(); ++v)
        for (size_t l = 0; l < config.evalLights.size(); ++l) {
            srcPairs.push_back({sampledIndex(config.sampling, config.evalLights[l]),
                                sampledIndex(config.sampling, config.evalViews[v])});
            gtPairs.push_back({int(l), int(v)});
        }
    const int pictureView = sampledIndex(evalViews, config.pictureView);

    TransferResult result;
    std::vector<Image> heightTiles{a.height, b.height};
    for (const TransferMaterial& m : config.materials) {
        say(m.name + ": acquiring source (" + std::to_string(config.sampling.directions.size()) +
            "² directions) and ground truth (" + std::to_string(config.evalLights.size()) + " × " +
            std::to_string(config.evalViews.size()) + ")");
        const Image albedoA = albedoImage(m, a.crackMask), albedoB = albedoImage(m, b.crackMask);
        auto source = std::make_shared<const BtfData>(
            acquireBtf(a.height, &albedoA, m.acquire, config.sampling, config.sampling, cancel));
        const BtfData truth =
            acquireBtf(b.height, &albedoB, m.acquire, evalLights, evalViews, cancel);

        ConstraintSynthesisOptions options = config.synthesis;
        options.features.scale = m.acquire.depth;

        std::vector<Image> truthSlices(gtPairs.size());
        double truthSq = 0;
        for (size_t p = 0; p < gtPairs.size(); ++p) {
            truthSlices[p] = btfIndexedSlice(truth, gtPairs[p].first, gtPairs[p].second);
            const double r = rmseBetween(truthSlices[p], Image(res, res, {"R", "G", "B"}));
            truthSq += r * r;
        }
        const double truthRms = std::sqrt(truthSq / double(gtPairs.size()));
        result.groundTruthRms = truthRms;

        std::vector<std::vector<Image>> pictureRows(config.pictureLights.size());
        std::vector<float> exposures(config.pictureLights.size());
        for (size_t i = 0; i < config.pictureLights.size(); ++i) {
            const int l = sampledIndex(evalLights, config.pictureLights[i]);
            const Image gt = btfIndexedSlice(truth, l, pictureView);
            exposures[i] = exposureFor(gt);
            pictureRows[i].push_back(exposed(gt, exposures[i], config.pictureScale));
        }

        for (TransferMethod method : config.methods) {
            say(m.name + ": " + transferMethodLabel(method));
            BtfPtr btf;
            TransferRow row;
            row.material = m.name;
            row.method = method;
            std::optional<SynthesizedBaseline> synth;
            switch (method) {
                case TransferMethod::Full:
                    synth = fullFeatureSynthesis(source, a.height, b.height, options, cancel);
                    break;
                case TransferMethod::HeightOnly:
                    synth = heightOnlySynthesis(source, a.height, b.height, options, cancel);
                    break;
                case TransferMethod::Unconstrained:
                    synth = unconstrainedSynthesis(source, a.height, b.height, options, cancel);
                    break;
                case TransferMethod::NormalMapping:
                    btf = normalMappedBtf(*source, b.height, m.acquire.depth, cancel);
                    break;
            }
            if (synth) {
                btf = synth->btf;
                const auto& err = synth->synthesis.result.guidanceError.pixels();
                row.guidanceError =
                    std::accumulate(err.begin(), err.end(), 0.0) / double(err.size());
                if (&m == &config.materials.front())
                    heightTiles.push_back(lookupThroughCoords(a.height, synth->btf->coords()));
            }
            // Per pair (in parallel, combined in pair order): squared RMSE and local-stats error.
            std::vector<double> sqErr(gtPairs.size()), sqStats(gtPairs.size());
            parallelFor(
                0, int64_t(gtPairs.size()), 1,
                [&](int64_t p0, int64_t p1) {
                    for (int64_t p = p0; p < p1; ++p) {
                        const Image img =
                            btfIndexedSlice(*btf, srcPairs[p].first, srcPairs[p].second);
                        const double e = rmseBetween(img, truthSlices[p]);
                        const double s = localStatsError(img, truthSlices[p], config.statsWindow);
                        sqErr[p] = e * e;
                        sqStats[p] = s * s;
                    }
                },
                cancel);
            double se = 0, ss = 0;
            for (size_t p = 0; p < gtPairs.size(); ++p) se += sqErr[p], ss += sqStats[p];
            row.rmse = std::sqrt(se / double(gtPairs.size()));
            row.localStats = std::sqrt(ss / double(gtPairs.size()));
            row.relRmse = truthRms > 0 ? row.rmse / truthRms : 0.0;
            row.relLocalStats = truthRms > 0 ? row.localStats / truthRms : 0.0;
            result.rows.push_back(row);

            const int view = sampledIndex(config.sampling, config.pictureView);
            for (size_t i = 0; i < config.pictureLights.size(); ++i) {
                const int l = sampledIndex(config.sampling, config.pictureLights[i]);
                pictureRows[i].push_back(
                    exposed(btfIndexedSlice(*btf, l, view), exposures[i], config.pictureScale));
            }
        }
        if (write && !pictureRows.empty()) {
            ImageWriteOptions wo;
            wo.depth = ImageWriteOptions::Depth::U8;
            wo.srgb = true;
            writeImageFile(montage(pictureRows, 4, 1.0f),
                           (outDir / ("transfer_" + m.name + ".png")).string(), wo);
        }
    }
    if (write) {
        std::vector<Image> tiles;
        for (const Image& h : heightTiles) {
            Image t = Image::single(res * config.pictureScale, res * config.pictureScale, "Y");
            for (int y = 0; y < t.height(); ++y)
                for (int x = 0; x < t.width(); ++x)
                    t.at(x, y) = h.at(x / config.pictureScale, y / config.pictureScale);
            tiles.push_back(std::move(t));
        }
        ImageWriteOptions wo;
        wo.depth = ImageWriteOptions::Depth::U8;
        writeImageFile(montage({tiles}, 4, 1.0f), (outDir / "transfer_heights.png").string(), wo);
    }
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (write) {
        writeFileAtomic(outDir / "results.md", transferResultsMarkdown(config, result));
        std::string csv =
            "material,method,rmse,rel_rmse,local_stats,rel_local_stats,guidance_error\n";
        for (const TransferRow& r : result.rows)
            csv += r.material + "," + transferMethodName(r.method) + "," + fixed(r.rmse, 6) + "," +
                   fixed(r.relRmse, 6) + "," + fixed(r.localStats, 6) + "," +
                   fixed(r.relLocalStats, 6) + "," +
                   (r.guidanceError < 0 ? std::string() : fixed(r.guidanceError, 4)) + "\n";
        writeFileAtomic(outDir / "results.csv", csv);
    }
    say("done");
    return result;
}

std::string transferResultsMarkdown(const TransferConfig& c, const TransferResult& result) {
    std::ostringstream out;
    out << "# Transfer experiment\n\n"
        << c.resolution << "² source pattern A → target pattern B; source acquired with "
        << c.sampling.directions.size() << " × " << c.sampling.directions.size()
        << " directions; errors over all texels and " << c.evalLights.size() << " lights × "
        << c.evalViews.size() << " views = " << c.evalLights.size() * c.evalViews.size()
        << " pairs (linear RGB). Local stats: per pair and channel, mean and standard deviation "
           "over every wrapped "
        << c.statsWindow << "×" << c.statsWindow
        << " window, sqrt(mean((Δμ)² + (Δσ)²)). Relative values divide by the RMS of the "
           "ground truth.\n\n"
        << "| material | method | RMSE | rel. RMSE | local stats | rel. local stats | "
           "guidance error |\n"
        << "|---|---|---|---|---|---|---|\n";
    for (const TransferRow& r : result.rows)
        out << "| " << r.material << " | " << transferMethodLabel(r.method) << " | "
            << fixed(r.rmse, 4) << " | " << fixed(100 * r.relRmse, 1) << " % | "
            << fixed(r.localStats, 4) << " | " << fixed(100 * r.relLocalStats, 1) << " % | "
            << (r.guidanceError < 0 ? std::string("–") : fixed(r.guidanceError, 2)) << " |\n";
    out << "\nGuidance error: mean appearance-space distance ‖T(p) − E(S(p))‖ of the "
           "synthesis, in the space it synthesized in (height only: a 1-channel space, not "
           "comparable with the others; unconstrained: the full-feature space).\n"
        << "\nRun time " << fixed(result.seconds, 1) << " s.\n";
    return out.str();
}

}  // namespace mg

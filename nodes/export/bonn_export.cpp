#include "nodes/export/bonn_export.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <set>

#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/io/image_file.h"

namespace mg {

namespace {

glm::ivec2 integerAngles(const glm::vec3& dir) {
    const glm::dvec2 tp = directionToDegrees(dir);
    int theta = int(std::lround(tp.x)), phi = int(std::lround(tp.y)) % 360;
    if (theta == 0) phi = 0;  // the pole has no azimuth
    return {theta, phi};
}

}  // namespace

BonnEncoding bonnEncodingFromName(const std::string& name) {
    if (name == "srgb8") return BonnEncoding::Srgb8;
    if (name == "srgb16") return BonnEncoding::Srgb16;
    if (name == "exr") return BonnEncoding::LinearExr;
    throw Error("unknown Bonn image encoding '" + name + "' (srgb8, srgb16, exr)");
}

std::string bonnImageStem(const glm::vec3& light, const glm::vec3& view) {
    const glm::ivec2 l = integerAngles(light), v = integerAngles(view);
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "tl%03d pl%03d tv%03d pv%03d", l.x, l.y, v.x, v.y);
    return buffer;
}

std::string bonnViewFolder(const glm::vec3& view) {
    const glm::ivec2 v = integerAngles(view);
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "tv%03d_pv%03d", v.x, v.y);
    return buffer;
}

BonnExportResult exportBonnImageSet(const Btf& btf, const std::filesystem::path& dir,
                                    BonnEncoding encoding, const CancelToken* cancel,
                                    const ProgressFn& progress) {
    namespace fs = std::filesystem;
    const auto& lights = btf.lights().directions;
    const auto& views = btf.views().directions;
    for (const auto* sampling : {&lights, &views}) {
        std::set<std::pair<int, int>> seen;
        for (const auto& d : *sampling) {
            const glm::ivec2 a = integerAngles(d);
            if (!seen.insert({a.x, a.y}).second)
                throw Error(
                    "Bonn export: two sampled directions round to θ = " + std::to_string(a.x) +
                    "°, φ = " + std::to_string(a.y) + "° (file names hold integer degrees)");
        }
    }
    std::error_code ec;
    if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
        throw Error("Bonn export: " + dir.string() + " exists and is not an empty folder");
    const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
    fs::create_directories(parent, ec);
    const fs::path temp = parent / ("." + dir.filename().string() + ".partial");
    fs::remove_all(temp, ec);
    if (!fs::create_directories(temp, ec))
        throw Error("Bonn export: cannot create the folder " + temp.string());

    const char* extension = encoding == BonnEncoding::LinearExr ? ".exr" : ".png";
    ImageWriteOptions options;
    options.depth = encoding == BonnEncoding::Srgb8    ? ImageWriteOptions::Depth::U8
                    : encoding == BonnEncoding::Srgb16 ? ImageWriteOptions::Depth::U16
                                                       : ImageWriteOptions::Depth::Half;
    options.srgb = encoding != BonnEncoding::LinearExr;
    BonnExportResult result;
    std::atomic<size_t> clipped{0};
    const int nl = int(lights.size()), nv = int(views.size());
    try {
        for (int v = 0; v < nv; ++v) {
            const fs::path folder = temp / bonnViewFolder(views[size_t(v)]);
            fs::create_directories(folder, ec);
            if (ec) throw Error("Bonn export: cannot create the folder " + folder.string());
            parallelFor(
                0, nl, 1,
                [&](int64_t l0, int64_t l1) {
                    for (int64_t l = l0; l < l1; ++l) {
                        Image image(btf.width(), btf.height(), {"R", "G", "B"});
                        size_t outside = 0;
                        for (int y = 0; y < btf.height(); ++y)
                            for (int x = 0; x < btf.width(); ++x) {
                                const glm::vec3 c = btf.value(x, y, int(l), v);
                                for (int k = 0; k < 3; ++k) {
                                    image.at(x, y, k) = c[k];
                                    outside += (c[k] < 0.0f || c[k] > 1.0f) ? 1 : 0;
                                }
                            }
                        if (encoding != BonnEncoding::LinearExr) clipped += outside;
                        const std::string file =
                            (folder /
                             (bonnImageStem(lights[size_t(l)], views[size_t(v)]) + extension))
                                .string();
                        writeImageFile(image, file, options);
                    }
                },
                cancel);
            if (progress) progress(float(v + 1) / float(nv));
        }
        fs::rename(temp, dir, ec);
        if (ec) {  // an existing empty `dir` on some systems: replace it
            fs::remove(dir, ec);
            fs::rename(temp, dir, ec);
            if (ec)
                throw Error("Bonn export: cannot rename " + temp.string() + " to " + dir.string());
        }
    } catch (...) {
        fs::remove_all(temp, ec);
        throw;
    }
    result.images = nl * nv;
    result.clippedValues = clipped;
    return result;
}

}  // namespace mg

#include "nodes/btf/btf_loader.h"

#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "graph/error.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/import_image_set.h"
#include "nodes/btf/import_ubo2014.h"

namespace mg {

namespace {

enum class Kind { Mgbtf, Ubo2014, ImageSet };

Kind detect(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::is_directory(path, ec)) return Kind::ImageSet;
    if (!fs::exists(path, ec)) throw Error("BTF file '" + path + "' does not exist");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open BTF file '" + path + "'");
    char head[10] = {};
    in.read(head, sizeof head);
    const auto got = size_t(in.gcount());
    if (got >= sizeof kMgbtfMagic && std::memcmp(head, kMgbtfMagic, sizeof kMgbtfMagic) == 0)
        return Kind::Mgbtf;
    if (got >= 1 && head[0] == '!') return Kind::Ubo2014;  // the UBO importer names the variant
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".btf") return Kind::Ubo2014;  // it reports the bad signature
    throw Error("'" + path +
                "' is not a BTF file this build can read (supported: .mgbtf, Bonn "
                "UBO2014 .btf, or a folder of Bonn/UTIA images named like "
                "'tl015 pl060 tv030 pv000.jpg')");
}

}  // namespace

BtfPtr loadBtf(const std::string& path, const BtfLoadOptions& options) {
    switch (detect(path)) {
        case Kind::Mgbtf:
            return openMgbtf(path);
        case Kind::Ubo2014: {
            Ubo2014Options o;
            o.cancel = options.cancel;
            o.progress = options.progress;
            return loadUbo2014(path, o);
        }
        case Kind::ImageSet: {
            ImageSetOptions o;
            o.cancel = options.cancel;
            o.progress = options.progress;
            return importImageSet(std::filesystem::path(path), o);
        }
    }
    return nullptr;
}

namespace {

uint64_t fileBytes(const std::filesystem::path& path) {
    std::error_code ec;
    const auto n = std::filesystem::file_size(path, ec);
    return ec ? 0 : n;
}

}  // namespace

BtfSummary summarizeBtf(const std::string& path) {
    BtfSummary s;
    switch (detect(path)) {
        case Kind::Mgbtf: {
            const BtfPtr btf = openMgbtf(path);
            s.format = "mgbtf";
            s.description = "mgbtf (MesoGraph native, version " + std::to_string(kMgbtfVersion) + ")";
            s.width = btf->width();
            s.height = btf->height();
            s.lights = btf->lights();
            s.views = btf->views();
            s.bytes = fileBytes(path);
            break;
        }
        case Kind::Ubo2014: {
            const Ubo2014Header header = readUbo2014Header(path);
            s.format = "ubo2014";
            s.description = describeUbo2014(header);
            s.width = header.width;
            s.height = header.height;
            s.lights = header.lights;
            s.views = header.views;
            s.bytes = fileBytes(path);
            break;
        }
        case Kind::ImageSet: {
            const ImageSetLayout layout = scanImageSet(path);
            const Image first = readMeasuredImage(layout.files.front().string(),
                                                  ExrColorSpace::Auto, layout.naming);
            s.format = "image-set";
            s.description = describeImageSet(layout);
            s.width = first.width();
            s.height = first.height();
            s.lights = layout.lights;
            s.views = layout.views;
            for (const auto& f : layout.files) s.bytes += fileBytes(f);
            break;
        }
    }
    return s;
}

}  // namespace mg

#include "value_file.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "graph/error.h"
#include "graph/image.h"
#include "graph/site_set.h"
#include "nodes/procedural/site_file.h"

namespace mg {

void writeDataFile(const DataPtr& value, const std::string& path,
                   const ImageWriteOptions& imageOptions) {
    if (!value) throw Error("cannot write '" + path + "': there is no value to write");
    switch (value->portType()) {
        case PortType::Image:
            writeImageFile(*dataAs<Image>(value), path, imageOptions);
            return;
        case PortType::SiteSet: {
            std::string ext = std::filesystem::path(path).extension().string();
            std::transform(ext.begin(), ext.end(), ext.begin(),
                           [](unsigned char c) { return char(std::tolower(c)); });
            if (ext != ".json")
                throw Error("cannot write '" + path +
                            "': site sets are written as JSON; give the file a .json extension");
            writeSiteSetJson(*dataAs<SiteSet>(value), path);
            return;
        }
        default:
            throw Error("cannot write '" + path + "': writing " +
                        std::string(portTypeName(value->portType())) +
                        " values is not supported yet");
    }
}

std::string defaultExtension(PortType type) {
    switch (type) {
        case PortType::Image:
        case PortType::CoordMap:
            return ".exr";
        case PortType::SiteSet:
            return ".json";
        case PortType::Btf:
        case PortType::BtfDatabase:
            return ".mgbtf";
    }
    return ".bin";
}

}  // namespace mg

#include "nodes/export/export_value.h"

#include <chrono>
#include <sstream>

#include "graph/btf.h"
#include "graph/error.h"
#include "graph/image.h"
#include "nodes/btf/btf_file.h"
#include "nodes/export/bake_maps.h"
#include "nodes/export/materialx.h"

namespace mg {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
        .count();
}

}  // namespace

void checkExportRequest(PortType type, const std::string& what, const ExportRequest& request) {
    if (type != PortType::Image && type != PortType::Btf)
        throw Error(what + " is a " + std::string(portTypeName(type)) +
                    " output; export takes Image and Btf outputs");
    if (type == PortType::Image && (!request.bonnDir.empty() || !request.mgbtfFile.empty()))
        throw Error(what + " is an Image: the Bonn image set and .mgbtf need a Btf output");
    if (request.materialxDir.empty() && request.bonnDir.empty() && request.mgbtfFile.empty())
        throw Error("nothing to export for " + what + ": no target given");
}

ExportSummary exportGraphValue(const Data& value, PortType type, const std::string& what,
                               const ExportRequest& request, const CancelToken* cancel) {
    checkExportRequest(type, what, request);
    ExportSummary summary;
    if (!request.materialxDir.empty()) {
        const auto t0 = std::chrono::steady_clock::now();
        BakedMaps maps;
        if (type == PortType::Btf) {
            BakeParams p;
            p.size = request.size;
            maps = bakeBtfMaps(static_cast<const Btf&>(value), p);
        } else {
            maps = bakeHeightfieldMaps(static_cast<const Image&>(value), request.bump,
                                       request.size);
        }
        if (cancel) cancel->checkCancelled();
        MaterialxExportOptions mx;
        mx.name = request.name;
        const MaterialxExport written = writeMaterialx(maps, request.materialxDir, mx);
        std::ostringstream line;
        line << "materialx " << written.document.string() << " (" << written.files.size() - 1
             << " maps, " << maps.height.width() << "x" << maps.height.height() << ", "
             << msSince(t0) << " ms)";
        summary.written.push_back(line.str());
    }
    if (!request.bonnDir.empty()) {
        const auto t0 = std::chrono::steady_clock::now();
        const BonnExportResult r = exportBonnImageSet(static_cast<const Btf&>(value),
                                                      request.bonnDir, request.encoding, cancel);
        std::ostringstream line;
        line << "bonn " << request.bonnDir.string() << " (" << r.images << " images, "
             << msSince(t0) << " ms)";
        summary.written.push_back(line.str());
        if (r.clippedValues)
            summary.warnings.push_back(std::to_string(r.clippedValues) +
                                       " values outside [0, 1] were clamped (the exr encoding "
                                       "keeps them: --bonn-encoding exr)");
    }
    if (!request.mgbtfFile.empty()) {
        const auto t0 = std::chrono::steady_clock::now();
        writeMgbtf(request.mgbtfFile, static_cast<const Btf&>(value));
        std::ostringstream line;
        line << "mgbtf " << request.mgbtfFile.string() << " (" << msSince(t0) << " ms)";
        summary.written.push_back(line.str());
    }
    return summary;
}

}  // namespace mg

#pragma once
// Exporting one evaluated graph output — what `mesograph-cli export` and the editor's
// File ▸ Export Material… both run: baked maps + a MaterialX document for Image (heightfield)
// and Btf outputs, and for Btf outputs a Bonn-style image set and/or the native .mgbtf file.
#include <filesystem>
#include <string>
#include <vector>

#include "graph/cancel.h"
#include "graph/data.h"
#include "nodes/export/bonn_export.h"

namespace mg {

struct ExportRequest {
    std::filesystem::path materialxDir;  // empty: no MaterialX
    std::filesystem::path bonnDir;       // empty: no image set (Btf outputs only)
    std::filesystem::path mgbtfFile;     // empty: no native file (Btf outputs only)
    std::string name = "material";       // MaterialX element and file stem
    int size = 0;                        // baked map size; 0: the output's size
    float bump = 1.0f;                   // Image outputs: normal-map strength
    BonnEncoding encoding = BonnEncoding::Srgb8;
};

struct ExportSummary {
    std::vector<std::string> written;   // one line per target, e.g. "materialx DIR/x.mtlx (…)"
    std::vector<std::string> warnings;  // e.g. values clamped in the PNG image set
};

// Refuses, before any work, a type export cannot take, a BTF-only target for an image, or a
// request without targets: mg::Error naming `what`. exportGraphValue calls it first.
void checkExportRequest(PortType type, const std::string& what, const ExportRequest& request);

// `what` names the output in messages (e.g. "--output crack.height", "node 'crack'").
// Throws mg::Error for an unsupported type, a target that needs a Btf, or a failed write.
ExportSummary exportGraphValue(const Data& value, PortType type, const std::string& what,
                               const ExportRequest& request, const CancelToken* cancel = nullptr);

}  // namespace mg

// `mesograph-cli export`: a graph output for renderers without BTF support (baked maps + a
// MaterialX document) or as BTF files (a Bonn-style image set, the native .mgbtf).
#include <filesystem>
#include <iostream>

#include "cli_common.h"
#include "graph/parallel.h"
#include "nodes/export/bonn_export.h"
#include "nodes/export/export_value.h"

namespace mg::cli {

namespace {

const char* const kUsage =
    R"(usage: mesograph-cli export GRAPH --output NODE.PORT TARGET... [options]

targets (at least one):
  --materialx DIR         bake height, normal, albedo and roughness maps (PNG) and write
                          DIR/NAME.mtlx (MaterialX 1.38, standard_surface) referencing them.
                          Btf outputs: maps baked from the BTF (docs/export.md); Image outputs
                          (heightfields): height and normal maps, constant colour/roughness
  --bonn DIR              Btf outputs: one image per (light, view) pair,
                          "DIR/tvTTT_pvPPP/tlTTT plPPP tvTTT pvPPP.png" (DIR must not exist or
                          be empty)
  --mgbtf FILE            Btf outputs: the native memory-mappable BTF file

options:
  --size N                baked maps are resampled to N x N (default: the output's size)
  --name NAME             MaterialX element and file name stem (default: the node id)
  --bonn-encoding E       srgb8 (default), srgb16 (PNG, sRGB curve, clamped to [0, 1]) or
                          exr (half float, linear, unclamped)
  --bump K                Image outputs: normal-map strength (heights in texels; default 1)
  --set NODE.PARAM=VALUE  change a parameter before evaluating (repeatable)
  --threads N             worker threads

Prints one line per file group written; every file is written atomically.
)";

struct ExportOptions {
    std::string output, materialxDir, bonnDir, mgbtfFile, name;
    int size = 0;
    float bump = 1.0f;
    BonnEncoding encoding = BonnEncoding::Srgb8;
    GraphRunArgs run;  // GRAPH, --set, --threads
};

ExportOptions parseOptions(const std::vector<std::string>& args) {
    ExportOptions o;
    ArgReader r(args);
    while (!r.atEnd()) {
        std::string v;
        if (r.option("--output", v)) {
            o.output = v;
        } else if (r.option("--materialx", v)) {
            o.materialxDir = v;
        } else if (r.option("--bonn", v)) {
            o.bonnDir = v;
        } else if (r.option("--mgbtf", v)) {
            o.mgbtfFile = v;
        } else if (r.option("--size", v)) {
            o.size = int(parseIntOption("--size", v, 1, 16384));
        } else if (r.option("--name", v)) {
            o.name = v;
        } else if (r.option("--bonn-encoding", v)) {
            try {
                o.encoding = bonnEncodingFromName(v);
            } catch (const Error& e) {
                throw UsageError(std::string("--bonn-encoding: ") + e.what());
            }
        } else if (r.option("--bump", v)) {
            try {
                o.bump = std::stof(v);
            } catch (const std::exception&) {
                throw UsageError("--bump expects a number, got '" + v + "'");
            }
        } else {
            o.run.take(r);
        }
    }
    o.run.graphPath();  // GRAPH given, and only one
    if (o.output.empty()) throw UsageError("missing --output NODE.PORT");
    if (o.materialxDir.empty() && o.bonnDir.empty() && o.mgbtfFile.empty())
        throw UsageError("nothing to do: give --materialx DIR, --bonn DIR or --mgbtf FILE");
    return o;
}


int runExport(const std::vector<std::string>& args) {
    const ExportOptions o = parseOptions(args);
    if (o.run.threads) setThreadCount(int(*o.run.threads));
    PortType type = PortType::Image;
    const DataPtr value = evaluateGraphOutput(o.run.graphPath(), o.output, o.run.sets, &type);
    ExportRequest request;
    request.materialxDir = o.materialxDir;
    request.bonnDir = o.bonnDir;
    request.mgbtfFile = o.mgbtfFile;
    request.name = o.name.empty() ? o.output.substr(0, o.output.find('.')) : o.name;
    request.size = o.size;
    request.bump = o.bump;
    request.encoding = o.encoding;
    const ExportSummary summary = exportGraphValue(*value, type, "--output " + o.output, request);
    for (const std::string& line : summary.written) std::cout << line << "\n";
    for (const std::string& warning : summary.warnings)
        printWarning(warning);
    return kExitOk;
}

int runExportCommand(const std::vector<std::string>& args) {
    try {
        return runExport(args);
    } catch (const EvaluationFailed& e) {
        printError(e.what());
        return kExitEvalFailed;
    }
}

}  // namespace

extern const Command kExportCommand;
const Command kExportCommand{"export",
                             "bake maps + MaterialX, or write a BTF as a Bonn image set / .mgbtf",
                             kUsage, runExportCommand};

}  // namespace mg::cli

#include "output_writer.h"

#include <cctype>
#include <map>
#include <optional>

#include "graph/error.h"
#include "nodes/procedural/site_svg.h"
#include "value_file.h"

namespace mg {

namespace {

// Keeps a substituted value to one path component of ordinary characters.
std::string safeComponent(const std::string& text) {
    std::string out;
    for (unsigned char c : text) {
        const bool ok = std::isalnum(c) || c == '_' || c == '-' || c == '.' || c == '+' ||
                        c == ' ' || c >= 0x80;
        out += ok ? char(c) : '_';
    }
    return out;
}

// io.sites_write with `svg` on also writes an SVG beside its JSON, with crack lines traced from
// the cell-id map that feeds its optional `cells` input.
std::optional<std::string> writeSitesSvgCompanion(Evaluator& eval, const Graph& graph,
                                                  const NodeInstance& node, const DataPtr& value,
                                                  const std::filesystem::path& file) {
    const NodeDef& def = graph.defOf(node.id);
    auto sites = dataAs<SiteSet>(value);
    if (!sites || !def.param("svg") || !std::get<bool>(graph.param(node.id, "svg")))
        return std::nullopt;
    ImagePtr cells;
    if (auto src = graph.sourceOf({node.id, "cells"})) cells = dataAs<Image>(eval.evaluate(*src));
    const int size = def.param("svg_size") ? int(std::get<long long>(graph.param(node.id, "svg_size")))
                                           : 1024;
    const std::string path = siteSvgPathFor(file.string());
    writeSiteSetSvg(*sites, path, size, cells.get());
    return path;
}

}  // namespace

std::filesystem::path expandOutputPattern(const std::string& pattern, const std::string& graphName,
                                          const NodeInstance& node) {
    const std::string who = "node '" + node.id + "': file name pattern '" + pattern + "'";
    std::string expanded;
    for (size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '{') {
            expanded += pattern[i];
            continue;
        }
        const size_t close = pattern.find('}', i);
        if (close == std::string::npos) throw Error(who + " has a '{' without a closing '}'");
        const std::string key = pattern.substr(i + 1, close - i - 1);
        if (key == "graph")
            expanded += safeComponent(graphName.empty() ? "untitled" : graphName);
        else if (key == "node")
            expanded += safeComponent(node.id);
        else if (key == "name" || key == "output")
            expanded += safeComponent(node.name.empty() ? node.id : node.name);
        else
            throw Error(who + " uses unknown placeholder {" + key +
                        "}; available: {graph}, {node}, {name}");
        i = close;
    }
    const std::filesystem::path path(expanded);
    if (expanded.empty() || !path.has_filename()) throw Error(who + " gives no file name");
    if (path.is_absolute() || path.has_root_name() || path.has_root_directory())
        throw Error(who + " is an absolute path; output files must stay inside the output folder");
    for (const auto& part : path)
        if (part == "..")
            throw Error(who +
                        " leaves the output folder through '..'; output files must stay "
                        "inside it");
    return path.lexically_normal();
}

std::vector<WrittenFile> writeOutputNodes(Evaluator& eval, const Graph& graph,
                                          const std::filesystem::path& dir,
                                          const std::string& graphName) {
    struct Planned {
        const NodeInstance* node;
        std::string port;
        std::filesystem::path file;
        ImageWriteOptions options;
    };
    std::vector<Planned> plan;
    std::map<std::filesystem::path, std::string> claimedBy;
    for (const auto& node : graph.nodes()) {
        const NodeDef& def = graph.defOf(node.id);
        if (!def.isOutput) continue;
        if (def.outputs.empty() || !def.param("filename"))
            throw Error("output node '" + node.id + "' (" + def.type +
                        ") declares no output port or no 'filename' parameter");
        Planned p{&node, def.outputs.front().name, {}, {}};
        const auto& pattern = std::get<std::string>(graph.param(node.id, "filename"));
        p.file = dir / expandOutputPattern(pattern, graphName, node);
        if (def.param("depth"))
            p.options.depth = parseImageDepth(std::get<std::string>(graph.param(node.id, "depth")));
        if (def.param("colorspace"))
            p.options.srgb = std::get<std::string>(graph.param(node.id, "colorspace")) == "srgb";
        auto [it, fresh] = claimedBy.emplace(p.file, node.id);
        if (!fresh)
            throw Error("output nodes '" + it->second + "' and '" + node.id +
                        "' would both write '" + p.file.string() + "'");
        plan.push_back(std::move(p));
    }

    std::vector<WrittenFile> written;
    for (const auto& p : plan) {
        const NodeResult result = eval.evaluate(p.node->id);
        if (!result.ok()) throw Error(result.error);
        const auto value = result.outputs->ports.find(p.port);
        if (value == result.outputs->ports.end())
            throw Error("output node '" + p.node->id + "' produced no value for '" + p.port + "'");
        std::error_code ec;
        if (!p.file.parent_path().empty())
            std::filesystem::create_directories(p.file.parent_path(), ec);
        if (ec)
            throw Error("cannot create output folder '" + p.file.parent_path().string() +
                        "': " + ec.message());
        writeDataFile(value->second, p.file.string(), p.options);
        written.push_back({p.node->id, p.port, p.file.string()});
        if (auto svg = writeSitesSvgCompanion(eval, graph, *p.node, value->second, p.file))
            written.push_back({p.node->id, p.port, *svg});
    }
    return written;
}

}  // namespace mg

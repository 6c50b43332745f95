// `mesograph-cli nodes`: the built-in node catalogue as a listing, JSON (for tools) or the
// Markdown reference page (docs/nodes.md is exactly this output; scripts/gen-node-docs.sh).
#include <iostream>
#include <map>
#include <sstream>

#include "cli_common.h"
#include "nodes/register_all.h"

namespace mg::cli {
namespace {

const char* const kUsage =
    R"(usage: mesograph-cli nodes [--json | --markdown]

Lists every built-in node type, grouped by category.

options:
  --json       print JSON: [{"type", "label", "category", "description", "version",
               "inputs": [{"name", "type", "optional", "description"}], "outputs": [...],
               "params": [{"name", "label", "type", "default", "min", "max", "soft_min",
               "soft_max", "choices", "hint", "description"}], "uses", "output_node"}]
  --markdown   print the node reference page (docs/nodes.md)
)";

std::string categoryOf(const NodeDef& def) {
    return def.category.empty() ? std::string("Uncategorised") : def.category;
}

// Types grouped by category (alphabetical), each group sorted by type id.
std::map<std::string, std::vector<const NodeDef*>> byCategory(const NodeRegistry& registry) {
    std::map<std::string, std::vector<const NodeDef*>> groups;
    for (const NodeDef* def : registry.all()) groups[categoryOf(*def)].push_back(def);
    return groups;
}

Json portsJson(const std::vector<PortSpec>& ports, bool withOptional) {
    Json list = Json::array();
    for (const auto& p : ports) {
        Json j = Json::object().set("name", p.name).set("type", portTypeName(p.type));
        if (withOptional) j.set("optional", p.optional);
        j.set("description", p.description);
        list.push(std::move(j));
    }
    return list;
}

Json catalogueJson(const NodeRegistry& registry) {
    Json list = Json::array();
    for (const NodeDef* def : registry.all()) {
        Json params = Json::array();
        for (const auto& p : def->params) {
            Json choices = Json::array();
            for (const auto& c : p.choices) choices.push(c);
            params.push(Json::object()
                            .set("name", p.name)
                            .set("label", p.label)
                            .set("type", paramTypeName(p.type))
                            .set("default", paramValueJson(p.defaultValue))
                            .set("min", optionalNumberJson(p.min))
                            .set("max", optionalNumberJson(p.max))
                            .set("soft_min", optionalNumberJson(p.softMin))
                            .set("soft_max", optionalNumberJson(p.softMax))
                            .set("choices", std::move(choices))
                            .set("hint", uiHintName(p.hint))
                            .set("description", p.description));
        }
        Json uses = Json::array();
        if (def->uses & UsesWorkingSize) uses.push("size");
        if (def->uses & UsesSeed) uses.push("seed");
        list.push(Json::object()
                      .set("type", def->type)
                      .set("label", def->label)
                      .set("category", categoryOf(*def))
                      .set("description", def->description)
                      .set("version", def->version)
                      .set("inputs", portsJson(def->inputs, true))
                      .set("outputs", portsJson(def->outputs, false))
                      .set("params", std::move(params))
                      .set("uses", std::move(uses))
                      .set("output_node", def->isOutput));
    }
    return list;
}

std::string firstSentence(const std::string& text) {
    const size_t end = text.find(". ");
    return end == std::string::npos ? text : text.substr(0, end + 1);
}

void printListing(const NodeRegistry& registry) {
    size_t width = 0;
    for (const NodeDef* def : registry.all()) width = std::max(width, def->type.size());
    const auto groups = byCategory(registry);
    bool first = true;
    for (const auto& [category, defs] : groups) {
        std::cout << (first ? "" : "\n") << category << "\n";
        first = false;
        for (const NodeDef* def : defs) {
            std::cout << "  " << def->type << std::string(width + 2 - def->type.size(), ' ')
                      << def->label;
            if (!def->description.empty()) {
                // One line per type: the description's first sentence, cut to fit 100 columns.
                std::string summary = firstSentence(def->description);
                const size_t room = 100 > width + 7 + def->label.size()
                                        ? 100 - (width + 7 + def->label.size())
                                        : 20;
                if (summary.size() > room) {
                    summary.resize(room - 3);
                    while (!summary.empty() && (summary.back() & 0xC0) == 0x80)
                        summary.pop_back();  // never cut a UTF-8 character in half
                    if (!summary.empty() && (summary.back() & 0x80)) summary.pop_back();
                    summary += "...";
                }
                std::cout << " - " << summary;
            }
            std::cout << "\n";
        }
    }
    std::cout << "\n" << registry.all().size() << " node types; '" << kProgram
              << " nodes --json' lists ports and parameters\n";
}

// Table cells: no line breaks, and '|' would end the cell.
std::string cell(const std::string& text) {
    std::string out;
    for (char c : text) {
        if (c == '|')
            out += "\\|";
        else if (c == '\n')
            out += ' ';
        else
            out += c;
    }
    return out;
}

std::string anchorOf(const std::string& type) {
    std::string a = "node-";
    for (char c : type) a += (c == '.' || c == '_') ? '-' : c;
    return a;
}

std::string numberText(double v) { return paramValueToString(ParamValue(v)); }

std::string rangeCell(const ParamSpec& p) {
    std::string out;
    if (p.min || p.max)
        out = "[" + (p.min ? numberText(*p.min) : std::string("−∞")) + ", " +
              (p.max ? numberText(*p.max) : std::string("∞")) + "]";
    if (p.softMin && p.softMax) {
        out += (out.empty() ? "" : "; ") + std::string("slider ") + numberText(*p.softMin) +
               " to " + numberText(*p.softMax);
    }
    return out.empty() ? "—" : out;
}

std::string typeCell(const ParamSpec& p) {
    std::string t = std::string(paramTypeName(p.type));
    if (p.type == ParamType::Enum && !p.choices.empty()) {
        t += ": ";
        for (size_t i = 0; i < p.choices.size(); ++i)
            t += (i ? ", " : "") + std::string("`") + p.choices[i] + "`";
    }
    return t;
}

std::string defaultCell(const ParamSpec& p) {
    const std::string v = paramValueToString(p.defaultValue);
    return v.empty() ? "\"\"" : "`" + v + "`";
}

void printMarkdown(const NodeRegistry& registry) {
    std::ostringstream out;
    const auto groups = byCategory(registry);
    out << "# Node reference\n\n"
        << "<!-- Generated by `mesograph-cli nodes --markdown` (scripts/gen-node-docs.sh). "
           "Do not edit by hand: tests/cli/test_node_docs.cpp fails when this page and the "
           "registry differ. -->\n\n"
        << "Every node type built into MesoGraph: " << registry.all().size()
        << " types in " << groups.size() << " categories. Port types are `image` (planar float "
        << "channels), `sites` (site sets), `coords` (coordinate maps), `btf` and `btfdb`. "
        << "Parameter ranges in brackets are enforced when a graph is loaded and on `--set`; "
        << "slider ranges are what the editor offers. Nodes that use the graph's working size "
        << "or seed say so; `--size` and `--seed` of `mesograph-cli eval` override those.\n\n"
        << "## Contents\n\n";
    for (const auto& [category, defs] : groups) {
        out << "- **" << category << "**:";
        for (size_t i = 0; i < defs.size(); ++i)
            out << (i ? "," : "") << " [`" << defs[i]->type << "`](#" << anchorOf(defs[i]->type)
                << ")";
        out << "\n";
    }
    for (const auto& [category, defs] : groups) {
        out << "\n## " << category << "\n";
        for (const NodeDef* def : defs) {
            out << "\n<a id=\"" << anchorOf(def->type) << "\"></a>\n"
                << "### `" << def->type << "` — " << def->label << "\n\n";
            if (!def->description.empty()) out << def->description << "\n\n";
            std::string facts = "Version " + std::to_string(def->version) + ".";
            if (def->isOutput)
                facts += " Output node: `eval` writes what it receives to the file its "
                         "parameters name.";
            if (def->uses & UsesWorkingSize) facts += " Uses the working size.";
            if (def->uses & UsesSeed) facts += " Uses the graph seed.";
            out << facts << "\n";
            if (!def->inputs.empty()) {
                out << "\n| Input | Type | Description |\n|---|---|---|\n";
                for (const auto& p : def->inputs)
                    out << "| `" << p.name << "` | " << portTypeName(p.type)
                        << (p.optional ? " (optional)" : "") << " | " << cell(p.description)
                        << " |\n";
            }
            if (!def->outputs.empty()) {
                out << "\n| Output | Type | Description |\n|---|---|---|\n";
                for (const auto& p : def->outputs)
                    out << "| `" << p.name << "` | " << portTypeName(p.type) << " | "
                        << cell(p.description) << " |\n";
            }
            if (!def->params.empty()) {
                out << "\n| Parameter | Type | Default | Range | Description |\n"
                    << "|---|---|---|---|---|\n";
                for (const auto& p : def->params) {
                    std::string desc = p.description;
                    if (!p.label.empty() && p.label != p.name)
                        desc = "*" + p.label + "*" + (desc.empty() ? "" : ": " + desc);
                    out << "| `" << p.name << "` | " << cell(typeCell(p)) << " | "
                        << cell(defaultCell(p)) << " | " << cell(rangeCell(p)) << " | "
                        << cell(desc) << " |\n";
                }
            }
        }
    }
    std::cout << out.str();
}

int runNodes(const std::vector<std::string>& args) {
    ArgReader r(args);
    bool json = false, markdown = false;
    while (!r.atEnd()) {
        if (r.flag("--json"))
            json = true;
        else if (r.flag("--markdown"))
            markdown = true;
        else if (r.nextIsOption())
            throw UsageError("unknown option '" + r.peek() + "'");
        else
            throw UsageError("unexpected argument '" + r.peek() + "'");
    }
    if (json && markdown) throw UsageError("--json and --markdown exclude each other");
    const NodeRegistry& registry = builtinRegistry();
    if (json)
        std::cout << catalogueJson(registry).dump() << "\n";
    else if (markdown)
        printMarkdown(registry);
    else
        printListing(registry);
    return kExitOk;
}

}  // namespace

extern const Command kNodesCommand;
const Command kNodesCommand{"nodes", "list the node catalogue (text, JSON or Markdown)", kUsage,
                            runNodes};

}  // namespace mg::cli

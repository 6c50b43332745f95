// `mesograph-cli info`: what a graph contains — nodes with their parameter values, connections,
// exposed parameters, outputs and settings — as text or JSON.
#include <iostream>

#include "cli_common.h"

namespace mg::cli {
namespace {

const char* const kUsage =
    R"(usage: mesograph-cli info GRAPH [--json]

Lists GRAPH's nodes (id, type, name, parameter values), connections, exposed parameters
(public name, node, parameter, type, value, default, range), outputs (unconnected output ports
and output nodes' ports, with their types) and settings.

options:
  --json   print JSON: {"graph", "settings", "nodes", "connections", "exposed", "outputs"}
)";

std::string rangeText(const ParamSpec& spec) {
    if (!spec.min && !spec.max) return {};
    auto bound = [](const std::optional<double>& v, const char* none) {
        return v ? paramValueToString(ParamValue(*v)) : std::string(none);
    };
    return "[" + bound(spec.min, "-inf") + ", " + bound(spec.max, "inf") + "]";
}

Json infoJson(const std::string& path, const Graph& graph) {
    Json nodes = Json::array();
    for (const auto& n : graph.nodes()) {
        const NodeDef& def = graph.defOf(n.id);
        Json params = Json::object();
        for (const auto& spec : def.params) params.set(spec.name, paramValueJson(n.params.at(spec.name)));
        nodes.push(Json::object()
                       .set("id", n.id)
                       .set("type", n.type)
                       .set("name", n.name)
                       .set("label", def.label)
                       .set("output_node", def.isOutput)
                       .set("params", std::move(params)));
    }
    Json connections = Json::array();
    for (const auto& c : graph.connections())
        connections.push(Json::object().set("from", c.from.str()).set("to", c.to.str()));
    Json exposed = Json::array();
    for (const auto& e : graph.exposed()) {
        const ParamSpec& spec = *graph.defOf(e.node).param(e.param);
        Json choices = Json::array();
        for (const auto& c : spec.choices) choices.push(c);
        exposed.push(Json::object()
                         .set("name", e.name)
                         .set("node", e.node)
                         .set("param", e.param)
                         .set("type", paramTypeName(spec.type))
                         .set("value", paramValueJson(graph.param(e.node, e.param)))
                         .set("default", paramValueJson(spec.defaultValue))
                         .set("min", optionalNumberJson(spec.min))
                         .set("max", optionalNumberJson(spec.max))
                         .set("soft_min", optionalNumberJson(spec.softMin))
                         .set("soft_max", optionalNumberJson(spec.softMax))
                         .set("choices", std::move(choices)));
    }
    Json outputs = Json::array();
    for (const auto& ref : graph.outputs()) {
        const NodeDef& def = graph.defOf(ref.node);
        outputs.push(Json::object()
                         .set("node", ref.node)
                         .set("port", ref.port)
                         .set("type", portTypeName(def.output(ref.port)->type))
                         .set("output_node", def.isOutput));
    }
    return Json::object()
        .set("graph", path)
        .set("settings", Json::object()
                             .set("size", graph.settings().workingSize)
                             .set("seed", graph.settings().seed))
        .set("nodes", std::move(nodes))
        .set("connections", std::move(connections))
        .set("exposed", std::move(exposed))
        .set("outputs", std::move(outputs));
}

void printInfoText(const std::string& path, const Graph& graph) {
    std::ostream& out = std::cout;
    out << "graph     " << path << "\n"
        << "settings  size " << graph.settings().workingSize << ", seed "
        << graph.settings().seed << "\n";

    out << "\nnodes (" << graph.nodes().size() << ")\n";
    for (const auto& n : graph.nodes()) {
        const NodeDef& def = graph.defOf(n.id);
        out << "  " << n.id << "  " << n.type;
        if (!n.name.empty()) out << "  \"" << n.name << "\"";
        if (def.isOutput) out << "  (output node)";
        out << "\n";
        for (const auto& spec : def.params)
            out << "      " << spec.name << " = " << paramValueToString(n.params.at(spec.name))
                << "\n";
    }

    out << "\nconnections (" << graph.connections().size() << ")\n";
    for (const auto& c : graph.connections())
        out << "  " << c.from.str() << " -> " << c.to.str() << "\n";

    out << "\nexposed (" << graph.exposed().size() << ")\n";
    for (const auto& e : graph.exposed()) {
        const ParamSpec& spec = *graph.defOf(e.node).param(e.param);
        out << "  " << e.name << "  " << e.node << "." << e.param << "  "
            << paramTypeName(spec.type) << " = "
            << paramValueToString(graph.param(e.node, e.param)) << "  (default "
            << paramValueToString(spec.defaultValue);
        if (const std::string r = rangeText(spec); !r.empty()) out << ", range " << r;
        out << ")\n";
    }

    const auto outputs = graph.outputs();
    out << "\noutputs (" << outputs.size() << ")\n";
    for (const auto& ref : outputs) {
        const NodeDef& def = graph.defOf(ref.node);
        out << "  " << ref.str() << "  " << portTypeName(def.output(ref.port)->type)
            << (def.isOutput ? "  (output node)" : "") << "\n";
    }
}

int runInfo(const std::vector<std::string>& args) {
    ArgReader r(args);
    bool json = false;
    std::vector<std::string> positional;
    while (!r.atEnd()) {
        if (r.flag("--json"))
            json = true;
        else if (r.nextIsOption())
            throw UsageError("unknown option '" + r.peek() + "'");
        else
            positional.push_back(r.take());
    }
    if (positional.empty()) throw UsageError("missing GRAPH");
    if (positional.size() > 1) throw UsageError("unexpected argument '" + positional[1] + "'");

    const Graph graph = loadGraphFile(positional[0]);
    if (json)
        std::cout << infoJson(positional[0], graph).dump() << "\n";
    else
        printInfoText(positional[0], graph);
    return kExitOk;
}

}  // namespace

extern const Command kInfoCommand;
const Command kInfoCommand{"info", "list a graph's nodes, exposed parameters and outputs", kUsage,
                           runInfo};

}  // namespace mg::cli

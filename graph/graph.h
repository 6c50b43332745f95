#pragma once
// Graph: the topology and parameter values of a node graph — the single source of truth that
// the editor's canvas, the CLI and the evaluator read. It is a plain copyable value: evaluation
// runs on a snapshot (a copy), so the UI can keep editing while workers compute.
// Every edit validates first and throws mg::Error with a message naming the node, port or
// parameter; a refused edit leaves the graph unchanged.
#include <glm/vec2.hpp>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "node_def.h"
#include "registry.h"

namespace mg {

struct PortRef {
    std::string node;
    std::string port;
    std::string str() const { return node + "." + port; }
    // "node.port" (the node id may not contain dots; the port is what follows the last dot).
    static std::optional<PortRef> parse(const std::string& text);
    auto operator<=>(const PortRef&) const = default;
};

struct Connection {
    PortRef from;  // an output port
    PortRef to;    // an input port
    bool operator==(const Connection&) const = default;
};

struct NodeInstance {
    std::string id;    // unique in the graph, used by connections, --set and messages
    std::string type;  // node type id in the registry
    std::string name;  // optional display name
    std::map<std::string, ParamValue> params;  // always holds every parameter of the type
    glm::dvec2 position{0.0, 0.0};
    std::string extraJson;  // unknown fields from the file, kept so a round-trip loses nothing
    bool operator==(const NodeInstance&) const = default;
};

// A parameter published at graph level: what presets, the editor's exposed panel and the
// CLI's --set show. `name` is the public name (defaults to "node.param").
struct ExposedParam {
    std::string node;
    std::string param;
    std::string name;
    bool operator==(const ExposedParam&) const = default;
};

class Graph {
public:
    explicit Graph(const NodeRegistry& registry) : registry_(&registry) {}

    const NodeRegistry& registry() const { return *registry_; }

    // Adds a node of `type` with default parameters. With an empty id a unique one is made
    // from the type ("blur", "blur2", ...). Returns the id.
    std::string addNode(const std::string& type, const std::string& id = {});
    void removeNode(const std::string& id);  // also removes its connections and exposures
    bool hasNode(const std::string& id) const { return indexOf(id) >= 0; }
    const NodeInstance& node(const std::string& id) const;
    const NodeDef& defOf(const std::string& id) const;
    const std::vector<NodeInstance>& nodes() const { return nodes_; }

    void setParam(const std::string& id, const std::string& param, const ParamValue& value);
    const ParamValue& param(const std::string& id, const std::string& param) const;
    void setPosition(const std::string& id, glm::dvec2 position);
    void setName(const std::string& id, const std::string& name);
    void setExtraJson(const std::string& id, const std::string& json);

    // Connects an output to an input, replacing whatever fed that input before.
    void connect(const PortRef& from, const PortRef& to);
    // Why connect(from, to) would be refused, or an empty string if it would succeed.
    std::string checkConnection(const PortRef& from, const PortRef& to) const;
    void disconnect(const PortRef& to);
    const std::vector<Connection>& connections() const { return connections_; }
    std::optional<PortRef> sourceOf(const PortRef& input) const;
    std::vector<PortRef> consumersOf(const PortRef& output) const;

    void expose(const std::string& node, const std::string& param, const std::string& name = {});
    void unexpose(const std::string& node, const std::string& param);
    const std::vector<ExposedParam>& exposed() const { return exposed_; }
    // Resolves a --set target: an exposed public name or "node.param".
    std::optional<std::pair<std::string, std::string>> resolveParam(const std::string& name) const;

    GraphSettings& settings() { return settings_; }
    const GraphSettings& settings() const { return settings_; }
    std::string& extraJson() { return extraJson_; }
    const std::string& extraJson() const { return extraJson_; }

    // The graph's outputs: output ports nothing consumes, and the outputs of output nodes.
    std::vector<PortRef> outputs() const;
    // Nodes in an order where every node comes after the nodes feeding it.
    std::vector<std::string> topologicalOrder() const;

    bool operator==(const Graph& o) const {
        return nodes_ == o.nodes_ && connections_ == o.connections_ &&
               exposed_ == o.exposed_ && settings_ == o.settings_ && extraJson_ == o.extraJson_;
    }

private:
    int indexOf(const std::string& id) const;
    NodeInstance& mutableNode(const std::string& id);
    bool reaches(const std::string& from, const std::string& to) const;  // path from → to?

    const NodeRegistry* registry_;
    std::vector<NodeInstance> nodes_;  // insertion order: files and listings are stable
    std::vector<Connection> connections_;
    std::vector<ExposedParam> exposed_;
    GraphSettings settings_;
    std::string extraJson_;
};

// True if `id` is a usable node id: non-empty, letters, digits, '_' and '-' only.
bool isValidNodeId(const std::string& id);

}  // namespace mg

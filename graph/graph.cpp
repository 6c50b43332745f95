#include "graph.h"

#include <algorithm>
#include <cctype>
#include <functional>
#include <set>

namespace mg {

std::optional<PortRef> PortRef::parse(const std::string& text) {
    auto dot = text.rfind('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == text.size()) return std::nullopt;
    return PortRef{text.substr(0, dot), text.substr(dot + 1)};
}

bool isValidNodeId(const std::string& id) {
    if (id.empty()) return false;
    return std::all_of(id.begin(), id.end(), [](unsigned char c) {
        return std::isalnum(c) || c == '_' || c == '-';
    });
}

int Graph::indexOf(const std::string& id) const {
    for (size_t i = 0; i < nodes_.size(); ++i)
        if (nodes_[i].id == id) return int(i);
    return -1;
}

const NodeInstance& Graph::node(const std::string& id) const {
    int i = indexOf(id);
    if (i < 0) throw Error("no node '" + id + "' in the graph");
    return nodes_[i];
}

NodeInstance& Graph::mutableNode(const std::string& id) {
    int i = indexOf(id);
    if (i < 0) throw Error("no node '" + id + "' in the graph");
    return nodes_[i];
}

const NodeDef& Graph::defOf(const std::string& id) const {
    const NodeInstance& n = node(id);
    const NodeDef* def = registry_->find(n.type);
    if (!def) throw Error("node '" + id + "' has unknown type '" + n.type + "'");
    return *def;
}

std::string Graph::addNode(const std::string& type, const std::string& requestedId) {
    const NodeDef* def = registry_->find(type);
    if (!def) throw Error("unknown node type '" + type + "'");
    std::string id = requestedId;
    if (id.empty()) {
        // "height.blur" -> "blur", then "blur2", "blur3", ...
        std::string base = type.substr(type.rfind('.') + 1);
        for (char& c : base)
            if (!std::isalnum((unsigned char)c) && c != '_' && c != '-') c = '_';
        id = base;
        for (int k = 2; hasNode(id); ++k) id = base + std::to_string(k);
    } else {
        if (!isValidNodeId(id))
            throw Error("invalid node id '" + id + "' (use letters, digits, '_' and '-')");
        if (hasNode(id)) throw Error("a node with id '" + id + "' already exists");
    }
    NodeInstance n;
    n.id = id;
    n.type = type;
    for (const auto& p : def->params) n.params[p.name] = p.defaultValue;
    nodes_.push_back(std::move(n));
    return id;
}

void Graph::removeNode(const std::string& id) {
    int i = indexOf(id);
    if (i < 0) throw Error("no node '" + id + "' in the graph");
    nodes_.erase(nodes_.begin() + i);
    std::erase_if(connections_,
                  [&](const Connection& c) { return c.from.node == id || c.to.node == id; });
    std::erase_if(exposed_, [&](const ExposedParam& e) { return e.node == id; });
}

void Graph::setParam(const std::string& id, const std::string& param, const ParamValue& value) {
    const NodeDef& def = defOf(id);
    const ParamSpec* spec = def.param(param);
    if (!spec) throw Error("node '" + id + "' (" + def.type + ") has no parameter '" + param + "'");
    ParamValue v = value;
    // An integer given for a float parameter is fine (JSON and command lines write 2 for 2.0).
    if (spec->type == ParamType::Float)
        if (auto i = std::get_if<long long>(&v)) v = double(*i);
    std::string problem = validateParam(*spec, v);
    if (!problem.empty()) throw Error("parameter '" + id + "." + param + "': " + problem);
    mutableNode(id).params[param] = std::move(v);
}

const ParamValue& Graph::param(const std::string& id, const std::string& param) const {
    const NodeInstance& n = node(id);
    auto it = n.params.find(param);
    if (it == n.params.end()) throw Error("node '" + id + "' has no parameter '" + param + "'");
    return it->second;
}

void Graph::setPosition(const std::string& id, glm::dvec2 p) { mutableNode(id).position = p; }
void Graph::setName(const std::string& id, const std::string& name) {
    mutableNode(id).name = name;
}
void Graph::setExtraJson(const std::string& id, const std::string& json) {
    mutableNode(id).extraJson = json;
}

bool Graph::reaches(const std::string& from, const std::string& to) const {
    // Depth-first search along connections (output node -> consumer node).
    std::set<std::string> seen;
    std::vector<std::string> stack{from};
    while (!stack.empty()) {
        std::string n = stack.back();
        stack.pop_back();
        if (n == to) return true;
        if (!seen.insert(n).second) continue;
        for (const auto& c : connections_)
            if (c.from.node == n) stack.push_back(c.to.node);
    }
    return false;
}

std::string Graph::checkConnection(const PortRef& from, const PortRef& to) const {
    if (!hasNode(from.node)) return "no node '" + from.node + "' in the graph";
    if (!hasNode(to.node)) return "no node '" + to.node + "' in the graph";
    const NodeDef& fromDef = defOf(from.node);
    const NodeDef& toDef = defOf(to.node);
    const PortSpec* out = fromDef.output(from.port);
    if (!out)
        return "node '" + from.node + "' (" + fromDef.type + ") has no output '" + from.port + "'";
    const PortSpec* in = toDef.input(to.port);
    if (!in) return "node '" + to.node + "' (" + toDef.type + ") has no input '" + to.port + "'";
    if (out->type != in->type)
        return "cannot connect " + from.str() + " (" + std::string(portTypeName(out->type)) +
               ") to " + to.str() + " (" + std::string(portTypeName(in->type)) +
               "): the port types differ";
    if (from.node == to.node || reaches(to.node, from.node))
        return "connecting " + from.str() + " to " + to.str() + " would create a cycle";
    return {};
}

void Graph::connect(const PortRef& from, const PortRef& to) {
    std::string problem = checkConnection(from, to);
    if (!problem.empty()) throw Error(problem);
    disconnect(to);
    connections_.push_back({from, to});
}

void Graph::disconnect(const PortRef& to) {
    std::erase_if(connections_, [&](const Connection& c) { return c.to == to; });
}

std::optional<PortRef> Graph::sourceOf(const PortRef& input) const {
    for (const auto& c : connections_)
        if (c.to == input) return c.from;
    return std::nullopt;
}

std::vector<PortRef> Graph::consumersOf(const PortRef& output) const {
    std::vector<PortRef> out;
    for (const auto& c : connections_)
        if (c.from == output) out.push_back(c.to);
    return out;
}

void Graph::expose(const std::string& node, const std::string& param, const std::string& name) {
    const NodeDef& def = defOf(node);
    if (!def.param(param))
        throw Error("node '" + node + "' (" + def.type + ") has no parameter '" + param + "'");
    std::string publicName = name.empty() ? node + "." + param : name;
    for (const auto& e : exposed_) {
        if (e.node == node && e.param == param)
            throw Error("parameter '" + node + "." + param + "' is already exposed");
        if (e.name == publicName)
            throw Error("an exposed parameter named '" + publicName + "' already exists");
    }
    exposed_.push_back({node, param, publicName});
}

void Graph::unexpose(const std::string& node, const std::string& param) {
    std::erase_if(exposed_,
                  [&](const ExposedParam& e) { return e.node == node && e.param == param; });
}

std::optional<std::pair<std::string, std::string>> Graph::resolveParam(
    const std::string& name) const {
    for (const auto& e : exposed_)
        if (e.name == name) return std::make_pair(e.node, e.param);
    auto ref = PortRef::parse(name);
    if (ref && hasNode(ref->node) && defOf(ref->node).param(ref->port))
        return std::make_pair(ref->node, ref->port);
    return std::nullopt;
}

std::vector<PortRef> Graph::outputs() const {
    std::vector<PortRef> out;
    for (const auto& n : nodes_) {
        const NodeDef* def = registry_->find(n.type);
        if (!def) continue;
        const bool isOutputNode = def->isOutput;
        for (const auto& p : def->outputs) {
            PortRef ref{n.id, p.name};
            if (isOutputNode || consumersOf(ref).empty()) out.push_back(ref);
        }
    }
    return out;
}

std::vector<std::string> Graph::topologicalOrder() const {
    std::vector<std::string> order;
    std::set<std::string> done;
    std::function<void(const std::string&)> visit = [&](const std::string& id) {
        if (done.count(id)) return;
        done.insert(id);
        for (const auto& c : connections_)
            if (c.to.node == id) visit(c.from.node);
        order.push_back(id);
    };
    for (const auto& n : nodes_) visit(n.id);
    return order;
}

}  // namespace mg

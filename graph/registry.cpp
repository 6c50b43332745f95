#include "registry.h"

#include <set>

namespace mg {

void NodeRegistry::add(NodeDef def) {
    const std::string where = "node type '" + def.type + "'";
    if (def.type.empty()) throw Error("a node type needs a type id");
    if (defs_.count(def.type)) throw Error(where + " is registered twice");
    if (!def.compute) throw Error(where + " has no compute function");
    if (def.label.empty()) def.label = def.type;
    std::set<std::string> names;
    for (const auto& p : def.inputs)
        if (!names.insert("in:" + p.name).second)
            throw Error(where + " declares input '" + p.name + "' twice");
    for (const auto& p : def.outputs)
        if (!names.insert("out:" + p.name).second)
            throw Error(where + " declares output '" + p.name + "' twice");
    for (auto& p : def.params) {
        if (!names.insert("param:" + p.name).second)
            throw Error(where + " declares parameter '" + p.name + "' twice");
        std::string problem = validateParam(p, p.defaultValue);
        if (!problem.empty())
            throw Error(where + " parameter '" + p.name + "' default: " + problem);
        if (p.label.empty()) p.label = p.name;
    }
    defs_.emplace(def.type, std::move(def));
}

const NodeDef* NodeRegistry::find(const std::string& type) const {
    auto it = defs_.find(type);
    return it == defs_.end() ? nullptr : &it->second;
}

std::vector<const NodeDef*> NodeRegistry::all() const {
    std::vector<const NodeDef*> out;
    for (const auto& [k, v] : defs_) out.push_back(&v);
    return out;
}

}  // namespace mg

#pragma once
// The node registry: the catalogue of node types. Families register their NodeDefs at start-up
// (nodes/register_all.cpp); the graph, the CLI and the editor look types up here.
#include <map>
#include <string>
#include <vector>

#include "node_def.h"

namespace mg {

class NodeRegistry {
public:
    // Throws mg::Error if the type id is taken or the declaration is inconsistent
    // (duplicate ports/params, a default outside its own range, no compute).
    void add(NodeDef def);
    const NodeDef* find(const std::string& type) const;
    std::vector<const NodeDef*> all() const;  // sorted by type id

private:
    std::map<std::string, NodeDef> defs_;
};

}  // namespace mg

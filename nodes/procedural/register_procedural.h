#pragma once
// The procedural family registers in three parts (density fields, sites, cracks).
#include "graph/registry.h"

namespace mg {

void registerDensityNodes(NodeRegistry& registry);  // register_density.cpp
void registerSiteNodes(NodeRegistry& registry);     // register_sites.cpp
void registerCrackNodes(NodeRegistry& registry);    // register_crack.cpp

}  // namespace mg

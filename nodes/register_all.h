#pragma once
// The built-in node catalogue. Each family registers its node types in its own register.cpp.
#include "graph/registry.h"

namespace mg {

void registerIoNodes(NodeRegistry& registry);          // nodes/io
void registerEditNodes(NodeRegistry& registry);        // nodes/edit
void registerProceduralNodes(NodeRegistry& registry);  // nodes/procedural
void registerBtfNodes(NodeRegistry& registry);         // nodes/btf
void registerFeatureNodes(NodeRegistry& registry);     // nodes/features
void registerSynthesisNodes(NodeRegistry& registry);   // nodes/synthesis
void registerRenderNodes(NodeRegistry& registry);      // nodes/render
void registerMorphNodes(NodeRegistry& registry);       // nodes/morph
void registerDatabaseNodes(NodeRegistry& registry);    // nodes/database
void registerExportNodes(NodeRegistry& registry);      // nodes/export

void registerBuiltinNodes(NodeRegistry& registry);
// The registry with every built-in node, built on first use.
const NodeRegistry& builtinRegistry();

}  // namespace mg

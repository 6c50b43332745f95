#include "register_all.h"

namespace mg {

void registerBuiltinNodes(NodeRegistry& registry) {
    registerIoNodes(registry);
    registerEditNodes(registry);
    registerProceduralNodes(registry);
    registerBtfNodes(registry);
    registerFeatureNodes(registry);
    registerSynthesisNodes(registry);
    registerRenderNodes(registry);
    registerMorphNodes(registry);
    registerDatabaseNodes(registry);
    registerExportNodes(registry);
}

const NodeRegistry& builtinRegistry() {
    static const NodeRegistry registry = [] {
        NodeRegistry r;
        registerBuiltinNodes(r);
        return r;
    }();
    return registry;
}

}  // namespace mg

#include "nodes/procedural/register_procedural.h"
#include "nodes/register_all.h"

namespace mg {

void registerProceduralNodes(NodeRegistry& registry) {
    registerDensityNodes(registry);
    registerSiteNodes(registry);
    registerCrackNodes(registry);
}

}  // namespace mg

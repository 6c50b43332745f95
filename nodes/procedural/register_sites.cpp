#include "nodes/procedural/register_procedural.h"

namespace mg {

void registerSiteNodes(NodeRegistry& registry) {
    (void)registry;
}

}  // namespace mg

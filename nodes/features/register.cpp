#include "nodes/register_all.h"

namespace mg {

void registerFeatureNodes(NodeRegistry& registry) {
    (void)registry;
}

}  // namespace mg

#include "nodes/register_all.h"

namespace mg {

void registerProceduralNodes(NodeRegistry& registry) {
    (void)registry;
}

}  // namespace mg

#include "nodes/procedural/register_procedural.h"

namespace mg {

void registerCrackNodes(NodeRegistry& registry) {
    (void)registry;
}

}  // namespace mg

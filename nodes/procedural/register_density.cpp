#include "nodes/procedural/register_procedural.h"

namespace mg {

void registerDensityNodes(NodeRegistry& registry) {
    (void)registry;
}

}  // namespace mg

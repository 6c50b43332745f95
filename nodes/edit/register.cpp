#include "nodes/register_all.h"

namespace mg {

void registerEditNodes(NodeRegistry& registry) {
    (void)registry;
}

}  // namespace mg

#include "nodes/register_all.h"

namespace mg {

void registerBtfNodes(NodeRegistry& registry) {
    (void)registry;
}

}  // namespace mg

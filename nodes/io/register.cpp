#include "nodes/register_all.h"

namespace mg {

void registerIoNodes(NodeRegistry& registry) {
    (void)registry;
}

}  // namespace mg

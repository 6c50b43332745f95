#include "editor_app.h"
#include "graph/allocator.h"

int main(int argc, char** argv) {
    mg::configureAllocator();
    return mg::runEditor(argc, argv);
}

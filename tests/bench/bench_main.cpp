// mesograph-bench's main: the allocator set up as in mesograph-cli and the editor, so the
// numbers are what users get.
#include <benchmark/benchmark.h>

#include "graph/allocator.h"

int main(int argc, char** argv) {
    mg::configureAllocator();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}

#pragma once
// Process-wide allocator settings for programs that evaluate graphs (CLI, editor, benchmarks).

namespace mg {

// Makes freed image-sized buffers reusable without page faults. glibc serves blocks above its
// mmap threshold with fresh mappings and returns freed heap tops to the system, so every
// evaluation re-faults its output images page by page: on the 2-core VMs that cost as much as
// a pass of the algorithms (crack.voronoi at 1024²: a fifth of the time in slow phases).
// Here blocks up to 32 MiB (glibc's cap) come from the heap and up to 256 MiB of freed heap
// per arena is kept for reuse. Larger blocks (BTFs, 1024² feature stacks) are still mapped.
// Call once at start-up, before threads start. No effect without glibc.
void configureAllocator();

}  // namespace mg

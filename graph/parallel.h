#pragma once
// The one place that owns threading for algorithms: a persistent pool and ParallelFor helpers
// over index ranges, rows and tiles. Work is split into fixed chunks that do not depend on the
// thread count, so any per-chunk computation is deterministic for any number of threads.
#include <cstdint>
#include <functional>

#include "cancel.h"

namespace mg {

// Number of threads used by parallelFor (including the calling thread). Defaults to the
// hardware concurrency; the CLI's --threads and the tests change it.
void setThreadCount(int n);
int threadCount();

// Calls body(begin, end) on disjoint sub-ranges covering [begin, end), each at most `grain`
// long, possibly concurrently. Returns when all are done. Each thread starts on its own
// contiguous share of the range (the calling thread on the first) and helps with the others'
// once it is through, so successive passes over the same range find most of their data in the
// cache of the thread that wrote it. Nested calls from inside a body run
// serially on the calling thread. If `cancel` is given it is polled between chunks and
// Cancelled is thrown after the running chunks finish. Exceptions from bodies are rethrown.
void parallelFor(int64_t begin, int64_t end, int64_t grain,
                 const std::function<void(int64_t, int64_t)>& body,
                 const CancelToken* cancel = nullptr);

// Row-parallel loop over an image of `height` rows: body(y0, y1).
inline void parallelForRows(int height, const std::function<void(int, int)>& body,
                            const CancelToken* cancel = nullptr, int rowsPerChunk = 8) {
    parallelFor(0, height, rowsPerChunk,
                [&](int64_t a, int64_t b) { body(int(a), int(b)); }, cancel);
}

// Tile-parallel loop: body(x0, y0, x1, y1) for tiles of tileSize×tileSize.
void parallelForTiles(int width, int height, int tileSize,
                      const std::function<void(int, int, int, int)>& body,
                      const CancelToken* cancel = nullptr);

}  // namespace mg

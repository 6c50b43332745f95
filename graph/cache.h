#pragma once
// ValueCache: the memory-bounded LRU of node results, keyed by the recipe hash that the
// evaluator computes (node type, version, parameters, upstream hashes). Shared by every
// evaluation of a session; thread-safe.
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "data.h"

namespace mg {

// All outputs of one node computation.
struct NodeOutputs {
    std::map<std::string, DataPtr> ports;
    size_t memoryBytes() const;
};
using NodeOutputsPtr = std::shared_ptr<const NodeOutputs>;

struct CacheStats {
    uint64_t hits = 0, misses = 0, insertions = 0, evictions = 0;
    size_t entries = 0, bytes = 0, budget = 0;
};

class ValueCache {
public:
    explicit ValueCache(size_t budgetBytes = size_t(2) << 30);

    NodeOutputsPtr find(uint64_t key);  // counts a hit or miss and marks the entry recent
    bool contains(uint64_t key) const;  // no side effects
    // Inserts and evicts least recently used entries beyond the budget. A value larger than the
    // whole budget is not kept.
    void insert(uint64_t key, NodeOutputsPtr value);
    void setBudget(size_t bytes);
    void clear();
    CacheStats stats() const;

private:
    void evictLocked();
    struct Entry {
        NodeOutputsPtr value;
        size_t bytes;
        std::list<uint64_t>::iterator lruPos;
    };
    mutable std::mutex mutex_;
    std::unordered_map<uint64_t, Entry> entries_;
    std::list<uint64_t> lru_;  // front = most recent
    size_t budget_, bytes_ = 0;
    CacheStats stats_;
};

}  // namespace mg

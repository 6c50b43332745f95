#include "cache.h"

#include <set>

namespace mg {

size_t NodeOutputs::memoryBytes() const {
    // Two ports may share one value (a pass-through); count it once.
    std::set<const Data*> seen;
    size_t n = sizeof(*this);
    for (const auto& [name, v] : ports)
        if (v && seen.insert(v.get()).second) n += v->memoryBytes();
    return n;
}

ValueCache::ValueCache(size_t budgetBytes) : budget_(budgetBytes) {}

NodeOutputsPtr ValueCache::find(uint64_t key) {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end()) {
        ++stats_.misses;
        return nullptr;
    }
    ++stats_.hits;
    lru_.splice(lru_.begin(), lru_, it->second.lruPos);
    return it->second.value;
}

bool ValueCache::contains(uint64_t key) const {
    std::lock_guard lock(mutex_);
    return entries_.count(key) != 0;
}

void ValueCache::insert(uint64_t key, NodeOutputsPtr value) {
    if (!value) return;
    const size_t bytes = value->memoryBytes();
    std::lock_guard lock(mutex_);
    if (bytes > budget_) return;
    auto it = entries_.find(key);
    if (it != entries_.end()) {
        bytes_ -= it->second.bytes;
        lru_.erase(it->second.lruPos);
        entries_.erase(it);
    }
    lru_.push_front(key);
    entries_[key] = Entry{std::move(value), bytes, lru_.begin()};
    bytes_ += bytes;
    ++stats_.insertions;
    evictLocked();
}

void ValueCache::evictLocked() {
    while (bytes_ > budget_ && !lru_.empty()) {
        uint64_t key = lru_.back();
        lru_.pop_back();
        auto it = entries_.find(key);
        bytes_ -= it->second.bytes;
        entries_.erase(it);
        ++stats_.evictions;
    }
}

void ValueCache::setBudget(size_t bytes) {
    std::lock_guard lock(mutex_);
    budget_ = bytes;
    evictLocked();
}

void ValueCache::clear() {
    std::lock_guard lock(mutex_);
    entries_.clear();
    lru_.clear();
    bytes_ = 0;
}

CacheStats ValueCache::stats() const {
    std::lock_guard lock(mutex_);
    CacheStats s = stats_;
    s.entries = entries_.size();
    s.bytes = bytes_;
    s.budget = budget_;
    return s;
}

}  // namespace mg

#pragma once
// The source side of constraint synthesis — appearance-space PCA, the source's appearance image
// and the synthesis precomputation (runtime PCAs, k-coherence sets) — cached by content hash
// so that reopening a graph or changing only the target does not redo it:
//   - in memory: the last few sources of this process (a slider drag re-synthesizes at once);
//   - on disk: $XDG_CACHE_HOME/mesograph/synthesis/<key>.mgsyn (or ~/.cache/mesograph/...),
//     written atomically; a file is used only if its magic, version, key, size and payload hash
//     all check out and every stored coordinate lies inside the source, else it is rebuilt and
//     replaced. A cancelled build writes nothing.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "nodes/synthesis/appearance_space.h"
#include "nodes/synthesis/constraint_synthesis.h"

namespace mg {

struct SynthesisSource {
    NeighbourhoodPca appearance;  // features → appearance space
    Image sourceAppearance;       // the source's appearance image (D channels)
    SynthesisPrecompute precompute;
    size_t memoryBytes() const;
};

// Bumped whenever the layout or the algorithms behind a cached source change.
// 2: window modes keep 2× runtime axes; 3: k-coherence sets as texel indices, not packed (u, v)
inline constexpr uint32_t kSynthesisCacheVersion = 3;

std::filesystem::path synthesisCacheDir();
std::filesystem::path synthesisCachePath(uint64_t key);

std::string serializeSynthesisSource(const SynthesisSource& source, uint64_t key);
// Null when the bytes are not a valid cache file for `key` (wrong magic/version/key, truncated,
// corrupted payload, out-of-range content).
std::optional<SynthesisSource> deserializeSynthesisSource(const std::string& bytes, uint64_t key);

enum class SynthesisCacheOrigin { Memory, Disk, Built };

// The source for `key`: from memory, else from disk, else built by `build` (then stored on disk
// and in memory). A disk write failure is not fatal (the result is still returned).
std::shared_ptr<const SynthesisSource> cachedSynthesisSource(
    uint64_t key, const std::function<SynthesisSource()>& build,
    SynthesisCacheOrigin* origin = nullptr);

// Forgets the in-memory entries (tests; memory pressure).
void clearSynthesisMemoryCache();

}  // namespace mg

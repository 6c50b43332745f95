#include "nodes/synthesis/synthesis_cache.h"

#include <cstdlib>
#include <cstring>
#include <list>
#include <mutex>
#include <type_traits>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "graph/hash.h"

namespace mg {

namespace {

constexpr char kMagic[8] = {'M', 'G', 'S', 'Y', 'N', 'S', 'R', 'C'};
constexpr size_t kMemoryEntries = 4;

// Little-endian POD writer / bounds-checked reader (the project targets little-endian hosts,
// like the other binary formats).
class Writer {
public:
    template <typename T>
    void put(T v) {
        static_assert(std::is_trivially_copyable_v<T>);
        bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    template <typename T, typename Allocator>
    void putArray(const std::vector<T, Allocator>& v) {
        put<uint64_t>(v.size());
        bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    }
    void putString(const std::string& s) {
        put<uint32_t>(uint32_t(s.size()));
        bytes_.append(s);
    }
    std::string& bytes() { return bytes_; }

private:
    std::string bytes_;
};

struct Invalid {};

class Reader {
public:
    Reader(const char* p, size_t n) : p_(p), n_(n) {}
    template <typename T>
    T get() {
        T v;
        need(sizeof v);
        std::memcpy(&v, p_ + pos_, sizeof v);
        pos_ += sizeof v;
        return v;
    }
    // Into a std::vector, or another vector type such as an Image's PixelBuffer (read in
    // place instead of copied over).
    template <typename T, typename Vector = std::vector<T>>
    Vector getArray(size_t maxCount) {
        const uint64_t count = get<uint64_t>();
        if (count > maxCount) throw Invalid{};
        need(count * sizeof(T));
        Vector v(count);
        std::memcpy(v.data(), p_ + pos_, count * sizeof(T));
        pos_ += count * sizeof(T);
        return v;
    }
    std::string getString() {
        const uint32_t n = get<uint32_t>();
        need(n);
        std::string s(p_ + pos_, n);
        pos_ += n;
        return s;
    }
    bool atEnd() const { return pos_ == n_; }

private:
    void need(size_t k) {
        if (k > n_ - pos_) throw Invalid{};
    }
    const char* p_;
    size_t n_, pos_ = 0;
};

void putPca(Writer& w, const NeighbourhoodPca& p) {
    w.put<int32_t>(p.channels);
    w.put<uint64_t>(p.offsets.size());
    for (const Offset& o : p.offsets) {
        w.put<int32_t>(o.dx);
        w.put<int32_t>(o.dy);
    }
    w.putArray(p.channelWeights);
    w.putArray(p.channelMean);
    w.put<int32_t>(p.dims);
    w.putArray(p.basis);
    w.putArray(p.eigenvalues);
    w.put<double>(p.totalVariance);
}

NeighbourhoodPca getPca(Reader& r) {
    NeighbourhoodPca p;
    p.channels = r.get<int32_t>();
    const uint64_t offsets = r.get<uint64_t>();
    if (p.channels < 1 || p.channels > 4096 || offsets < 1 || offsets > 4096) throw Invalid{};
    for (uint64_t i = 0; i < offsets; ++i) {
        const int dx = r.get<int32_t>(), dy = r.get<int32_t>();
        p.offsets.push_back({dx, dy});
    }
    p.channelWeights = r.getArray<float>(size_t(p.channels));
    p.channelMean = r.getArray<float>(size_t(p.channels));
    p.dims = r.get<int32_t>();
    if (p.dims < 1 || p.dims > p.inputSize()) throw Invalid{};
    p.basis = r.getArray<float>(size_t(p.dims) * p.inputSize());
    p.eigenvalues = r.getArray<float>(size_t(p.dims));
    p.totalVariance = r.get<double>();
    if (int(p.channelWeights.size()) != p.channels || int(p.channelMean.size()) != p.channels ||
        p.basis.size() != size_t(p.dims) * p.inputSize() || int(p.eigenvalues.size()) != p.dims)
        throw Invalid{};
    return p;
}

std::mutex& memoryMutex() {
    static std::mutex m;
    return m;
}
std::list<std::pair<uint64_t, std::shared_ptr<const SynthesisSource>>>& memoryEntries() {
    static std::list<std::pair<uint64_t, std::shared_ptr<const SynthesisSource>>> entries;
    return entries;
}

std::string hexKey(uint64_t key) {
    static const char* digits = "0123456789abcdef";
    std::string s(16, '0');
    for (int i = 15; i >= 0; --i, key >>= 4) s[i] = digits[key & 15];
    return s;
}

}  // namespace

size_t SynthesisSource::memoryBytes() const {
    return sizeof(*this) + sourceAppearance.memoryBytes() + precompute.memoryBytes() +
           appearance.basis.size() * sizeof(float);
}

std::filesystem::path synthesisCacheDir() {
    std::filesystem::path base;
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
        base = xdg;
    else if (const char* home = std::getenv("HOME"); home && *home)
        base = std::filesystem::path(home) / ".cache";
    else
        base = std::filesystem::temp_directory_path();
    return base / "mesograph" / "synthesis";
}

std::filesystem::path synthesisCachePath(uint64_t key) {
    return synthesisCacheDir() / (hexKey(key) + ".mgsyn");
}

std::string serializeSynthesisSource(const SynthesisSource& s, uint64_t key) {
    Writer w;
    putPca(w, s.appearance);
    const Image& app = s.sourceAppearance;
    w.put<int32_t>(app.width());
    w.put<int32_t>(app.height());
    w.put<int32_t>(app.channelCount());
    for (const auto& name : app.channelNames()) w.putString(name);
    w.putArray(app.pixels());
    const SynthesisPrecompute& p = s.precompute;
    w.put<int32_t>(p.width);
    w.put<int32_t>(p.height);
    w.put<int32_t>(p.dims);
    w.put<int32_t>(p.paddedDims);
    w.put<int32_t>(p.runtimePaddedDims);
    w.put<int32_t>(int32_t(p.params.neighbourhood));
    w.put<int32_t>(p.params.k);
    w.put<int32_t>(p.params.runtimeDims);
    w.put<int32_t>(p.params.maxLevels);
    w.put<int32_t>(p.params.guidanceBins);
    w.put<int32_t>(p.params.guidanceEntries);
    w.put<int32_t>(int32_t(p.levels.size()));
    for (const SynthesisLevel& l : p.levels) {
        putPca(w, l.runtimePca);
        w.putArray(l.runtime);
        w.putArray(l.kCoherence);
    }
    const std::string payload = std::move(w.bytes());
    Writer header;
    header.bytes().append(kMagic, sizeof kMagic);
    header.put<uint32_t>(kSynthesisCacheVersion);
    header.put<uint64_t>(key);
    header.put<uint64_t>(payload.size());
    header.put<uint64_t>(Hasher().bytes(payload.data(), payload.size()).value());
    return header.bytes() + payload;
}

std::optional<SynthesisSource> deserializeSynthesisSource(const std::string& bytes,
                                                          uint64_t key) {
    try {
        Reader h(bytes.data(), bytes.size());
        char magic[8];
        for (char& c : magic) c = h.get<char>();
        if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) return std::nullopt;
        if (h.get<uint32_t>() != kSynthesisCacheVersion) return std::nullopt;
        if (h.get<uint64_t>() != key) return std::nullopt;
        const uint64_t size = h.get<uint64_t>();
        const uint64_t hash = h.get<uint64_t>();
        const size_t headerSize = sizeof kMagic + 4 + 3 * 8;
        if (bytes.size() != headerSize + size) return std::nullopt;
        const char* payload = bytes.data() + headerSize;
        if (Hasher().bytes(payload, size).value() != hash) return std::nullopt;

        Reader r(payload, size);
        SynthesisSource s;
        s.appearance = getPca(r);
        const int W = r.get<int32_t>(), H = r.get<int32_t>(), C = r.get<int32_t>();
        if (W < 4 || H < 4 || W > 65535 || H > 65535 || C < 1 || C > 16) return std::nullopt;
        std::vector<std::string> names;
        for (int c = 0; c < C; ++c) names.push_back(r.getString());
        s.sourceAppearance = Image(W, H, names);
        const size_t N = size_t(W) * H;
        PixelBuffer pixels = r.getArray<float, PixelBuffer>(N * C);
        if (pixels.size() != N * C) return std::nullopt;
        s.sourceAppearance.pixels() = std::move(pixels);

        SynthesisPrecompute& p = s.precompute;
        p.width = r.get<int32_t>();
        p.height = r.get<int32_t>();
        p.dims = r.get<int32_t>();
        p.paddedDims = r.get<int32_t>();
        p.runtimePaddedDims = r.get<int32_t>();
        const int mode = r.get<int32_t>();
        if (p.width != W || p.height != H || p.dims != C || mode < 0 || mode > 2 ||
            (p.paddedDims != 8 && p.paddedDims != 16) || p.paddedDims < C ||
            (p.runtimePaddedDims != 8 && p.runtimePaddedDims != 16))
            return std::nullopt;
        p.params.neighbourhood = SynthesisNeighbourhood(mode);
        p.params.k = r.get<int32_t>();
        p.params.runtimeDims = r.get<int32_t>();
        p.params.maxLevels = r.get<int32_t>();
        p.params.guidanceBins = r.get<int32_t>();
        p.params.guidanceEntries = r.get<int32_t>();
        if (p.params.k < 1 || p.params.k > 64 || p.params.guidanceBins < 1 ||
            p.params.guidanceBins > 64 || p.params.guidanceEntries < 0 ||
            p.params.guidanceEntries > 16)
            return std::nullopt;
        const int levels = r.get<int32_t>();
        if (levels < 1 || levels > 16 || (1 << (levels - 1)) > std::min(W, H))
            return std::nullopt;
        p.levels.resize(levels);
        for (SynthesisLevel& l : p.levels) {
            l.runtimePca = getPca(r);
            if (l.runtimePca.channels != C || l.runtimePca.dims > p.runtimePaddedDims)
                return std::nullopt;
            l.runtime = r.getArray<float>(N * p.runtimePaddedDims);
            l.kCoherence = r.getArray<int32_t>(N * p.params.k);
            if (l.runtime.size() != N * p.runtimePaddedDims ||
                l.kCoherence.size() != N * size_t(p.params.k))
                return std::nullopt;
            for (int32_t i : l.kCoherence)
                if (i < 0 || size_t(i) >= N) return std::nullopt;
        }
        if (!r.atEnd()) return std::nullopt;
        if (s.appearance.dims != C) return std::nullopt;
        rebuildDerivedLevelData(p, s.sourceAppearance);
        return s;
    } catch (const Invalid&) {
        return std::nullopt;
    } catch (const Error&) {
        return std::nullopt;
    }
}

std::shared_ptr<const SynthesisSource> cachedSynthesisSource(
    uint64_t key, const std::function<SynthesisSource()>& build, SynthesisCacheOrigin* origin) {
    {
        std::lock_guard lock(memoryMutex());
        auto& entries = memoryEntries();
        for (auto it = entries.begin(); it != entries.end(); ++it)
            if (it->first == key) {
                entries.splice(entries.begin(), entries, it);
                if (origin) *origin = SynthesisCacheOrigin::Memory;
                return it->second;
            }
    }
    std::shared_ptr<const SynthesisSource> result;
    const std::filesystem::path path = synthesisCachePath(key);
    std::error_code ec;
    if (std::filesystem::is_regular_file(path, ec)) {
        try {
            if (auto loaded = deserializeSynthesisSource(readFile(path), key)) {
                result = std::make_shared<const SynthesisSource>(std::move(*loaded));
                if (origin) *origin = SynthesisCacheOrigin::Disk;
            }
        } catch (const Error&) {
            // unreadable: rebuild below
        }
    }
    if (!result) {
        result = std::make_shared<const SynthesisSource>(build());  // Cancelled propagates
        if (origin) *origin = SynthesisCacheOrigin::Built;
        try {
            std::filesystem::create_directories(path.parent_path());
            writeFileAtomic(path, serializeSynthesisSource(*result, key));
        } catch (const std::exception&) {
            // A read-only or full cache directory only costs the next run a rebuild.
        }
    }
    std::lock_guard lock(memoryMutex());
    auto& entries = memoryEntries();
    entries.emplace_front(key, result);
    while (entries.size() > kMemoryEntries) entries.pop_back();
    return result;
}

void clearSynthesisMemoryCache() {
    std::lock_guard lock(memoryMutex());
    memoryEntries().clear();
}

}  // namespace mg

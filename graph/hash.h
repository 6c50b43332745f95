#pragma once
// 64-bit content/recipe hashing. Used for cache keys (node type + version + parameters +
// upstream hashes) and for content hashes of values. Stable across runs and platforms
// (explicit little-endian byte feeding), so it may key on-disk caches too.
#include <cstdint>
#include <cstring>
#include <string_view>
#include <type_traits>

namespace mg {

class Hasher {
public:
    Hasher& bytes(const void* data, size_t size) {
        const auto* p = static_cast<const unsigned char*>(data);
        // Process 8 bytes at a time with a strong 64-bit mixer (wyhash/splitmix style).
        while (size >= 8) {
            uint64_t w;
            std::memcpy(&w, p, 8);
            mix(w);
            p += 8;
            size -= 8;
        }
        uint64_t tail = 0;
        for (size_t i = 0; i < size; ++i) tail |= uint64_t(p[i]) << (8 * i);
        mix(tail ^ (uint64_t(size) << 56));
        return *this;
    }
    template <typename T>
        requires std::is_arithmetic_v<T>
    Hasher& add(T value) {
        if constexpr (std::is_floating_point_v<T>) {
            // Hash doubles so that a float parameter and its double storage hash alike.
            double d = double(value);
            if (d == 0.0) d = 0.0;  // -0 == +0
            return bytes(&d, sizeof d);
        } else {
            uint64_t v = uint64_t(int64_t(value));
            return bytes(&v, sizeof v);
        }
    }
    Hasher& add(std::string_view s) {
        add(uint64_t(s.size()));
        return bytes(s.data(), s.size());
    }
    Hasher& add(const char* s) { return add(std::string_view(s)); }

    uint64_t value() const { return finalize(state_ ^ (count_ * 0x9E3779B97F4A7C15ull)); }

private:
    static uint64_t finalize(uint64_t z) {
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    void mix(uint64_t w) {
        state_ = finalize(state_ ^ (w + 0x9E3779B97F4A7C15ull + (state_ << 6) + (state_ >> 2)));
        ++count_;
    }
    uint64_t state_ = 0x243F6A8885A308D3ull;
    uint64_t count_ = 0;
};

}  // namespace mg

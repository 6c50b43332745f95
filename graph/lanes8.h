#pragma once
// Eight float / int32 lanes for hot loops (GCC/Clang vector extensions): one AVX register in
// an AVX2 clone (`target_clones("avx2", "default")`), two SSE registers otherwise. Lanes are
// moved with memcpy (unaligned; no vector-typed function arguments or results, which would
// change the ABI between clones).
#include <cstdint>
#include <cstring>

namespace mg {

using Floats8 = float __attribute__((vector_size(32)));
using Ints8 = int32_t __attribute__((vector_size(32)));

template <typename Lanes, typename T>
inline void loadLanes(Lanes& v, const T* p) {
    std::memcpy(&v, p, sizeof v);
}
template <typename T, typename Lanes>
inline void storeLanes(T* p, const Lanes& v) {
    std::memcpy(p, &v, sizeof v);
}

}  // namespace mg

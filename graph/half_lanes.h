#pragma once
// Eight IEEE half floats (binary16) read as eight float lanes (graph/lanes8.h), exactly, with
// integer lane operations only: the same instructions as the surrounding kernel (an AVX2
// clone or baseline x86-64), no F16C needed, and the same result in every clone.
#include <cstdint>
#include <cstring>

#include "graph/lanes8.h"

namespace mg {

// Finite halves only (infinities and NaNs would come out as large finite floats). Subnormal
// halves convert exactly too, unless the processor flushes subnormal inputs to zero (MXCSR DAZ,
// off by default).
inline void loadHalfLanes(Floats8& f, const uint16_t* p) {
    using Shorts8 = uint16_t __attribute__((vector_size(16)));
    Shorts8 h;
    std::memcpy(&h, p, sizeof h);
    const Ints8 w = __builtin_convertvector(h, Ints8);
    const Ints8 sign = (w & 0x8000) << 16;
    // Exponent and mantissa moved into a float's fields read 2^-112 times the half's value
    // (a float subnormal for a half subnormal); the power-of-two product is exact.
    Floats8 magnitude;
    const Ints8 bits = (w & 0x7fff) << 13;
    std::memcpy(&magnitude, &bits, sizeof magnitude);
    magnitude *= 0x1p112f;
    Ints8 out;
    std::memcpy(&out, &magnitude, sizeof out);
    out |= sign;
    std::memcpy(&f, &out, sizeof f);
}

}  // namespace mg

#pragma once
// The synthesis jitter's rounding (Lefebvre & Hoppe 2005: S += round(h · jitter · ζ)).
#include <cstdint>

#include "graph/image.h"

namespace mg {

// A jitter offset in source texels: `amplitude` × ζ, ζ in [−1, 1] given by 24 random bits,
// rounded to the nearest integer. Each step rounds monotonically, so the offset never
// decreases as the bits grow and the offsets of bits 0 and 0xFFFFFF bound all others (the
// synthesis skips a level's jitter when both are 0).
inline int jitterOffset(float amplitude, uint64_t bits24) {
    const float z = float(bits24) / float(0xFFFFFF) * 2.0f - 1.0f;
    return floorToInt(amplitude * z + 0.5f);
}

}  // namespace mg

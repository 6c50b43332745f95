#pragma once
// Normalise: rescales each channel linearly so its minimum becomes `low` and its maximum `high`.
#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

// Per channel c with range [min_c, max_c] (non-finite values are ignored for the range and
// pass through unchanged): out = low + (in − min_c)·(high − low)/(max_c − min_c). A constant
// channel (min_c == max_c, or no finite value) becomes `low` everywhere. low > high is allowed
// (it also inverts). Throws mg::Error if low or high is not finite.
Image normalizeRange(const Image& in, float low = 0.0f, float high = 1.0f,
                     const CancelToken* cancel = nullptr);

}  // namespace mg

#pragma once
// Constant: a size × size single-channel image ("height") filled with one value.
#include "graph/image.h"

namespace mg {

inline Image constantImage(int size, float value) { return Image::single(size, size, "height", value); }

}  // namespace mg

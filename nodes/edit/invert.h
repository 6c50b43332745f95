#pragma once
// Invert: mirrors values about a pivot, out = 2·pivot − in (pivot 0.5 gives 1 − in, which turns
// a [0,1] heightfield's peaks into valleys and keeps its range).
#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

Image invert(const Image& in, float pivot = 0.5f, const CancelToken* cancel = nullptr);

}  // namespace mg

#include "invert.h"

#include <cmath>

#include "graph/error.h"
#include "nodes/edit/pointwise.h"

namespace mg {

Image invert(const Image& in, float pivot, const CancelToken* cancel) {
    if (!std::isfinite(pivot)) throw Error("invert: pivot must be finite");
    const float twice = 2.0f * pivot;
    return edit_detail::mapValues(in, cancel, [twice](float v) { return twice - v; });
}

}  // namespace mg

#include "coord_map.h"

#include <string>

#include "error.h"
#include "hash.h"

namespace mg {

CoordMap::CoordMap(int width, int height, int sourceWidth, int sourceHeight)
    : width_(width), height_(height), sourceWidth_(sourceWidth), sourceHeight_(sourceHeight) {
    if (width <= 0 || height <= 0 || sourceWidth <= 0 || sourceHeight <= 0)
        throw Error("coordinate map sizes must be positive");
    const size_t n = size_t(width) * size_t(height);
    u_.assign(n, 0.0f);
    v_.assign(n, 0.0f);
    material_.assign(n, 0);
}

size_t CoordMap::memoryBytes() const {
    return sizeof(*this) + u_.size() * (2 * sizeof(float) + sizeof(int32_t));
}

uint64_t CoordMap::contentHash() const {
    Hasher h;
    h.add("CoordMap").add(width_).add(height_).add(sourceWidth_).add(sourceHeight_);
    h.bytes(u_.data(), u_.size() * sizeof(float));
    h.bytes(v_.data(), v_.size() * sizeof(float));
    h.bytes(material_.data(), material_.size() * sizeof(int32_t));
    return h.value();
}

}  // namespace mg

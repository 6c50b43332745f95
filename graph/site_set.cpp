#include "site_set.h"

#include <cmath>

#include "hash.h"

namespace mg {

glm::vec2 Site::centroid() const {
    glm::vec2 c(0.0f);
    if (vertices.size() == 1) {
        c = vertices[0];
    } else {
        float total = 0.0f;
        glm::vec2 sum(0.0f);
        for (size_t i = 0; i + 1 < vertices.size(); ++i) {
            const glm::vec2 a = vertices[i], b = vertices[i + 1];
            const float len = std::hypot(b.x - a.x, b.y - a.y);
            sum += 0.5f * (a + b) * len;
            total += len;
        }
        c = total > 0.0f ? sum / total : vertices[0];
    }
    return {c.x - std::floor(c.x), c.y - std::floor(c.y)};
}

size_t SiteSet::memoryBytes() const {
    size_t n = sizeof(*this) + sites_.capacity() * sizeof(Site);
    for (const auto& s : sites_) n += s.vertices.capacity() * sizeof(glm::vec2);
    return n;
}

uint64_t SiteSet::contentHash() const {
    Hasher h;
    h.add("SiteSet").add(uint64_t(sites_.size()));
    for (const auto& s : sites_) {
        h.add(s.id).add(s.depth).add(uint64_t(s.vertices.size()));
        h.bytes(s.vertices.data(), s.vertices.size() * sizeof(glm::vec2));
    }
    return h.value();
}

}  // namespace mg

#pragma once
// Btf: a bidirectional texture function. For every texel an apparent BRDF sampled at a set of
// light and view directions (unit vectors in the local tangent frame, z up). Implementations:
// file-backed (memory-mapped), compressed models, synthesized views (coordinate map + source).
// This is the interface every BTF producer and consumer agrees on.
#include <glm/vec3.hpp>
#include <vector>

#include "data.h"

namespace mg {

struct AngularSampling {
    std::vector<glm::vec3> directions;  // unit vectors, z >= 0
    bool operator==(const AngularSampling&) const = default;
};

class Btf : public Data {
public:
    PortType portType() const override { return PortType::Btf; }

    virtual int width() const = 0;
    virtual int height() const = 0;
    virtual const AngularSampling& lights() const = 0;
    virtual const AngularSampling& views() const = 0;
    // Linear RGB reflectance at a texel for sampled light index l and view index v.
    virtual glm::vec3 value(int x, int y, int light, int view) const = 0;
};

using BtfPtr = std::shared_ptr<const Btf>;

}  // namespace mg

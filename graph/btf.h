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

// A weighted blend of direction pairs: Σ_k weight[k] · value(x, y, light[k], view[k]), summed
// in k order (renderers interpolating between sampled directions).
struct DirectionBlend {
    int count = 0;
    const int* light = nullptr;
    const int* view = nullptr;
    const float* weight = nullptr;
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
    // The blend at texels (x[i], y[i]), i < n, into out[i]. Renderers call it a row at a time;
    // stored BTFs and views override it to save a virtual call per value (with the same sums).
    virtual void blend(const int* x, const int* y, int n, const DirectionBlend& b,
                       glm::vec3* out) const {
        for (int i = 0; i < n; ++i) {
            glm::vec3 sum(0.0f);
            for (int k = 0; k < b.count; ++k)
                sum += b.weight[k] * value(x[i], y[i], b.light[k], b.view[k]);
            out[i] = sum;
        }
    }
};

using BtfPtr = std::shared_ptr<const Btf>;

}  // namespace mg

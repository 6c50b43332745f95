#include "nodes/btf/btf_data.h"

#include <algorithm>
#include <vector>

#include <glm/geometric.hpp>

#include "graph/error.h"
#include "graph/hash.h"
#include "graph/parallel.h"

namespace mg {

BtfData::BtfData(int width, int height, AngularSampling lights, AngularSampling views)
    : width_(width), height_(height), lights_(std::move(lights)), views_(std::move(views)) {
    if (width <= 0 || height <= 0) throw Error("BTF size must be positive");
    validateSampling(lights_, "BTF light sampling");
    validateSampling(views_, "BTF view sampling");
    values_.resize(size_t(width) * height *
                   abrdfValueCount(lights_.directions.size(), views_.directions.size()));
}

glm::vec3 BtfData::value(int x, int y, int light, int view) const {
    const half* p = abrdf(x, y) + pairOffset(light, view);
    return {float(p[0]), float(p[1]), float(p[2])};
}

void BtfData::blend(const int* x, const int* y, int n, const DirectionBlend& b,
                    glm::vec3* out) const {
    for (int i = 0; i < n; ++i) {
        const half* a = abrdf(x[i], y[i]);
        glm::vec3 sum(0.0f);
        for (int k = 0; k < b.count; ++k) {
            const half* p = a + pairOffset(b.light[k], b.view[k]);
            sum += b.weight[k] * glm::vec3(float(p[0]), float(p[1]), float(p[2]));
        }
        out[i] = sum;
    }
}

void BtfData::set(int x, int y, int light, int view, const glm::vec3& rgb) {
    half* p = abrdf(x, y) + pairOffset(light, view);
    p[0] = half(rgb.x);
    p[1] = half(rgb.y);
    p[2] = half(rgb.z);
}

size_t BtfData::memoryBytes() const {
    return sizeof(*this) + values_.size() * sizeof(half) +
           (lights_.directions.size() + views_.directions.size()) * sizeof(glm::vec3);
}

uint64_t BtfData::contentHash() const {
    Hasher h;
    h.add(width_).add(height_);
    for (const auto* s : {&lights_, &views_}) {
        h.add(uint64_t(s->directions.size()));
        h.bytes(s->directions.data(), s->directions.size() * sizeof(glm::vec3));
    }
    h.bytes(values_.data(), values_.size() * sizeof(half));
    return h.value();
}

uint64_t hashBtfContent(const Btf& btf) {
    Hasher h;
    h.add(btf.width()).add(btf.height());
    for (const auto* s : {&btf.lights(), &btf.views()}) {
        h.add(uint64_t(s->directions.size()));
        h.bytes(s->directions.data(), s->directions.size() * sizeof(glm::vec3));
    }
    const int nl = int(btf.lights().directions.size()), nv = int(btf.views().directions.size());
    for (int y = 0; y < btf.height(); ++y)
        for (int x = 0; x < btf.width(); ++x)
            for (int v = 0; v < nv; ++v)
                for (int l = 0; l < nl; ++l) {
                    glm::vec3 c = btf.value(x, y, l, v);
                    h.bytes(&c, sizeof c);
                }
    return h.value();
}

BtfInterpolator::BtfInterpolator(const Btf& btf) : btf_(btf), lightTri_(btf.lights()) {
    if (btf.views() == btf.lights()) {
        viewTri_ = &lightTri_;
    } else {
        ownViewTri_ = std::make_unique<HemisphereTriangulation>(btf.views());
        viewTri_ = ownViewTri_.get();
    }
}

glm::vec3 BtfInterpolator::sample(int x, int y, const glm::vec3& wi, const glm::vec3& wo) const {
    x = wrapIndex(x, btf_.width());
    y = wrapIndex(y, btf_.height());
    DirectionWeights lw = lightTri_.weights(wi), vw = viewTri_->weights(wo);
    glm::vec3 sum(0.0f);
    for (int j = 0; j < 3; ++j) {
        if (vw.weight[j] == 0.0f) continue;
        for (int i = 0; i < 3; ++i) {
            if (lw.weight[i] == 0.0f) continue;
            sum += (lw.weight[i] * vw.weight[j]) * btf_.value(x, y, lw.index[i], vw.index[j]);
        }
    }
    return sum;
}

Image btfSlice(const Btf& btf, const glm::vec3& wi, const glm::vec3& wo) {
    BtfInterpolator interp(btf);
    Image img(btf.width(), btf.height(), {"R", "G", "B"});
    parallelForRows(btf.height(), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < btf.width(); ++x) {
                glm::vec3 c = interp.sample(x, y, wi, wo);
                img.at(x, y, 0) = c.x;
                img.at(x, y, 1) = c.y;
                img.at(x, y, 2) = c.z;
            }
    });
    return img;
}

int nearestDirection(const AngularSampling& sampling, const glm::vec3& dir) {
    int best = 0;
    float bestDot = -2.0f;
    for (size_t i = 0; i < sampling.directions.size(); ++i) {
        float d = glm::dot(sampling.directions[i], dir);
        if (d > bestDot) bestDot = d, best = int(i);
    }
    return best;
}

Image btfFrontalImage(const Btf& btf) {
    const glm::vec3 up(0.0f, 0.0f, 1.0f);
    const int l = nearestDirection(btf.lights(), up), v = nearestDirection(btf.views(), up);
    const float one = 1.0f;
    return blendedBtfImage(btf, DirectionBlend{1, &l, &v, &one}, 1.0f);
}

Image blendedBtfImage(const Btf& btf, const DirectionBlend& blend, float scale,
                      const CancelToken* cancel) {
    const int w = btf.width();
    Image img = Image::uninitialised(w, btf.height(), {"R", "G", "B"});
    parallelForRows(
        btf.height(),
        [&](int y0, int y1) {
            std::vector<int> xs(w), ys(w);
            std::vector<glm::vec3> sums(w);
            for (int x = 0; x < w; ++x) xs[x] = x;
            for (int y = y0; y < y1; ++y) {
                std::fill(ys.begin(), ys.end(), y);
                btf.blend(xs.data(), ys.data(), w, blend, sums.data());
                float* r = img.row(0, y);
                float* g = img.row(1, y);
                float* b = img.row(2, y);
                for (int x = 0; x < w; ++x) {
                    r[x] = sums[x].x * scale;
                    g[x] = sums[x].y * scale;
                    b[x] = sums[x].z * scale;
                }
            }
        },
        cancel);
    return img;
}

}  // namespace mg

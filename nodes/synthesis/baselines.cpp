#include "nodes/synthesis/baselines.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <string>

#include "graph/error.h"
#include "graph/hash.h"
#include "graph/parallel.h"

namespace mg {

namespace {

Image heightFeature(const Image& height) {
    Image f = Image::single(height.width(), height.height(), "height");
    std::copy_n(height.channel(0), height.pixelCount(), f.channel(0));
    return f;
}

SynthesizedBaseline wrap(const BtfPtr& source, ConstraintSynthesisOutput out) {
    if (!source) throw Error("baseline synthesis: no source BTF");
    SynthesizedBaseline b;
    b.synthesis = std::move(out);
    b.btf = std::make_shared<const SynthesizedBtf>(
        std::make_shared<const CoordMap>(b.synthesis.result.coords), source);
    return b;
}

void checkHeights(const BtfPtr& source, const Image& sourceHeight, const Image& targetHeight) {
    if (!source) throw Error("baseline synthesis: no source BTF");
    if (sourceHeight.width() != source->width() || sourceHeight.height() != source->height())
        throw Error("baseline synthesis: the source height (" +
                    std::to_string(sourceHeight.width()) + "x" +
                    std::to_string(sourceHeight.height()) + ") does not match the source BTF (" +
                    std::to_string(source->width()) + "x" + std::to_string(source->height()) + ")");
    if (sourceHeight.channelCount() < 1 || targetHeight.channelCount() < 1 || targetHeight.empty())
        throw Error("baseline synthesis: empty heightfield");
}

}  // namespace

SynthesizedBaseline fullFeatureSynthesis(const BtfPtr& source, const Image& sourceHeight,
                                         const Image& targetHeight,
                                         const ConstraintSynthesisOptions& options,
                                         const CancelToken* cancel) {
    checkHeights(source, sourceHeight, targetHeight);
    return wrap(source, runConstraintSynthesis(sourceHeight, nullptr, targetHeight, nullptr,
                                               options, cancel));
}

SynthesizedBaseline heightOnlySynthesis(const BtfPtr& source, const Image& sourceHeight,
                                        const Image& targetHeight,
                                        const ConstraintSynthesisOptions& options,
                                        const CancelToken* cancel) {
    checkHeights(source, sourceHeight, targetHeight);
    const Image sf = heightFeature(sourceHeight), tf = heightFeature(targetHeight);
    return wrap(source,
                runConstraintSynthesis(sourceHeight, &sf, targetHeight, &tf, options, cancel));
}

SynthesizedBaseline unconstrainedSynthesis(const BtfPtr& source, const Image& sourceHeight,
                                           const Image& targetHeight,
                                           const ConstraintSynthesisOptions& options,
                                           const CancelToken* cancel) {
    checkHeights(source, sourceHeight, targetHeight);
    ConstraintSynthesisOptions free = options;
    free.synthesis.guidance = 0.0f;
    return wrap(source,
                runConstraintSynthesis(sourceHeight, nullptr, targetHeight, nullptr, free, cancel));
}

AverageAbrdf averageAbrdf(const Btf& btf, const CancelToken* cancel) {
    const int w = btf.width(), h = btf.height();
    const int nl = int(btf.lights().directions.size()), nv = int(btf.views().directions.size());
    if (w <= 0 || h <= 0 || nl == 0 || nv == 0) throw Error("average BRDF: empty BTF");
    const size_t pairs = size_t(nl) * nv;
    // One partial sum per fixed row chunk, added in chunk order: the same result for any
    // thread count.
    constexpr int kRows = 8;
    const int chunks = (h + kRows - 1) / kRows;
    std::vector<std::vector<double>> partial(chunks);
    parallelFor(
        0, chunks, 1,
        [&](int64_t c0, int64_t c1) {
            for (int64_t c = c0; c < c1; ++c) {
                std::vector<double> sum(pairs * 3, 0.0);
                const int y1 = std::min(h, int(c + 1) * kRows);
                for (int y = int(c) * kRows; y < y1; ++y)
                    for (int x = 0; x < w; ++x)
                        for (int v = 0; v < nv; ++v)
                            for (int l = 0; l < nl; ++l) {
                                const glm::vec3 rgb = btf.value(x, y, l, v);
                                double* s = sum.data() + (size_t(v) * nl + l) * 3;
                                s[0] += rgb.x, s[1] += rgb.y, s[2] += rgb.z;
                            }
                partial[c] = std::move(sum);
            }
        },
        cancel);
    AverageAbrdf avg;
    avg.lights = btf.lights();
    avg.views = btf.views();
    std::vector<double> total(pairs * 3, 0.0);
    for (const auto& p : partial)
        for (size_t i = 0; i < total.size(); ++i) total[i] += p[i];
    avg.values.resize(total.size());
    const double n = double(w) * double(h);
    for (size_t i = 0; i < total.size(); ++i) avg.values[i] = float(total[i] / n);
    return avg;
}

Image heightfieldNormals(const Image& height, float scale) {
    if (height.empty() || height.channelCount() < 1)
        throw Error("heightfield normals: empty heightfield");
    if (!std::isfinite(scale) || scale < 0.0f)
        throw Error("heightfield normals: scale must be finite and >= 0");
    const int w = height.width(), h = height.height();
    Image out(w, h, {"normal.x", "normal.y", "normal.z"});
    parallelForRows(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                // Scale the samples first, as acquisition does (same rounding).
                auto at = [&](int xx, int yy) { return height.atWrapped(xx, yy) * scale; };
                const glm::vec3 n =
                    glm::normalize(glm::vec3(-0.5f * (at(x + 1, y) - at(x - 1, y)),
                                             -0.5f * (at(x, y + 1) - at(x, y - 1)), 1.0f));
                out.at(x, y, 0) = n.x, out.at(x, y, 1) = n.y, out.at(x, y, 2) = n.z;
            }
    });
    return out;
}

TiltedFrame::TiltedFrame(const glm::vec3& normal) : n(normal) {
    const float k = 1.0f / (1.0f + n.z);
    t = glm::vec3(1.0f - n.x * n.x * k, -n.x * n.y * k, -n.x);
    b = glm::vec3(-n.x * n.y * k, 1.0f - n.y * n.y * k, -n.y);
}

glm::vec3 TiltedFrame::toLocal(const glm::vec3& w) const {
    return {glm::dot(t, w), glm::dot(b, w), glm::dot(n, w)};
}

NormalMappedBtf::NormalMappedBtf(std::shared_ptr<const AverageAbrdf> average, Image normals)
    : average_(std::move(average)),
      normals_(std::move(normals)),
      lightTri_(average_ ? average_->lights : AngularSampling{}),
      viewTri_(average_ ? average_->views : AngularSampling{}) {
    if (!average_ || average_->lights.directions.empty() || average_->views.directions.empty())
        throw Error("normal mapping: empty average BRDF");
    if (average_->values.size() !=
        average_->lights.directions.size() * average_->views.directions.size() * 3)
        throw Error("normal mapping: the average BRDF has the wrong number of values");
    if (normals_.channelCount() != 3 || normals_.empty())
        throw Error("normal mapping: the normal map needs 3 channels (normal.x, .y, .z)");
}

glm::vec3 NormalMappedBtf::evaluate(int x, int y, const glm::vec3& wi, const glm::vec3& wo) const {
    x = wrapIndex(x, normals_.width());
    y = wrapIndex(y, normals_.height());
    const glm::vec3 n(normals_.at(x, y, 0), normals_.at(x, y, 1), normals_.at(x, y, 2));
    glm::vec3 li = wi, lo = wo;
    // A flat texel reads the average at the sampled directions themselves (exact, no rounding
    // through the rotation).
    if (!(n.x == 0.0f && n.y == 0.0f)) {
        const TiltedFrame frame(n);
        li = frame.toLocal(wi);
        lo = frame.toLocal(wo);
    }
    if (li.z <= 0.0f) return glm::vec3(0.0f);
    const DirectionWeights lw = lightTri_.weights(li), vw = viewTri_.weights(lo);
    glm::vec3 sum(0.0f);
    for (int j = 0; j < 3; ++j) {
        if (vw.weight[j] == 0.0f) continue;
        for (int i = 0; i < 3; ++i) {
            if (lw.weight[i] == 0.0f) continue;
            sum += (lw.weight[i] * vw.weight[j]) * average_->value(lw.index[i], vw.index[j]);
        }
    }
    return sum;
}

glm::vec3 NormalMappedBtf::value(int x, int y, int light, int view) const {
    return evaluate(x, y, average_->lights.directions[light], average_->views.directions[view]);
}

size_t NormalMappedBtf::memoryBytes() const {
    return sizeof(*this) + normals_.memoryBytes() + average_->values.size() * sizeof(float);
}

uint64_t NormalMappedBtf::contentHash() const {
    Hasher h;
    h.add("NormalMappedBtf").add(normals_.contentHash());
    h.bytes(average_->values.data(), average_->values.size() * sizeof(float));
    for (const auto* s : {&average_->lights, &average_->views})
        for (const auto& d : s->directions) h.add(d.x).add(d.y).add(d.z);
    return h.value();
}

std::shared_ptr<const NormalMappedBtf> normalMappedBtf(const Btf& source, const Image& targetHeight,
                                                       float scale, const CancelToken* cancel) {
    auto avg = std::make_shared<const AverageAbrdf>(averageAbrdf(source, cancel));
    return std::make_shared<const NormalMappedBtf>(avg, heightfieldNormals(targetHeight, scale));
}

}  // namespace mg

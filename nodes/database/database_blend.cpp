#include "nodes/database/database_blend.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>

#include "graph/error.h"
#include "graph/hash.h"
#include "graph/parallel.h"
#include "nodes/features/mesostructure.h"
#include "nodes/synthesis/appearance_space.h"
#include "nodes/synthesis/constraint_synthesis.h"

namespace mg {

std::vector<float> traitBlendWeights(const std::vector<std::vector<float>>& scores,
                                     const std::vector<float>& traitValues, float kernelWidth,
                                     float threshold) {
    if (scores.empty()) throw Error("blend: the database has no materials");
    if (!(kernelWidth > 0)) throw Error("parameter 'kernel_width' must be > 0");
    const size_t n = scores.size();
    std::vector<double> logK(n);
    for (size_t i = 0; i < n; ++i) {
        if (scores[i].size() != traitValues.size())
            throw Error("blend: trait count mismatch");
        double d2 = 0;
        for (size_t t = 0; t < traitValues.size(); ++t) {
            const double d = double(traitValues[t]) - double(scores[i][t]);
            d2 += d * d;
        }
        logK[i] = -d2 / (2.0 * double(kernelWidth) * double(kernelWidth));
    }
    // Normalise in log space so that a narrow kernel far from every material still works.
    const double top = *std::max_element(logK.begin(), logK.end());
    std::vector<double> w(n);
    double sum = 0;
    for (size_t i = 0; i < n; ++i) sum += (w[i] = std::exp(logK[i] - top));
    const size_t best = size_t(std::max_element(logK.begin(), logK.end()) - logK.begin());
    double kept = 0;
    for (size_t i = 0; i < n; ++i) {
        w[i] /= sum;
        if (w[i] < double(threshold) && i != best) w[i] = 0;
        kept += w[i];
    }
    std::vector<float> out(n);
    for (size_t i = 0; i < n; ++i) out[i] = float(w[i] / kept);
    return out;
}

namespace {

std::atomic<uint64_t> gSynthesisCount{0}, gPrecomputeCount{0};

// The source side of one material's synthesis: appearance projection and precompute.
struct SourceModel {
    NeighbourhoodPca pca;
    std::vector<float> weights;
    SynthesisPrecompute pre;
};

// A small process-wide cache of shared values keyed by 64-bit hashes (FIFO beyond capacity).
template <typename T>
class SharedCache {
public:
    explicit SharedCache(size_t capacity) : capacity_(capacity) {}
    std::shared_ptr<const T> find(uint64_t key) {
        std::lock_guard lock(mutex_);
        auto it = map_.find(key);
        return it == map_.end() ? nullptr : it->second;
    }
    void insert(uint64_t key, std::shared_ptr<const T> value) {
        std::lock_guard lock(mutex_);
        if (map_.emplace(key, std::move(value)).second) order_.push_back(key);
        while (order_.size() > capacity_) {
            map_.erase(order_.front());
            order_.pop_front();
        }
    }
    void clear() {
        std::lock_guard lock(mutex_);
        map_.clear();
        order_.clear();
    }

private:
    std::mutex mutex_;
    size_t capacity_;
    std::map<uint64_t, std::shared_ptr<const T>> map_;
    std::deque<uint64_t> order_;
};

SharedCache<SourceModel>& sourceCache() {
    static SharedCache<SourceModel> cache(32);
    return cache;
}
SharedCache<CoordMap>& synthesisCache() {
    static SharedCache<CoordMap> cache(64);
    return cache;
}

MesostructureParams featureParams(const DatabaseSynthesisParams& p) {
    MesostructureParams m;
    m.azimuths = p.azimuths;
    m.scale = 1.0f;  // heightfields are in texels
    return m;
}

std::shared_ptr<const SourceModel> sourceModel(const BtfDatabasePtr& db, int material,
                                               const DatabaseSynthesisParams& p,
                                               const CancelToken* cancel) {
    const uint64_t key = Hasher()
                             .add("db-source")
                             .add(db->contentHash())
                             .add(material)
                             .add(p.window)
                             .add(p.dims)
                             .add(p.azimuths)
                             .value();
    if (auto hit = sourceCache().find(key)) return hit;
    const Image* height = db->heightfield(material);
    if (!height)
        throw Error("material '" + db->material(material).name +
                    "' of the database stores no heightfield to synthesize from");
    auto model = std::make_shared<SourceModel>();
    const Image features = computeMesostructureFeatures(*height, featureParams(p), cancel);
    std::vector<int> group(size_t(features.channelCount()), 2);
    group[0] = 0;
    for (int c = 1; c <= 3; ++c) group[size_t(c)] = 1;
    model->weights = groupBalancedWeights(features, group, {1.0f, 1.0f, 1.0f});
    AppearanceSpaceParams ap;
    ap.window = p.window;
    ap.dims = p.dims;
    ap.weights = model->weights;
    model->pca = computeAppearanceSpace(features, ap, cancel);
    const Image appearance = projectNeighbourhoods(model->pca, features, 1, cancel);
    model->pre = precomputeSynthesis(appearance, SynthesisPrecomputeParams{}, cancel);
    ++gPrecomputeCount;
    sourceCache().insert(key, model);
    return model;
}

}  // namespace

uint64_t databaseSynthesisComputeCount() { return gSynthesisCount.load(); }
uint64_t databasePrecomputeCount() { return gPrecomputeCount.load(); }
void clearDatabaseSynthesisCache() {
    sourceCache().clear();
    synthesisCache().clear();
}

std::shared_ptr<const CoordMap> synthesizeDatabaseMaterial(const BtfDatabasePtr& db, int material,
                                                           const Image& target,
                                                           const DatabaseSynthesisParams& p,
                                                           const CancelToken* cancel) {
    if (material < 0 || material >= db->materialCount())
        throw Error("blend: no material " + std::to_string(material));
    const uint64_t key = Hasher()
                             .add("db-synthesis")
                             .add(db->contentHash())
                             .add(material)
                             .add(target.contentHash())
                             .add(p.window)
                             .add(p.dims)
                             .add(p.azimuths)
                             .add(p.guidance)
                             .add(p.seed)
                             .value();
    if (auto hit = synthesisCache().find(key)) return hit;
    auto model = sourceModel(db, material, p, cancel);
    const Image targetFeatures = computeMesostructureFeatures(target, featureParams(p), cancel);
    const Image targetAppearance = projectNeighbourhoods(model->pca, targetFeatures, 1, cancel);
    SynthesisParams sp;
    sp.guidance = p.guidance;
    sp.seed = p.seed;
    SynthesisResult r = synthesize(model->pre, targetAppearance, sp, cancel);
    auto coords = std::make_shared<const CoordMap>(std::move(r.coords));
    ++gSynthesisCount;
    synthesisCache().insert(key, coords);
    return coords;
}

BlendedDatabaseBtf::BlendedDatabaseBtf(BtfDatabasePtr db, std::vector<Layer> layers)
    : db_(std::move(db)), layers_(std::move(layers)) {
    if (layers_.empty()) throw Error("blend: no active material");
    width_ = layers_[0].coords->width();
    height_ = layers_[0].coords->height();
    Hasher h;
    h.add("db-blend").add(db_->contentHash());
    for (auto& layer : layers_) {
        const CoordMap& c = *layer.coords;
        if (c.width() != width_ || c.height() != height_)
            throw Error("blend: coordinate maps of different sizes");
        const auto& mi = db_->material(layer.material);
        layer.texel.resize(size_t(width_) * height_);
        for (size_t i = 0; i < layer.texel.size(); ++i) {
            const int u = wrapIndex(int(std::lround(c.uPlane()[i])), mi.width);
            const int v = wrapIndex(int(std::lround(c.vPlane()[i])), mi.height);
            layer.texel[i] = uint32_t(size_t(v) * mi.width + u);
        }
        h.add(layer.material).add(layer.weight).add(c.contentHash());
    }
    hash_ = h.value();
}

glm::vec3 BlendedDatabaseBtf::value(int x, int y, int light, int view) const {
    const size_t i = size_t(wrapIndex(y, height_)) * width_ + wrapIndex(x, width_);
    glm::vec3 sum(0.0f);
    for (const auto& layer : layers_)
        sum += layer.weight * db_->valueAtIndex(layer.material, layer.texel[i], light, view);
    return sum;
}

size_t BlendedDatabaseBtf::memoryBytes() const {
    size_t bytes = sizeof(*this);
    for (const auto& l : layers_) bytes += l.texel.size() * sizeof(uint32_t);
    return bytes;
}

std::shared_ptr<const BlendedDatabaseBtf> blendDatabase(
    const BtfDatabasePtr& db, const Image& target, const std::vector<float>& traitValues,
    float kernelWidth, float threshold, const DatabaseSynthesisParams& params,
    std::vector<float>* weightsOut, const CancelToken* cancel) {
    std::vector<std::vector<float>> scores;
    for (int i = 0; i < db->materialCount(); ++i) scores.push_back(db->material(i).traits);
    const std::vector<float> w = traitBlendWeights(scores, traitValues, kernelWidth, threshold);
    if (weightsOut) *weightsOut = w;
    std::vector<BlendedDatabaseBtf::Layer> layers;
    for (int i = 0; i < db->materialCount(); ++i) {
        if (w[size_t(i)] <= 0) continue;
        BlendedDatabaseBtf::Layer layer;
        layer.material = i;
        layer.weight = w[size_t(i)];
        layer.coords = synthesizeDatabaseMaterial(db, i, target, params, cancel);
        layers.push_back(std::move(layer));
    }
    return std::make_shared<const BlendedDatabaseBtf>(db, std::move(layers));
}

}  // namespace mg

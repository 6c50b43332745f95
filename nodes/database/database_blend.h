#pragma once
// Data-driven material model (paper §5.2): trait sliders → interpolation weights over the
// database's materials; for every material above a threshold, the meso-structure constraint
// synthesis of that material's source heightfield against a target heightfield; the blended
// BTF reconstructs every active material's ABRDF at its synthesized coordinates and mixes
// them by weight.
//
// Weight rule: with slider values t (one per trait) and material scores s_i,
//   k_i = exp(−‖t − s_i‖² / (2 σ²)),  w_i = k_i / Σ_j k_j      (σ = kernel width)
// then weights below `threshold` are dropped (the largest is always kept) and the rest are
// renormalised to sum to 1.
#include <cstdint>
#include <memory>
#include <vector>

#include "graph/btf.h"
#include "graph/cancel.h"
#include "graph/coord_map.h"
#include "graph/image.h"
#include "nodes/database/btf_database.h"

namespace mg {

// Weights of every database material (0 for dropped ones), summing to 1.
std::vector<float> traitBlendWeights(const std::vector<std::vector<float>>& scores,
                                     const std::vector<float>& traitValues, float kernelWidth,
                                     float threshold);

struct DatabaseSynthesisParams {
    int window = 3;          // appearance-space window (3 or 5)
    int dims = 8;            // appearance-space dimensions
    int azimuths = 16;       // occlusion azimuths of the meso-structure features
    float guidance = 0.8f;
    uint64_t seed = 0;
};

// The constraint synthesis of one database material against a target heightfield: a coordinate
// map into the material. Cached process-wide by (database content, material, target content,
// parameters); the source-side precomputation is cached per (database, material, parameters).
// Throws mg::Error if the material stores no heightfield.
std::shared_ptr<const CoordMap> synthesizeDatabaseMaterial(const BtfDatabasePtr& db, int material,
                                                           const Image& target,
                                                           const DatabaseSynthesisParams& params,
                                                           const CancelToken* cancel = nullptr);
// How many syntheses / precomputations have actually been computed (not served from the cache)
// since the process started: what the tests count.
uint64_t databaseSynthesisComputeCount();
uint64_t databasePrecomputeCount();
void clearDatabaseSynthesisCache();

// The blended synthesized BTF: value = Σ_i w_i · ABRDF_i(coords_i(x, y)).
class BlendedDatabaseBtf final : public Btf {
public:
    struct Layer {
        int material = 0;
        float weight = 0;
        std::shared_ptr<const CoordMap> coords;
        std::vector<uint32_t> texel;  // source texel index per target texel
    };
    BlendedDatabaseBtf(BtfDatabasePtr db, std::vector<Layer> layers);

    int width() const override { return width_; }
    int height() const override { return height_; }
    const AngularSampling& lights() const override { return db_->lights(); }
    const AngularSampling& views() const override { return db_->views(); }
    glm::vec3 value(int x, int y, int light, int view) const override;
    size_t memoryBytes() const override;
    uint64_t contentHash() const override { return hash_; }
    const std::vector<Layer>& layers() const { return layers_; }

private:
    BtfDatabasePtr db_;
    std::vector<Layer> layers_;
    int width_ = 0, height_ = 0;
    uint64_t hash_ = 0;
};

// The whole blend: weights from the sliders, cached syntheses of the active materials, the
// blended view. `weightsOut` (if given) receives every material's weight.
std::shared_ptr<const BlendedDatabaseBtf> blendDatabase(
    const BtfDatabasePtr& db, const Image& target, const std::vector<float>& traitValues,
    float kernelWidth, float threshold, const DatabaseSynthesisParams& params,
    std::vector<float>* weightsOut = nullptr, const CancelToken* cancel = nullptr);

}  // namespace mg

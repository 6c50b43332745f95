#pragma once
// BtfDatabase: many BTF materials compressed jointly (paper §5.2). Every texel of every material
// belongs to one of K spatial clusters shared by all materials; a cluster holds a mean ABRDF and
// C principal components computed from the original data of its texels, and a texel holds its
// cluster id and C coefficients:
//   ABRDF(material, x, y)[d] = mean_k[d] + Σ_c coef[c] · basis_k[c][d],  k = cluster(x, y)
// with d = (view · nLights + light) · 3 + rgb (the BtfData order).
//
// The in-file layout (docs/formats.md, "BTF database files") is what this class reads: the
// tables stay memory-mapped and are decoded from half floats on the fly. Per cluster the
// table is D rows of (C + 1) halves [mean_d, basis_0d, ..., basis_(C-1)d], so the RGB of one
// (light, view) pair is 3 (C + 1) contiguous halves.
#include <Imath/half.h>
#include <filesystem>
#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <vector>

#include "graph/btf.h"
#include "graph/image.h"

namespace mg {

inline constexpr char kMgdbMagic[8] = {'M', 'G', 'D', 'B', '\r', '\n', '\x1a', '\n'};
inline constexpr uint32_t kMgdbVersion = 1;
inline constexpr size_t kMgdbHeaderBytes = 96;
inline constexpr size_t kMgdbMaterialRecordBytes = 48;
inline constexpr size_t kMgdbAlignment = 64;

struct DatabaseMaterialInfo {
    std::string name;
    int width = 0, height = 0;
    std::vector<float> traits;  // one score per database trait
    double relativeRmse = 0;    // of the compressed data vs the source, measured by the builder
};

// Statistics the builder records in the file (metadata JSON).
struct DatabaseBuildInfo {
    int eigenImages = 0;
    int iterations = 0;       // k-means iterations run
    double buildSeconds = 0;
    std::string inputsHash;   // hex, of the manifest + input files (used by the demo cache)
    uint64_t sourceBytes = 0; // the materials as half RGB (the .mgbtf payloads)
};

class MappedFile;

// The compressed tables. Built in memory by the builder (owned vectors) or opened from a file
// (mapped); the accessors are the same.
class BtfDatabase final : public Data {
public:
    struct Tables {
        AngularSampling lights, views;
        std::vector<std::string> traitNames;
        std::vector<DatabaseMaterialInfo> materials;
        int clusters = 0, components = 0;
        DatabaseBuildInfo build;
        // Owned storage (builder) — or null pointers into a mapping (reader).
        std::vector<half> clusterTable;                  // K × D × (C + 1)
        std::vector<std::vector<uint16_t>> clusterIds;   // per material, W × H
        std::vector<std::vector<half>> coefficients;     // per material, W × H × C
        std::vector<Image> heights;                      // per material; empty image if none
    };

    explicit BtfDatabase(Tables tables);  // validates sizes
    // Opens a .mgdb file (memory-mapped). Throws mg::Error naming the file and the field.
    static std::shared_ptr<const BtfDatabase> open(const std::filesystem::path& path);
    // Writes the database atomically.
    void write(const std::filesystem::path& path) const;

    PortType portType() const override { return PortType::BtfDatabase; }
    size_t memoryBytes() const override;
    uint64_t contentHash() const override { return contentHash_; }

    const AngularSampling& lights() const { return t_.lights; }
    const AngularSampling& views() const { return t_.views; }
    const std::vector<std::string>& traitNames() const { return t_.traitNames; }
    int materialCount() const { return int(t_.materials.size()); }
    const DatabaseMaterialInfo& material(int i) const { return t_.materials.at(size_t(i)); }
    int findMaterial(const std::string& name) const;  // -1 if absent
    int clusterCount() const { return t_.clusters; }
    int componentCount() const { return t_.components; }
    int abrdfSize() const { return abrdfSize_; }  // D = lights × views × 3
    const DatabaseBuildInfo& buildInfo() const { return t_.build; }
    // The material's source heightfield (what the blend synthesizes from); null if none stored.
    const Image* heightfield(int material) const;

    // Bytes of the compressed representation (cluster tables + ids + coefficients), and of the
    // source data as half RGB: their ratio is the compression ratio.
    uint64_t compressedBytes() const;
    uint64_t sourceBytes() const;

    // Reconstruction. Texel coordinates wrap; light/view are sampled indices.
    glm::vec3 value(int material, int x, int y, int light, int view) const;
    // The whole ABRDF (D floats, BtfData order) of a texel.
    void reconstructAbrdf(int material, int x, int y, float* out) const;
    // Texel index y·W + x (no wrapping) variants used by views that precomputed the index.
    glm::vec3 valueAtIndex(int material, size_t texel, int light, int view) const;
    int clusterOf(int material, size_t texel) const { return ids_[material][texel]; }
    // A copy of everything as owned tables (e.g. to amend the metadata of a built database).
    Tables copyTables() const;

private:
    friend class MappedFile;
    BtfDatabase() = default;
    void bindOwned();
    void computeHash();

    Tables t_;
    std::shared_ptr<const MappedFile> mapping_;
    int abrdfSize_ = 0;
    // Views of the tables (into t_ vectors or into the mapping).
    const half* clusterTable_ = nullptr;
    std::vector<const uint16_t*> ids_;
    std::vector<const half*> coefs_;
    uint64_t contentHash_ = 0;
};

using BtfDatabasePtr = std::shared_ptr<const BtfDatabase>;

// A Btf over one material of a database (reconstructed on the fly).
class DatabaseMaterialBtf final : public Btf {
public:
    DatabaseMaterialBtf(BtfDatabasePtr db, int material);
    int width() const override { return db_->material(material_).width; }
    int height() const override { return db_->material(material_).height; }
    const AngularSampling& lights() const override { return db_->lights(); }
    const AngularSampling& views() const override { return db_->views(); }
    glm::vec3 value(int x, int y, int light, int view) const override {
        return db_->value(material_, x, y, light, view);
    }
    size_t memoryBytes() const override { return sizeof(*this); }
    uint64_t contentHash() const override;

private:
    BtfDatabasePtr db_;
    int material_;
};

}  // namespace mg

#pragma once
// Joint compression of many BTF materials into one BtfDatabase (paper §5.2):
//   1. per-material PCA of the ABRDFs (texels are the samples, an ABRDF is lights × views × 3
//      values), keeping `eigenImages` components;
//   2. inter-material spatial clustering: every texel's rank-m reconstruction is expressed in an
//      orthonormal basis of the union of all materials' PCA spaces (so Euclidean distances there
//      are distances between reconstructed ABRDFs), then k-means (k-means++ seeding with a fixed
//      seed, Lloyd iterations) into `clusters` clusters shared by all materials;
//   3. PCA of the ORIGINAL ABRDFs of each cluster, keeping `components` components; then
//      `refineIterations` local-PCA rounds: every texel moves to the cluster whose mean and
//      basis reconstruct it with the least error, and the cluster PCAs are recomputed.
//
// Streaming: every PCA is a randomized SVD (Halko, Martinsson & Tropp 2011) computed in passes
// over texel blocks: mean, sketch Z = Xcᵀ Ω, `powerIterations` × (W = Xc Q, Z = Xcᵀ W), final
// B = Xc Q and the small SVD of B. Nothing D × D is ever formed, and the data is read one block
// of `blockTexels` texels at a time, so the memory bound is
//   blockTexels · D floats (the block) + groups · D · l doubles (sketches, l = rank + 8)
//   + texels · l floats (projections) + texels · (m + 1) floats (clustering features),
// independent of D × texels: materials larger than memory build from memory-mapped files.
// Deterministic for any thread count (fixed chunking; random numbers hashed from the seed and
// the global texel index).
#include <filesystem>
#include <string>
#include <vector>

#include "graph/btf.h"
#include "graph/cancel.h"
#include "graph/image.h"
#include "nodes/database/btf_database.h"

namespace mg {

struct DatabaseMaterialSource {
    std::string name;
    BtfPtr btf;
    std::vector<float> traits;  // one score per trait name
    Image height;               // optional source heightfield (empty: none)
};

struct DatabaseBuildOptions {
    int eigenImages = 32;      // m per material (paper: 150; our materials are 64²–128²)
    int clusters = 8;          // K (paper: ~250 for 15 materials of 128²)
    int components = 8;        // C per cluster (paper: 8–10)
    int blockTexels = 256;     // texels read per block
    int powerIterations = 1;   // randomized SVD power iterations
    int kmeansIterations = 40; // upper bound on Lloyd iterations
    int refineIterations = 1;  // local-PCA rounds: reassign texels to their best cluster, redo PCA
    uint64_t seed = 1;
};

// Throws mg::Error for inconsistent inputs (different samplings, trait counts, sizes),
// Cancelled when cancelled.
BtfDatabase buildBtfDatabase(const std::vector<DatabaseMaterialSource>& materials,
                             const std::vector<std::string>& traitNames,
                             const DatabaseBuildOptions& options,
                             const CancelToken* cancel = nullptr, const ProgressFn& progress = {});

// Squared reconstruction error Σ‖x − x̂‖² and Σ‖x‖² of a database material against its source.
struct ReconstructionError {
    double squaredError = 0, squaredReference = 0;
    double relative() const;  // ‖X − X̂‖_F / ‖X‖_F
};
ReconstructionError databaseReconstructionError(const BtfDatabase& db, int material,
                                                const Btf& source,
                                                const CancelToken* cancel = nullptr);
// Relative RMSE ‖X − X̂‖ / ‖X‖ of a database material against its source, over all texels.
double databaseRelativeRmse(const BtfDatabase& db, int material, const Btf& source,
                            const CancelToken* cancel = nullptr);

// The manifest of `mesograph-cli db build`:
//   {"traits": ["roughness", ...],
//    "materials": [{"name": "...", "file": "a.mgbtf", "height": "a_height.exr" (optional),
//                   "traits": {"roughness": 0.2, ...}}, ...],
//    "options": {"eigen_images": 32, "clusters": 8, "components": 8, "block_texels": 256,
//                "seed": 1}}
// Relative paths are resolved against the manifest's folder.
struct DatabaseManifest {
    std::vector<std::string> traits;
    struct Material {
        std::string name;
        std::filesystem::path file, height;
        std::vector<float> traits;
    };
    std::vector<Material> materials;
    DatabaseBuildOptions options;
};

// Parses manifest JSON text. Errors name `fileName` and the JSON path ("materials[2].traits.
// roughness: ..."). Relative paths are made absolute against `baseDir`.
DatabaseManifest parseDatabaseManifest(const std::string& json, const std::string& fileName,
                                       const std::filesystem::path& baseDir);
DatabaseManifest readDatabaseManifest(const std::filesystem::path& path);

// Loads the materials of a manifest (memory-mapped BTF files, optional heightfields).
std::vector<DatabaseMaterialSource> loadManifestMaterials(const DatabaseManifest& manifest);

// A hex hash of the manifest content and the bytes of every input file it names.
std::string hashManifestInputs(const DatabaseManifest& manifest);

}  // namespace mg

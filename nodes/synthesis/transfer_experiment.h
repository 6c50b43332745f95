#pragma once
// The transfer experiment (issue 5, item 5; paper §4.5, Fig. 6): how well does constraint
// synthesis carry a measured look onto a new meso-structure, against the baselines?
//   1. source pattern A and target pattern B: procedural crack heightfields (sites.polyline →
//      crack.voronoi → blur → normalise to [0, 1]), B with another seed, site density and
//      orientation;
//   2. per material M: acquire the source BTF of A with M, and the ground truth of B with M
//      (btf.acquire: parallax, masking, self-shadowing);
//   3. synthesize B from A with full features, height only, average BRDF + normal mapping and
//      unconstrained synthesis (nodes/synthesis/baselines.h);
//   4. error to the ground truth over all texels and the evaluation light/view pairs: RMSE in
//      linear RGB, and a shift-tolerant local-statistics error (per pair and RGB channel, the
//      mean and standard deviation over every wrapped w×w window; docs/results.md says why).
// Deterministic: every random choice comes from the seeds in the configuration.
#include <filesystem>
#include <functional>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "graph/btf.h"
#include "graph/cancel.h"
#include "graph/image.h"
#include "nodes/btf/acquire.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/sites.h"
#include "nodes/synthesis/synthesis_pipeline.h"

namespace mg {

struct TransferPattern {
    PolylineSiteParams sites;
    uint64_t seed = 1;
    float spottiness = 0.0f;  // Perlin density randomness; 0: uniform site density
    int densityScale = 3;
    uint64_t densitySeed = 1;
    CrackParams crack;  // resolution is the experiment's
    float blur = 0.8f;  // Gaussian sigma in texels before normalising
};

struct TransferMaterial {
    std::string name;
    AcquireParams acquire;         // acquire.depth: texels of relief for the [0, 1] height range
    glm::vec3 crackAlbedo{-1.0f};  // albedo inside the cracks (blended by the crack mask);
                                   // negative: the same as acquire.albedo
};

enum class TransferMethod { Full, HeightOnly, NormalMapping, Unconstrained };
const char* transferMethodName(TransferMethod m);   // "full", "height_only", ...
const char* transferMethodLabel(TransferMethod m);  // "full features", ...

struct TransferConfig {
    int resolution = 128;
    AngularSampling sampling;           // the source acquisition's lights and views
    std::vector<glm::vec3> evalLights;  // each a sampled direction of `sampling`
    std::vector<glm::vec3> evalViews;
    std::vector<glm::vec3> pictureLights;  // also sampled directions
    glm::vec3 pictureView{0.0f, 0.0f, 1.0f};
    int pictureScale = 2;  // nearest-neighbour magnification of the pictures
    int statsWindow = 8;
    TransferPattern source, target;
    std::vector<TransferMaterial> materials;
    std::vector<TransferMethod> methods;
    ConstraintSynthesisOptions synthesis;  // features.scale is set per material (its depth)
};

// The built-in configuration (docs/results.md, "Transfer experiment").
TransferConfig defaultTransferConfig();
// A configuration from JSON text: every key is optional (defaults above), unknown keys are
// errors. Errors are mg::Error "FILE: $.path: problem". Schema: docs/cli.md, "experiment".
TransferConfig parseTransferConfig(const std::string& json, const std::string& fileName);
// Throws mg::Error naming the offending field when the configuration cannot run.
void validateTransferConfig(const TransferConfig& config);

// The heightfield of a pattern at `resolution` (1 channel "height" in [0, 1]) and its crack
// mask ("mask").
struct PatternMaps {
    Image height, crackMask;
};
PatternMaps makeTransferPattern(const TransferPattern& pattern, int resolution,
                                const CancelToken* cancel = nullptr);

struct TransferRow {
    std::string material;
    TransferMethod method;
    double rmse = 0;        // linear RGB, over texels × channels × evaluation pairs
    double localStats = 0;  // sqrt(mean((Δμ)² + (Δσ)²)) over the same
    double relRmse = 0;     // rmse / RMS of the ground truth
    double relLocalStats = 0;
    double guidanceError = -1;  // mean appearance-space error of the synthesis (−1 for NM)
};

struct TransferResult {
    std::vector<TransferRow> rows;  // material-major, methods in config order
    double groundTruthRms = 0;      // of the last material (for the docs)
    double seconds = 0;
};

// Error measures between two images of the same size and channels (exposed for tests).
double rmseBetween(const Image& a, const Image& b);
// Per channel: mean and standard deviation over every wrapped window×window window (offsets
// −w/2 … w − 1 − w/2), then sqrt(mean over texels and channels of (Δμ)² + (Δσ)²).
double localStatsError(const Image& a, const Image& b, int window);

// The image of `btf` at sampled light/view indices (channels R, G, B).
Image btfIndexedSlice(const Btf& btf, int light, int view);

// Runs the experiment. When `outDir` is non-empty writes there: results.md (the table),
// results.csv, transfer_<material>.png (rows: picture lights; columns: ground truth, then the
// methods), transfer_heights.png (A, B, and A's height read through each coordinate map of the
// first material's syntheses).
// Progress messages go to `log` when given. Throws mg::Error, Cancelled.
TransferResult runTransferExperiment(const TransferConfig& config,
                                     const std::filesystem::path& outDir = {},
                                     const std::function<void(const std::string&)>& log = {},
                                     const CancelToken* cancel = nullptr);

// The Markdown table of a result.
std::string transferResultsMarkdown(const TransferConfig& config, const TransferResult& result);

}  // namespace mg

#pragma once
// The whole constraint-synthesis chain for a source and a target heightfield (what the
// synthesis.constraint node, the CLI and the transfer experiment run):
//   features (given, or computed with features.mesostructure's algorithm) → per-group channel
//   weights → appearance-space PCA of the source → source precomputation (cached in memory and
//   on disk by content hash) → target projection → synthesis.
#include <memory>

#include "graph/cancel.h"
#include "graph/image.h"
#include "nodes/features/mesostructure.h"
#include "nodes/synthesis/appearance_space.h"
#include "nodes/synthesis/constraint_synthesis.h"
#include "nodes/synthesis/synthesis_cache.h"

namespace mg {

// Weights of the feature groups, applied after balancing every group to unit total variance
// over the source (see groupBalancedWeights). Channels are grouped by name: "height",
// "normal.*", "occ.*"; any other channel forms a group of its own with weight 1.
struct FeatureGroupWeights {
    float height = 1.0f;
    float normals = 1.0f;
    float occlusion = 1.0f;
};

std::vector<float> featureChannelWeights(const Image& sourceFeatures,
                                         const FeatureGroupWeights& weights);

struct ConstraintSynthesisOptions {
    FeatureGroupWeights weights;
    int window = 5;  // appearance-space neighbourhood (3 or 5)
    int dims = 8;    // appearance-space dimensions
    SynthesisPrecomputeParams precompute;
    SynthesisParams synthesis;
    MesostructureParams features{16, 1.0f};  // used when features are computed here
};

// The source side alone (PCA, appearance image, precomputation), not cached.
SynthesisSource buildSynthesisSource(const Image& sourceFeatures,
                                     const ConstraintSynthesisOptions& options,
                                     const CancelToken* cancel = nullptr,
                                     const ProgressFn& progress = {});

struct ConstraintSynthesisOutput {
    SynthesisResult result;
    std::shared_ptr<const SynthesisSource> source;
    Image targetAppearance;
    SynthesisCacheOrigin origin = SynthesisCacheOrigin::Built;
};

// sourceFeatures / targetFeatures may be null (then computed from the heights with
// options.features). Throws mg::Error naming the problem, Cancelled when cancelled.
ConstraintSynthesisOutput runConstraintSynthesis(const Image& sourceHeight,
                                                 const Image* sourceFeatures,
                                                 const Image& targetHeight,
                                                 const Image* targetFeatures,
                                                 const ConstraintSynthesisOptions& options,
                                                 const CancelToken* cancel = nullptr,
                                                 const ProgressFn& progress = {});

}  // namespace mg

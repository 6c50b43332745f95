#include "nodes/synthesis/synthesis_pipeline.h"

#include <string>

#include "graph/error.h"
#include "graph/hash.h"

namespace mg {

std::vector<float> featureChannelWeights(const Image& sourceFeatures,
                                         const FeatureGroupWeights& weights) {
    std::vector<int> group;
    std::vector<float> groupWeight = {weights.height, weights.normals, weights.occlusion};
    for (const auto& name : sourceFeatures.channelNames()) {
        if (name == "height")
            group.push_back(0);
        else if (name.rfind("normal.", 0) == 0)
            group.push_back(1);
        else if (name.rfind("occ.", 0) == 0)
            group.push_back(2);
        else {
            group.push_back(int(groupWeight.size()));
            groupWeight.push_back(1.0f);
        }
    }
    return groupBalancedWeights(sourceFeatures, group, groupWeight);
}

SynthesisSource buildSynthesisSource(const Image& sourceFeatures,
                                     const ConstraintSynthesisOptions& options,
                                     const CancelToken* cancel, const ProgressFn& progress) {
    SynthesisSource s;
    AppearanceSpaceParams ap;
    ap.window = options.window;
    ap.dims = options.dims;
    ap.weights = featureChannelWeights(sourceFeatures, options.weights);
    s.appearance = computeAppearanceSpace(sourceFeatures, ap, cancel);
    if (progress) progress(0.3f);
    s.sourceAppearance = projectNeighbourhoods(s.appearance, sourceFeatures, 1, cancel);
    if (progress) progress(0.4f);
    s.precompute = precomputeSynthesis(s.sourceAppearance, options.precompute, cancel,
                                       [&](float f) {
                                           if (progress) progress(0.4f + 0.6f * f);
                                       });
    return s;
}

namespace {

uint64_t sourceKey(const Image& sourceHeight, const Image* sourceFeatures,
                   const ConstraintSynthesisOptions& o) {
    Hasher h;
    h.add("mg.synthesis.source").add(uint64_t(kSynthesisCacheVersion));
    if (sourceFeatures)
        h.add("features").add(sourceFeatures->contentHash());
    else
        h.add("height")
            .add(sourceHeight.contentHash())
            .add(o.features.azimuths)
            .add(o.features.scale);
    h.add(o.weights.height).add(o.weights.normals).add(o.weights.occlusion);
    h.add(o.window).add(o.dims);
    const SynthesisPrecomputeParams& p = o.precompute;
    h.add(int(p.neighbourhood)).add(p.k).add(p.runtimeDims).add(p.maxLevels);
    h.add(p.guidanceBins).add(p.guidanceEntries);
    return h.value();
}

}  // namespace

ConstraintSynthesisOutput runConstraintSynthesis(const Image& sourceHeight,
                                                 const Image* sourceFeatures,
                                                 const Image& targetHeight,
                                                 const Image* targetFeatures,
                                                 const ConstraintSynthesisOptions& options,
                                                 const CancelToken* cancel,
                                                 const ProgressFn& progress) {
    auto report = [&](float f) {
        if (progress) progress(f);
    };
    if (sourceFeatures && (sourceFeatures->width() != sourceHeight.width() ||
                           sourceFeatures->height() != sourceHeight.height()))
        throw Error("source_features (" + std::to_string(sourceFeatures->width()) + "x" +
                    std::to_string(sourceFeatures->height()) +
                    ") do not match source_height (" + std::to_string(sourceHeight.width()) +
                    "x" + std::to_string(sourceHeight.height()) + ")");
    if (targetFeatures && (targetFeatures->width() != targetHeight.width() ||
                           targetFeatures->height() != targetHeight.height()))
        throw Error("target_features do not match target_height in size");

    ConstraintSynthesisOutput out;
    out.source = cachedSynthesisSource(
        sourceKey(sourceHeight, sourceFeatures, options),
        [&] {
            Image computed;
            if (!sourceFeatures)
                computed = computeMesostructureFeatures(sourceHeight, options.features, cancel);
            report(0.15f);
            return buildSynthesisSource(sourceFeatures ? *sourceFeatures : computed, options,
                                        cancel, [&](float f) { report(0.15f + 0.5f * f); });
        },
        &out.origin);
    report(0.65f);

    Image computedTarget;
    if (!targetFeatures)
        computedTarget = computeMesostructureFeatures(targetHeight, options.features, cancel);
    const Image& tf = targetFeatures ? *targetFeatures : computedTarget;
    if (tf.channelCount() != out.source->appearance.channels)
        throw Error("target features have " + std::to_string(tf.channelCount()) +
                    " channels, the source features " +
                    std::to_string(out.source->appearance.channels));
    report(0.75f);
    out.targetAppearance = projectNeighbourhoods(out.source->appearance, tf, 1, cancel);
    report(0.85f);
    out.result = synthesize(out.source->precompute, out.targetAppearance, options.synthesis,
                            cancel, [&](float f) { report(0.85f + 0.15f * f); });
    return out;
}

}  // namespace mg

#pragma once
// Bonn UBO2014 .btf files in the DFMF layout (decorrelated full-matrix factorisation,
// little-endian; byte layout in docs/formats.md, "Measured BTF formats (import)"). The file
// holds, per decorrelated colour channel c, a truncated SVD of the (lights·views) × texels
// matrix: value_c(x, y, l, v) = Σ_k U_c[v·nL + l, k] · SxV_c[y·W + x, k]. The importer keeps
// the factors (as float) and reconstructs values on demand; Ubo2014Btf::abrdfRow rebuilds whole
// ABRDFs blocked over texels so the U factor is streamed from cache once per batch.
// Conventions follow the Bonn readers (cgbonn/btflib read_ubo_dfmf.m / undecorrelate.m,
// pysmtb btf.py); see docs/btf.md, "Measured BTF import".
#include <array>
#include <filesystem>
#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <vector>

#include "graph/btf.h"
#include "graph/cancel.h"

namespace mg {

// Additive epsilon of the log colour models ("drr_eps" in btflib).
inline constexpr float kDfmfLogEpsilon = 1e-5f;
// Light cosines are clamped to this when the cosine is divided out (θ ≤ 89.4°).
inline constexpr float kDfmfMinCosine = 1e-2f;

// Colour models this build undoes: 0 RGB, 1 YUV, 9 log-Y UV, 10 log-Y log-U log-V,
// 11 log-Y U/Y V/Y, 12 log-RGB. Others (LAB, PCA, YCoCg, spectral) are refused.
bool isSupportedDfmfColorModel(int model);
// Decorrelated channel values → linear RGB for `model`; throws mg::Error
// "unsupported colour model N" for others.
glm::vec3 dfmfToRgb(int model, const glm::vec3& channels);

// Everything before the factor payload (cheap to read: `btf info`).
struct Ubo2014Header {
    std::string signature;  // "!DFMF08FC" + optional "R"
    bool rotationsStored = false;
    uint32_t metaSize = 0, metaVersion = 0;
    std::string measurementSetup, imageSensor, lightSource;
    float pixelsPerMm = 0;
    glm::vec3 rgbScale{1.0f};  // reported, not applied (no public reader applies it)
    bool cosineInData = false;
    std::string xml;
    std::vector<std::string> channelNames;  // "R","G","B" before meta version 4
    int width = 0, height = 0;
    AngularSampling lights, views;
    uint32_t rotationCount = 0;  // local-frame rotations: skipped (the Btf API has none)
    uint32_t maxComponents = 0;
    int32_t colorModel = 0;
    std::array<float, 3> colorMean{};
    std::array<float, 9> colorTransform{};
    struct Channel {
        int scalarBytes = 0;  // 2 half, 4 float, 8 double
        uint32_t components = 0;
    };
    std::vector<Channel> channels;  // filled by readUbo2014Header (it walks the payload sizes)
    uint64_t fileBytes = 0;
};

// One decorrelated channel's factors, converted to float.
struct DfmfChannel {
    int components = 0;
    std::vector<float> uByComponent;  // C × (nViews·nLights): component-major (transposed U)
    std::vector<float> sxv;           // (W·H) × C: texel-major, as in the file
};

// A DFMF model in memory: what the file holds, ready for reconstruction.
struct DfmfModel {
    int width = 0, height = 0;
    AngularSampling lights, views;
    int colorModel = 0;
    // Reconstructed values are multiplied by cos(θ_light)^lightCosinePower: −1 divides the
    // cosine out, +1 multiplies it in, 0 leaves the values as stored.
    int lightCosinePower = 0;
    std::array<DfmfChannel, 3> channels;
};

class Ubo2014Btf final : public Btf {
public:
    // Validates sizes and the colour model (mg::Error otherwise).
    explicit Ubo2014Btf(DfmfModel model);

    int width() const override { return model_.width; }
    int height() const override { return model_.height; }
    const AngularSampling& lights() const override { return model_.lights; }
    const AngularSampling& views() const override { return model_.views; }
    glm::vec3 value(int x, int y, int light, int view) const override;
    size_t memoryBytes() const override;
    // Hash of the factors and sampling (not of the reconstructed values).
    uint64_t contentHash() const override;

    // Floats in one ABRDF: nViews × nLights × RGB.
    size_t abrdfFloatCount() const { return size_t(rowCount_) * 3; }
    // ABRDFs of texels x0 … x0+count−1 of row y (no wrapping; must lie inside the image):
    // count × nViews × nLights × RGB floats, light index fastest (the BtfData layout).
    void abrdfRow(int y, int x0, int count, float* out) const;
    void abrdf(int x, int y, float* out) const { abrdfRow(y, x, 1, out); }

    const DfmfModel& model() const { return model_; }

private:
    DfmfModel model_;
    int rowCount_ = 0;
    std::vector<float> lightScale_;  // cos(θ_l)^power (cosine clamped to kDfmfMinCosine)
};

// Reads the header and walks the channel blocks' sizes (without reading the factors).
// Throws mg::Error naming the file and the field for a wrong signature, an unsupported meta
// version / colour model / channel count, inconsistent sizes, or a truncated file.
Ubo2014Header readUbo2014Header(const std::filesystem::path& path);

// What to do with the light cosine. MesoGraph's BTF values include it (like a photograph and
// like .mgbtf; btf.reconstruct's photometric stereo relies on it), so by default a file whose
// cosine flag says "not in the data" gets it multiplied in, and one with the cosine in the
// data is left as stored. DivideWhenFlagged is DESIGN.md §6 read literally (cosine-free ABRDF
// values, as the Bonn renderers use them).
enum class DfmfCosine { IncludeCosine, DivideWhenFlagged, AsStored };

struct Ubo2014Options {
    DfmfCosine cosine = DfmfCosine::IncludeCosine;
    const CancelToken* cancel = nullptr;
    ProgressFn progress;
};

// Loads a UBO2014 DFMF file. Every size is validated against the file length before anything
// is allocated; errors as for readUbo2014Header.
std::shared_ptr<const Ubo2014Btf> loadUbo2014(const std::filesystem::path& path,
                                              const Ubo2014Options& options = {});

// One line for `btf info`: signature, meta version, colour model, components, scalar types.
std::string describeUbo2014(const Ubo2014Header& header);

}  // namespace mg

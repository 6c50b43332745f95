#pragma once
// The BTF surface material of the viewport: the GLSL form of shadeBtf() (btf_shading.h), over
// textures made from a BtfShadingModel:
//   data      raw halves (RGBA16F, one texel per (source texel, direction pair)) or the PCA
//             basis (RGBA32F, four components per texel), as "flat" 4096-wide 2D textures;
//   weights   PCA: per source texel C weights, four per texel (flat);
//   coords    synthesized views: R32I target texel → source texel index;
//   lookups   per sampling an R32I cell → element table and an RGBA32F element table;
//   average   the comparison's mean ABRDF (flat RGBA32F), plus the reference heightfield.
// The comparison side comes from the renderer (comparisonReference() of the prelude).
#include <memory>

#include "viewport/btf_shading.h"
#include "viewport/material.h"

namespace mg {

class BtfMaterial final : public SurfaceMaterial {
public:
    // model: null shows nothing but the ambient-free black; reference: null disables the
    // comparison's right side (it then shows the BTF too).
    void setModel(std::shared_ptr<const BtfShadingModel> model);
    void setReference(std::shared_ptr<const BtfReference> reference);
    const std::shared_ptr<const BtfShadingModel>& model() const { return model_; }
    const std::shared_ptr<const BtfReference>& reference() const { return reference_; }

    std::string shaderKey() const override;
    std::string fragmentGlsl() const override;
    void prepare(QOpenGLFunctions_4_1_Core& gl) override;
    void bind(QOpenGLFunctions_4_1_Core& gl, QOpenGLShaderProgram& program,
              int firstTextureUnit) override;
    void releaseGl(QOpenGLFunctions_4_1_Core& gl) override;

private:
    enum Texture {
        Data,
        Weights,
        Coords,
        LightCells,
        LightElements,
        ViewCells,
        ViewElements,
        Average,
        RefHeight,
        TextureCount
    };
    std::shared_ptr<const BtfShadingModel> model_;
    std::shared_ptr<const BtfReference> reference_;
    bool modelDirty_ = true, referenceDirty_ = true;
    unsigned textures_[TextureCount] = {};
};

}  // namespace mg

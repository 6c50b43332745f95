#include "viewport/btf_material.h"

#include <QOpenGLFunctions_4_1_Core>
#include <QOpenGLShaderProgram>

#include "graph/error.h"

namespace mg {

namespace {

// Mirrors btf_shading.cpp: projectToDiskFloat, DirectionLookup::weights, btfTexelBlend,
// evaluateBtfModel, rotateNormalToZ, shadeBtf, sampleBilinearWrapped (shading.cpp).
const char* const kBtfGlsl = R"glsl(
uniform sampler2D uBtfData;
uniform sampler2D uBtfWeights;
uniform isampler2D uBtfCoords;
uniform bool uBtfHasCoords;
uniform ivec2 uBtfSize;
uniform int uBtfLightCount;
uniform int uBtfPairs;
uniform isampler2D uLightCells;
uniform sampler2D uLightElements;
uniform int uLightLookupSize;
uniform isampler2D uViewCells;
uniform sampler2D uViewElements;
uniform int uViewLookupSize;
uniform sampler2D uBtfAverage;
uniform bool uHasReference;
uniform sampler2D uRefHeight;
uniform ivec2 uRefSize;
uniform float uRefBump;

vec4 flatFetch(sampler2D s, int i) {
    return texelFetch(s, ivec2(i & 4095, i >> 12), 0);
}

vec2 btfProjectToDisk(vec3 d) {
    float rxy = sqrt(d.x * d.x + d.y * d.y);
    if (rxy <= 0.0) return vec2(0.0);
    float theta = atan(rxy, d.z);
    float r = min(theta, 1.5707963267948966) / 1.5707963267948966;
    return vec2(r * d.x / rxy, r * d.y / rxy);
}

void btfDirectionWeights(isampler2D cells, sampler2D elements, int size, vec3 d,
                         out ivec3 index, out vec3 weight) {
    vec2 p = btfProjectToDisk(d);
    ivec2 c = clamp(ivec2((p * 0.5 + 0.5) * float(size)), ivec2(0), ivec2(size - 1));
    int e = texelFetch(cells, c, 0).r;
    vec4 i = texelFetch(elements, ivec2(0, e), 0);
    vec3 r1 = texelFetch(elements, ivec2(1, e), 0).xyz;
    vec3 r2 = texelFetch(elements, ivec2(2, e), 0).xyz;
    float w1 = r1.x * p.x + r1.y * p.y + r1.z;
    float w2 = r2.x * p.x + r2.y * p.y + r2.z;
    vec3 w = max(vec3(1.0 - w1 - w2, w1, w2), vec3(0.0));
    float s = w.x + w.y + w.z;
    weight = s > 0.0 ? w / s : vec3(1.0, 0.0, 0.0);
    index = ivec3(i.xyz + 0.5);
}

ivec2 btfWrap(vec2 f, ivec2 size) {
    vec2 s = vec2(size);
    return clamp(ivec2(f - s * floor(f / s)), ivec2(0), size - 1);
}

void btfTexels(vec2 uv, out ivec4 texel, out vec4 weight) {
    vec2 xy = uv * vec2(uBtfSize) - 0.5;
    vec2 f = floor(xy);
    vec2 t = xy - f;
    ivec2 i0 = btfWrap(f, uBtfSize);
    ivec2 i1 = ivec2(i0.x + 1 == uBtfSize.x ? 0 : i0.x + 1, i0.y + 1 == uBtfSize.y ? 0 : i0.y + 1);
    weight = vec4((1.0 - t.x) * (1.0 - t.y), t.x * (1.0 - t.y), (1.0 - t.x) * t.y, t.x * t.y);
    if (uBtfHasCoords) {
        texel = ivec4(texelFetch(uBtfCoords, i0, 0).r,
                      texelFetch(uBtfCoords, ivec2(i1.x, i0.y), 0).r,
                      texelFetch(uBtfCoords, ivec2(i0.x, i1.y), 0).r,
                      texelFetch(uBtfCoords, i1, 0).r);
    } else {
        int w = uBtfSize.x;
        texel = ivec4(i0.y * w + i0.x, i0.y * w + i1.x, i1.y * w + i0.x, i1.y * w + i1.x);
    }
}

#if BTF_PCA
vec4 gBtfW[BTF_GROUPS];
void btfPrepareTexels(ivec4 texel, vec4 weight) {
    for (int g = 0; g < BTF_GROUPS; ++g) {
        vec4 s = vec4(0.0);
        for (int k = 0; k < 4; ++k)
            s += weight[k] * flatFetch(uBtfWeights, texel[k] * BTF_GROUPS + g);
        gBtfW[g] = s;
    }
}
vec3 btfPairValue(ivec4 texel, vec4 weight, int pair) {
    vec3 o;
    for (int ch = 0; ch < 3; ++ch) {
        float s = 0.0;
        int base = (pair * 3 + ch) * BTF_GROUPS;
        for (int g = 0; g < BTF_GROUPS; ++g) s += dot(gBtfW[g], flatFetch(uBtfData, base + g));
        o[ch] = s;
    }
    return o;
}
#else
void btfPrepareTexels(ivec4 texel, vec4 weight) {}
vec3 btfPairValue(ivec4 texel, vec4 weight, int pair) {
    vec3 c = vec3(0.0);
    for (int k = 0; k < 4; ++k)
        c += weight[k] * flatFetch(uBtfData, texel[k] * uBtfPairs + pair).rgb;
    return c;
}
#endif

float btfHorizon(float cosine) {
    return clamp(cosine * 8.0 + 0.5, 0.0, 1.0);
}

vec3 rotateNormalToZ(vec3 n, vec3 w) {
    vec3 v = vec3(n.y, -n.x, 0.0);
    vec3 vw = cross(v, w);
    return w + vw + cross(v, vw) / (1.0 + n.z);
}

vec4 refTexel(int x, int y) {
    return texelFetch(uRefHeight, ivec2(x, y), 0);
}

vec4 refSample(vec2 uv) {
    vec2 xy = uv * vec2(uRefSize) - 0.5;
    vec2 f = floor(xy);
    vec2 t = xy - f;
    ivec2 i0 = btfWrap(f, uRefSize);
    int x1 = i0.x + 1 == uRefSize.x ? 0 : i0.x + 1;
    int y1 = i0.y + 1 == uRefSize.y ? 0 : i0.y + 1;
    return (1.0 - t.y) * ((1.0 - t.x) * refTexel(i0.x, i0.y) + t.x * refTexel(x1, i0.y)) +
           t.y * ((1.0 - t.x) * refTexel(i0.x, y1) + t.x * refTexel(x1, y1));
}

vec3 shadeMaterial(SurfacePoint p) {
    vec3 V = normalize(uEye - p.position);
    vec3 L = uLightDir;
    vec3 wi = vec3(dot(L, p.tangent), dot(L, p.bitangent), dot(L, p.normal));
    vec3 wo = vec3(dot(V, p.tangent), dot(V, p.bitangent), dot(V, p.normal));
    float fade = btfHorizon(wi.z);
    vec3 shadingNormal = p.normal;
    vec3 direct = vec3(0.0), ambient = vec3(0.0);
    int columns = uBtfLightCount + 1;
    ivec3 li, vi;
    vec3 lw, vw;
    if (uHasReference && comparisonReference()) {
        vec4 t = refSample(p.uv);
        vec3 n = normalize(vec3(-uRefBump * t.x, -uRefBump * t.y, 1.0));
        wi = rotateNormalToZ(n, wi);
        wo = rotateNormalToZ(n, wo);
        fade *= btfHorizon(wi.z);
        shadingNormal = normalize(n.x * p.tangent + n.y * p.bitangent + n.z * p.normal);
        btfDirectionWeights(uLightCells, uLightElements, uLightLookupSize, wi, li, lw);
        btfDirectionWeights(uViewCells, uViewElements, uViewLookupSize, wo, vi, vw);
        for (int j = 0; j < 3; ++j) {
            int base = vi[j] * columns;
            for (int i = 0; i < 3; ++i)
                direct += vw[j] * lw[i] * flatFetch(uBtfAverage, base + li[i]).rgb;
            ambient += vw[j] * flatFetch(uBtfAverage, base + uBtfLightCount).rgb;
        }
    } else {
        ivec4 texel;
        vec4 weight;
        btfTexels(p.uv, texel, weight);
        btfPrepareTexels(texel, weight);
        btfDirectionWeights(uLightCells, uLightElements, uLightLookupSize, wi, li, lw);
        btfDirectionWeights(uViewCells, uViewElements, uViewLookupSize, wo, vi, vw);
        for (int j = 0; j < 3; ++j) {
            if (vw[j] <= 0.0) continue;
            int base = vi[j] * columns;
            for (int i = 0; i < 3; ++i)
                if (lw[i] > 0.0)
                    direct += vw[j] * lw[i] * btfPairValue(texel, weight, base + li[i]);
            ambient += vw[j] * btfPairValue(texel, weight, base + uBtfLightCount);
        }
    }
    return uLightRadiance * fade * direct + hemisphereAmbient(shadingNormal) * ambient;
}
)glsl";

// Uploads `count` RGBA texels (4 components each, row-major over 4096-wide rows).
template <typename T>
void uploadFlat(QOpenGLFunctions_4_1_Core& gl, unsigned texture, const T* values, size_t count,
                GLenum internal, GLenum type) {
    const size_t width = kFlatTextureWidth;
    const size_t rows = std::max<size_t>(1, (count + width - 1) / width);
    std::vector<T> padded(rows * width * 4, T(0));
    std::copy(values, values + count * 4, padded.begin());
    gl.glBindTexture(GL_TEXTURE_2D, texture);
    gl.glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl.glTexImage2D(GL_TEXTURE_2D, 0, GLint(internal), GLsizei(width), GLsizei(rows), 0, GL_RGBA,
                    type, padded.data());
}

void uploadInt(QOpenGLFunctions_4_1_Core& gl, unsigned texture, const int32_t* values, int w,
               int h) {
    gl.glBindTexture(GL_TEXTURE_2D, texture);
    gl.glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl.glTexImage2D(GL_TEXTURE_2D, 0, GL_R32I, w, h, 0, GL_RED_INTEGER, GL_INT, values);
}

void uploadRgba32(QOpenGLFunctions_4_1_Core& gl, unsigned texture, const float* values, int w,
                  int h) {
    gl.glBindTexture(GL_TEXTURE_2D, texture);
    gl.glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, values);
}

// RGB triples → RGBA (alpha 0) for the flat textures.
template <typename T>
std::vector<T> rgbToRgba(const std::vector<T>& rgb) {
    std::vector<T> rgba(rgb.size() / 3 * 4, T(0));
    for (size_t i = 0, n = rgb.size() / 3; i < n; ++i)
        for (int c = 0; c < 3; ++c) rgba[i * 4 + c] = rgb[i * 3 + c];
    return rgba;
}

}  // namespace

void BtfMaterial::setModel(std::shared_ptr<const BtfShadingModel> model) {
    model_ = std::move(model);
    modelDirty_ = true;
}

void BtfMaterial::setReference(std::shared_ptr<const BtfReference> reference) {
    reference_ = std::move(reference);
    referenceDirty_ = true;
}

std::string BtfMaterial::shaderKey() const {
    if (model_ && model_->storage == BtfShadingModel::Storage::Pca)
        return "btf_pca" + std::to_string(model_->components / 4);
    return "btf_raw";
}

std::string BtfMaterial::fragmentGlsl() const {
    const bool pca = model_ && model_->storage == BtfShadingModel::Storage::Pca;
    return std::string("#define BTF_PCA ") + (pca ? "1" : "0") + "\n#define BTF_GROUPS " +
           std::to_string(pca ? model_->components / 4 : 1) + "\n" + kBtfGlsl;
}

void BtfMaterial::prepare(QOpenGLFunctions_4_1_Core& gl) {
    if (!textures_[0]) {
        gl.glGenTextures(TextureCount, textures_);
        for (unsigned t : textures_) {
            gl.glBindTexture(GL_TEXTURE_2D, t);
            gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
            gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
            gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
            gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        }
        modelDirty_ = referenceDirty_ = true;
    }
    if (modelDirty_ && model_) {
        const BtfShadingModel& m = *model_;
        if (m.storage == BtfShadingModel::Storage::Raw) {
            const std::vector<half> rgba = rgbToRgba(m.raw);
            uploadFlat(gl, textures_[Data], rgba.data(), rgba.size() / 4, GL_RGBA16F,
                       GL_HALF_FLOAT);
            const float zero[4] = {0, 0, 0, 0};
            uploadFlat(gl, textures_[Weights], zero, 1, GL_RGBA32F, GL_FLOAT);
        } else {
            uploadFlat(gl, textures_[Data], m.basis.data(), m.basis.size() / 4, GL_RGBA32F,
                       GL_FLOAT);
            uploadFlat(gl, textures_[Weights], m.weights.data(), m.weights.size() / 4, GL_RGBA32F,
                       GL_FLOAT);
        }
        const int32_t none = 0;
        if (m.sourceTexel.empty())
            uploadInt(gl, textures_[Coords], &none, 1, 1);
        else
            uploadInt(gl, textures_[Coords], m.sourceTexel.data(), m.width, m.height);
        uploadInt(gl, textures_[LightCells], m.lights.cells().data(), m.lights.size(),
                  m.lights.size());
        uploadRgba32(gl, textures_[LightElements], m.lights.elements().data(), 3,
                     m.lights.elementCount());
        uploadInt(gl, textures_[ViewCells], m.views.cells().data(), m.views.size(), m.views.size());
        uploadRgba32(gl, textures_[ViewElements], m.views.elements().data(), 3,
                     m.views.elementCount());
        const std::vector<float> average = rgbToRgba(m.average);
        uploadFlat(gl, textures_[Average], average.data(), average.size() / 4, GL_RGBA32F,
                   GL_FLOAT);
        modelDirty_ = false;
    }
    if (referenceDirty_) {
        const HeightfieldTexture flat = makeHeightfieldTexture(nullptr);
        const HeightfieldTexture& h = reference_ ? reference_->height : flat;
        uploadRgba32(gl, textures_[RefHeight], h.rgba.data(), h.width, h.height);
        referenceDirty_ = false;
    }
}

void BtfMaterial::bind(QOpenGLFunctions_4_1_Core& gl, QOpenGLShaderProgram& program,
                       int firstTextureUnit) {
    const char* samplers[TextureCount] = {"uBtfData",      "uBtfWeights",    "uBtfCoords",
                                          "uLightCells",   "uLightElements", "uViewCells",
                                          "uViewElements", "uBtfAverage",    "uRefHeight"};
    for (int t = 0; t < TextureCount; ++t) {
        gl.glActiveTexture(GL_TEXTURE0 + GLenum(firstTextureUnit + t));
        gl.glBindTexture(GL_TEXTURE_2D, textures_[t]);
        program.setUniformValue(samplers[t], firstTextureUnit + t);
    }
    gl.glActiveTexture(GL_TEXTURE0);
    if (!model_) return;
    const BtfShadingModel& m = *model_;
    program.setUniformValue("uBtfHasCoords", !m.sourceTexel.empty());
    // QOpenGLShaderProgram has no integer-vector setters: ivec2 through glUniform2i.
    gl.glUniform2i(program.uniformLocation("uBtfSize"), m.width, m.height);
    program.setUniformValue("uBtfLightCount", m.lightCount);
    program.setUniformValue("uBtfPairs", m.pairCount());
    program.setUniformValue("uLightLookupSize", m.lights.size());
    program.setUniformValue("uViewLookupSize", m.views.size());
    program.setUniformValue("uHasReference", reference_ != nullptr);
    const HeightfieldTexture flat = makeHeightfieldTexture(nullptr);
    const HeightfieldTexture& h = reference_ ? reference_->height : flat;
    gl.glUniform2i(program.uniformLocation("uRefSize"), h.width, h.height);
    program.setUniformValue("uRefBump", reference_ ? reference_->bumpStrength : 1.0f);
}

void BtfMaterial::releaseGl(QOpenGLFunctions_4_1_Core& gl) {
    if (textures_[0]) gl.glDeleteTextures(TextureCount, textures_);
    for (unsigned& t : textures_) t = 0;
    modelDirty_ = referenceDirty_ = true;
}

}  // namespace mg

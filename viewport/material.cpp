#include "viewport/material.h"

#include <QOpenGLFunctions_4_1_Core>
#include <QOpenGLShaderProgram>

namespace mg {

namespace {

// Mirrors shadeHeightfield() in shading.cpp line by line.
const char* const kHeightfieldGlsl = R"glsl(
uniform sampler2D uHeightTex;   // (dh/dx, dh/dy, h, normalised h), wrapped, mipmapped
uniform vec2 uHeightTexSize;
uniform vec3 uAlbedo;
uniform float uRoughness;
uniform float uSpecular;
uniform float uBumpStrength;
uniform float uCavity;
uniform bool uParallax;

vec3 shadeMaterial(SurfacePoint p) {
    vec3 V = normalize(uEye - p.position);
    vec3 L = uLightDir;
    vec2 uv = p.uv;
    // Filter footprint of the surface uv, not of the parallax-shifted one (whose derivatives
    // jump where the height does and would pick needlessly blurry mip levels).
    vec2 uvDx = dFdx(p.uv), uvDy = dFdy(p.uv);
    if (uParallax) {
        vec3 viewTs = vec3(dot(V, p.tangent), dot(V, p.bitangent), max(dot(V, p.normal), 0.2));
        float h = textureGrad(uHeightTex, uv, uvDx, uvDy).z * uBumpStrength;
        uv += vec2(viewTs.x / uHeightTexSize.x, viewTs.y / uHeightTexSize.y) * (h / viewTs.z);
    }
    vec4 t = textureGrad(uHeightTex, uv, uvDx, uvDy);
    vec3 nTs = normalize(vec3(-uBumpStrength * t.x, -uBumpStrength * t.y, 1.0));
    vec3 N = normalize(nTs.x * p.tangent + nTs.y * p.bitangent + nTs.z * p.normal);
    vec3 albedo = uAlbedo * (1.0 - uCavity + uCavity * t.w);

    float horizon = clamp(dot(p.normal, L) * 8.0 + 0.5, 0.0, 1.0);
    float nl = max(dot(N, L), 0.0) * horizon;
    float nv = max(dot(N, V), 1e-4);
    vec3 H = normalize(L + V);
    float nh = max(dot(N, H), 0.0);
    float vh = max(dot(V, H), 0.0);
    float alpha = max(uRoughness * uRoughness, 1e-3);
    float a2 = alpha * alpha;
    float dDenominator = nh * nh * (a2 - 1.0) + 1.0;
    float D = a2 / (3.14159265358979 * dDenominator * dDenominator);
    float k = alpha / 2.0;
    float G = (nl / (nl * (1.0 - k) + k)) * (nv / (nv * (1.0 - k) + k));
    float F = uSpecular + (1.0 - uSpecular) * pow(1.0 - vh, 5.0);
    float specular = nl > 0.0 ? D * G * F / (4.0 * nl * nv) : 0.0;

    vec3 direct = (albedo / 3.14159265358979 + vec3(specular)) * uLightRadiance * nl;
    return direct + albedo * hemisphereAmbient(N);
}
)glsl";

}  // namespace

void HeightfieldMaterial::setHeightfield(ImagePtr heightfield) {
    texture_ = makeHeightfieldTexture(heightfield.get());
    textureDirty_ = true;
}

std::string HeightfieldMaterial::fragmentGlsl() const {
    return kHeightfieldGlsl;
}

void HeightfieldMaterial::prepare(QOpenGLFunctions_4_1_Core& gl) {
    if (!textureDirty_ && textureId_) return;
    if (!textureId_) gl.glGenTextures(1, &textureId_);
    gl.glBindTexture(GL_TEXTURE_2D, textureId_);
    gl.glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, texture_.width, texture_.height, 0, GL_RGBA,
                    GL_FLOAT, texture_.rgba.data());
    gl.glGenerateMipmap(GL_TEXTURE_2D);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    textureDirty_ = false;
}

void HeightfieldMaterial::bind(QOpenGLFunctions_4_1_Core& gl, QOpenGLShaderProgram& program,
                               int firstTextureUnit) {
    gl.glActiveTexture(GL_TEXTURE0 + GLenum(firstTextureUnit));
    gl.glBindTexture(GL_TEXTURE_2D, textureId_);
    program.setUniformValue("uHeightTex", firstTextureUnit);
    program.setUniformValue("uHeightTexSize", float(texture_.width), float(texture_.height));
    program.setUniformValue("uAlbedo", look_.albedo.r, look_.albedo.g, look_.albedo.b);
    program.setUniformValue("uRoughness", look_.roughness);
    program.setUniformValue("uSpecular", look_.specular);
    program.setUniformValue("uBumpStrength", look_.bumpStrength);
    program.setUniformValue("uCavity", look_.cavity);
    program.setUniformValue("uParallax", look_.parallax);
}

void HeightfieldMaterial::releaseGl(QOpenGLFunctions_4_1_Core& gl) {
    if (textureId_) gl.glDeleteTextures(1, &textureId_);
    textureId_ = 0;
    textureDirty_ = true;
}

}  // namespace mg

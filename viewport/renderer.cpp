#include "viewport/renderer.h"

#include <QOpenGLContext>
#include <QOpenGLFramebufferObject>
#include <QOpenGLFunctions_4_1_Core>
#include <QOpenGLShaderProgram>
#include <QOpenGLVersionFunctionsFactory>
#include <chrono>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <map>

#include "graph/error.h"
#include "viewport/cpu_render.h"

namespace mg {

namespace {

const char* const kSceneVertexGlsl = R"glsl(#version 410 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec3 aTangent;
layout(location = 3) in vec3 aBitangent;
layout(location = 4) in vec2 aUv;
uniform mat4 uViewProjection;
uniform float uTiling;
out vec3 vPosition;
out vec3 vNormal;
out vec3 vTangent;
out vec3 vBitangent;
out vec2 vUv;
void main() {
    vPosition = aPosition;
    vNormal = aNormal;
    vTangent = aTangent;
    vBitangent = aBitangent;
    vUv = aUv * uTiling;
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
)glsl";

// The contract of material.h, then the material's function, then main().
const char* const kSurfacePreludeGlsl = R"glsl(#version 410 core
in vec3 vPosition;
in vec3 vNormal;
in vec3 vTangent;
in vec3 vBitangent;
in vec2 vUv;
out vec4 fragColor;
struct SurfacePoint { vec3 position; vec3 tangent; vec3 bitangent; vec3 normal; vec2 uv; };
uniform vec3 uEye;
uniform vec3 uLightDir;
uniform vec3 uLightRadiance;
uniform vec3 uSkyColor;
uniform vec3 uGroundColor;
uniform float uAmbient;
uniform bool uReferenceSide;  // side-by-side: this draw is the comparison's right view
uniform float uSplitX;        // split: fragments right of this column show the reference
vec3 hemisphereAmbient(vec3 n) {
    return uAmbient * mix(uGroundColor, uSkyColor, 0.5 + 0.5 * n.y);
}
bool comparisonReference() {
    return uReferenceSide || gl_FragCoord.x >= uSplitX;
}
)glsl";

const char* const kSurfaceMainGlsl = R"glsl(
void main() {
    // Interpolation denormalises the frame: rebuild it orthonormal, keeping T along +u.
    vec3 N = normalize(vNormal);
    if (!gl_FrontFacing) N = -N;
    vec3 T = normalize(vTangent - N * dot(N, vTangent));
    vec3 B = cross(N, T);
    if (dot(B, vBitangent) < 0.0) B = -B;
    SurfacePoint p = SurfacePoint(vPosition, T, B, N, vUv);
    fragColor = vec4(shadeMaterial(p), 1.0);
}
)glsl";

const char* const kFullscreenVertexGlsl = R"glsl(#version 410 core
void main() {
    // One triangle covering the viewport, from gl_VertexID alone (no buffers).
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)glsl";

// Mirrors applyToneMap() in shading.cpp.
const char* const kDisplayPreludeGlsl = R"glsl(#version 410 core
uniform sampler2D uScene;
uniform float uExposureScale;
uniform int uToneMap;  // 0 none, 1 Reinhard, 2 filmic
uniform int uDividerColumn;  // -1: none
out vec4 fragColor;
vec3 toneMap(vec3 linear) {
    vec3 c = max(linear, vec3(0.0)) * uExposureScale;
    if (uToneMap == 1) return c / (vec3(1.0) + c);
    if (uToneMap == 2) {
        vec3 x = 0.6 * c;
        return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
    }
    return linear * uExposureScale;
}
)glsl";

std::unique_ptr<QOpenGLShaderProgram> buildProgram(const std::string& vertex,
                                                   const std::string& fragment,
                                                   const std::string& what) {
    auto program = std::make_unique<QOpenGLShaderProgram>();
    if (!program->addShaderFromSourceCode(QOpenGLShader::Vertex, vertex.c_str()))
        throw Error("viewport: " + what + " vertex shader: " + program->log().toStdString());
    if (!program->addShaderFromSourceCode(QOpenGLShader::Fragment, fragment.c_str()))
        throw Error("viewport: " + what + " fragment shader: " + program->log().toStdString());
    if (!program->link())
        throw Error("viewport: " + what + " program: " + program->log().toStdString());
    return program;
}

}  // namespace

struct Renderer::Gl {
    QOpenGLFunctions_4_1_Core* f = nullptr;
    std::map<std::string, std::unique_ptr<QOpenGLShaderProgram>> scenePrograms;
    GLuint meshVao = 0, meshVbo = 0, meshIbo = 0, emptyVao = 0;
    GLsizei indexCount = 0;
    std::unique_ptr<QOpenGLFramebufferObject> multisampled, hdr, output;
    int targetWidth = 0, targetHeight = 0, targetSamples = 0;

    std::unique_ptr<QOpenGLShaderProgram> displayProgram;
    std::string displayKey;  // ocio source + display + view
    OcioShader displayShader;
    std::vector<GLuint> lutTextures;
    std::vector<GLenum> lutTargets;
    GLuint inputTexture = 0;  // displayToImage()
};

Renderer::Renderer() : gl_(std::make_unique<Gl>()) {}
Renderer::~Renderer() = default;

void Renderer::initialize() {
    if (initialized_) return;
    QOpenGLContext* context = QOpenGLContext::currentContext();
    if (!context) throw Error("viewport: no current OpenGL context");
    const QSurfaceFormat format = context->format();
    if (format.version() < qMakePair(4, 1))
        throw Error("viewport: OpenGL 4.1 core is required, the context offers " +
                    std::to_string(format.majorVersion()) + "." +
                    std::to_string(format.minorVersion()));
    gl_->f = QOpenGLVersionFunctionsFactory::get<QOpenGLFunctions_4_1_Core>(context);
    if (!gl_->f || !gl_->f->initializeOpenGLFunctions())
        throw Error("viewport: OpenGL 4.1 core functions are unavailable");
    gl_->f->glGenVertexArrays(1, &gl_->emptyVao);
    if (!ocio_) ocio_ = OcioDisplay::fromEnvironment();
    if (!material_) material_ = std::make_shared<HeightfieldMaterial>();
    initialized_ = true;
}

void Renderer::releaseGl() {
    if (!initialized_) return;
    QOpenGLFunctions_4_1_Core& f = *gl_->f;
    if (material_) material_->releaseGl(f);
    for (auto& retired : retiredMaterials_) retired->releaseGl(f);
    retiredMaterials_.clear();
    gl_->scenePrograms.clear();
    gl_->displayProgram.reset();
    gl_->displayKey.clear();
    if (!gl_->lutTextures.empty())
        f.glDeleteTextures(GLsizei(gl_->lutTextures.size()), gl_->lutTextures.data());
    gl_->lutTextures.clear();
    if (gl_->inputTexture) f.glDeleteTextures(1, &gl_->inputTexture);
    if (gl_->meshVbo) f.glDeleteBuffers(1, &gl_->meshVbo);
    if (gl_->meshIbo) f.glDeleteBuffers(1, &gl_->meshIbo);
    if (gl_->meshVao) f.glDeleteVertexArrays(1, &gl_->meshVao);
    if (gl_->emptyVao) f.glDeleteVertexArrays(1, &gl_->emptyVao);
    gl_->multisampled.reset();
    gl_->hdr.reset();
    gl_->output.reset();
    auto functions = gl_->f;
    *gl_ = Gl{};
    gl_->f = functions;
    initialized_ = false;
    meshDirty_ = true;
}

void Renderer::setMesh(std::shared_ptr<const SurfaceMesh> mesh) {
    mesh_ = std::move(mesh);
    meshDirty_ = true;
}

void Renderer::setMaterial(std::shared_ptr<SurfaceMaterial> material) {
    if (material_ && material_ != material) retiredMaterials_.push_back(material_);
    material_ = std::move(material);
}

void Renderer::setOcio(std::shared_ptr<const OcioDisplay> ocio) {
    ocio_ = std::move(ocio);
    gl_->displayKey.clear();
}

void Renderer::uploadMesh() {
    QOpenGLFunctions_4_1_Core& f = *gl_->f;
    if (!gl_->meshVao) {
        f.glGenVertexArrays(1, &gl_->meshVao);
        f.glGenBuffers(1, &gl_->meshVbo);
        f.glGenBuffers(1, &gl_->meshIbo);
    }
    // Interleaved: position, normal, tangent, bitangent (3 floats each), uv (2).
    constexpr int kStride = 14;
    std::vector<float> vertices;
    std::vector<uint32_t> indices;
    if (mesh_) {
        const SurfaceMesh& m = *mesh_;
        vertices.resize(m.vertexCount() * kStride);
        for (size_t i = 0; i < m.vertexCount(); ++i) {
            float* v = vertices.data() + i * kStride;
            const glm::vec3* attributes[4] = {&m.positions[i], &m.normals[i], &m.tangents[i],
                                              &m.bitangents[i]};
            for (int a = 0; a < 4; ++a)
                for (int c = 0; c < 3; ++c) v[a * 3 + c] = (*attributes[a])[c];
            v[12] = m.uvs[i].x;
            v[13] = m.uvs[i].y;
        }
        indices = m.indices;
    }
    f.glBindVertexArray(gl_->meshVao);
    f.glBindBuffer(GL_ARRAY_BUFFER, gl_->meshVbo);
    f.glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(float)), vertices.data(),
                   GL_STATIC_DRAW);
    f.glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gl_->meshIbo);
    f.glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(uint32_t)),
                   indices.data(), GL_STATIC_DRAW);
    const GLsizei stride = kStride * sizeof(float);
    const int sizes[5] = {3, 3, 3, 3, 2};
    size_t offset = 0;
    for (GLuint a = 0; a < 5; ++a) {
        f.glEnableVertexAttribArray(a);
        f.glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, stride,
                                reinterpret_cast<const void*>(offset * sizeof(float)));
        offset += size_t(sizes[a]);
    }
    f.glBindVertexArray(0);
    gl_->indexCount = GLsizei(indices.size());
    meshDirty_ = false;
}

void Renderer::ensureTargets(int width, int height) {
    const int samples = std::max(1, scene_.samples);
    if (gl_->hdr && gl_->targetWidth == width && gl_->targetHeight == height &&
        gl_->targetSamples == samples)
        return;
    QOpenGLFramebufferObjectFormat hdrFormat;
    hdrFormat.setInternalTextureFormat(GL_RGBA16F);
    hdrFormat.setAttachment(samples > 1 ? QOpenGLFramebufferObject::NoAttachment
                                        : QOpenGLFramebufferObject::Depth);
    gl_->hdr = std::make_unique<QOpenGLFramebufferObject>(width, height, hdrFormat);
    gl_->multisampled.reset();
    if (samples > 1) {
        QOpenGLFramebufferObjectFormat msFormat;
        msFormat.setInternalTextureFormat(GL_RGBA16F);
        msFormat.setSamples(samples);
        msFormat.setAttachment(QOpenGLFramebufferObject::Depth);
        gl_->multisampled = std::make_unique<QOpenGLFramebufferObject>(width, height, msFormat);
    }
    if (!gl_->hdr->isValid() || (gl_->multisampled && !gl_->multisampled->isValid()))
        throw Error("viewport: could not create the " + std::to_string(width) + "x" +
                    std::to_string(height) + " render targets");
    gl_->targetWidth = width;
    gl_->targetHeight = height;
    gl_->targetSamples = samples;
}

void Renderer::ensureDisplayProgram() {
    const std::string display =
        scene_.ocioDisplay.empty() ? ocio_->defaultDisplay() : scene_.ocioDisplay;
    const std::string view =
        scene_.ocioView.empty() ? ocio_->defaultView(display) : scene_.ocioView;
    const std::string key = ocio_->source() + "\n" + display + "\n" + view;
    if (gl_->displayProgram && gl_->displayKey == key) return;

    QOpenGLFunctions_4_1_Core& f = *gl_->f;
    OcioShader shader = ocio_->gpuShader(display, view, "ocioDisplay");
    const std::string fragment = std::string(kDisplayPreludeGlsl) + shader.glsl + R"glsl(
void main() {
    vec3 c = toneMap(texelFetch(uScene, ivec2(gl_FragCoord.xy), 0).rgb);
    fragColor = vec4(ocioDisplay(vec4(c, 1.0)).rgb, 1.0);
    if (int(gl_FragCoord.x) == uDividerColumn) fragColor = vec4(vec3(0.85), 1.0);
}
)glsl";
    gl_->displayProgram = buildProgram(kFullscreenVertexGlsl, fragment, "display");

    if (!gl_->lutTextures.empty())
        f.glDeleteTextures(GLsizei(gl_->lutTextures.size()), gl_->lutTextures.data());
    gl_->lutTextures.assign(shader.luts.size(), 0);
    gl_->lutTargets.assign(shader.luts.size(), 0);
    if (!shader.luts.empty()) f.glGenTextures(GLsizei(shader.luts.size()), gl_->lutTextures.data());
    for (size_t i = 0; i < shader.luts.size(); ++i) {
        const OcioLut& lut = shader.luts[i];
        const GLenum internal = lut.channels == 1 ? GL_R32F : GL_RGB32F;
        const GLenum format = lut.channels == 1 ? GL_RED : GL_RGB;
        const GLenum filter = lut.linear ? GL_LINEAR : GL_NEAREST;
        GLenum target = GL_TEXTURE_3D;
        if (lut.dimensions == 1) target = lut.height > 1 ? GL_TEXTURE_2D : GL_TEXTURE_1D;
        f.glBindTexture(target, gl_->lutTextures[i]);
        f.glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        if (target == GL_TEXTURE_3D)
            f.glTexImage3D(target, 0, GLint(internal), lut.width, lut.height, lut.depth, 0, format,
                           GL_FLOAT, lut.values.data());
        else if (target == GL_TEXTURE_2D)
            f.glTexImage2D(target, 0, GLint(internal), lut.width, lut.height, 0, format, GL_FLOAT,
                           lut.values.data());
        else
            f.glTexImage1D(target, 0, GLint(internal), lut.width, 0, format, GL_FLOAT,
                           lut.values.data());
        f.glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GLint(filter));
        f.glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GLint(filter));
        f.glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        f.glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        f.glTexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
        gl_->lutTargets[i] = target;
    }
    gl_->displayShader = std::move(shader);
    gl_->displayKey = key;
}

void Renderer::runDisplayPass(unsigned sourceTexture, unsigned targetFbo, int width, int height) {
    QOpenGLFunctions_4_1_Core& f = *gl_->f;
    ensureDisplayProgram();
    f.glBindFramebuffer(GL_FRAMEBUFFER, targetFbo);
    f.glViewport(0, 0, width, height);
    f.glDisable(GL_DEPTH_TEST);
    f.glDisable(GL_BLEND);
    QOpenGLShaderProgram& program = *gl_->displayProgram;
    program.bind();
    f.glActiveTexture(GL_TEXTURE0);
    f.glBindTexture(GL_TEXTURE_2D, sourceTexture);
    program.setUniformValue("uScene", 0);
    program.setUniformValue("uExposureScale", std::exp2(scene_.exposure));
    program.setUniformValue("uToneMap", int(scene_.toneMap));
    program.setUniformValue("uDividerColumn", dividerColumn_);
    for (size_t i = 0; i < gl_->lutTextures.size(); ++i) {
        f.glActiveTexture(GL_TEXTURE1 + GLenum(i));
        f.glBindTexture(gl_->lutTargets[i], gl_->lutTextures[i]);
        program.setUniformValue(gl_->displayShader.luts[i].samplerName.c_str(), GLint(1 + i));
    }
    for (const OcioUniform& uniform : gl_->displayShader.uniforms) {
        const std::vector<float> v = uniform.values();
        const char* name = uniform.name.c_str();
        switch (uniform.type) {
            case OcioUniform::Type::Float:
                program.setUniformValue(name, v[0]);
                break;
            case OcioUniform::Type::Bool:
                program.setUniformValue(name, v[0] != 0.0f);
                break;
            case OcioUniform::Type::Float3:
                program.setUniformValue(name, v[0], v[1], v[2]);
                break;
            case OcioUniform::Type::FloatArray:
                program.setUniformValueArray(name, v.data(), int(v.size()), 1);
                break;
            case OcioUniform::Type::IntArray: {
                std::vector<GLint> ints(v.begin(), v.end());
                program.setUniformValueArray(name, ints.data(), int(ints.size()));
                break;
            }
        }
    }
    f.glBindVertexArray(gl_->emptyVao);
    f.glDrawArrays(GL_TRIANGLES, 0, 3);
    f.glBindVertexArray(0);
    program.release();
    f.glActiveTexture(GL_TEXTURE0);
}

void Renderer::render(unsigned targetFbo, int width, int height) {
    if (!initialized_) initialize();
    if (width <= 0 || height <= 0) return;
    const auto start = std::chrono::steady_clock::now();
    QOpenGLFunctions_4_1_Core& f = *gl_->f;
    for (auto& retired : retiredMaterials_) retired->releaseGl(f);
    retiredMaterials_.clear();
    if (meshDirty_) uploadMesh();
    ensureTargets(width, height);

    // Scene pass.
    QOpenGLFramebufferObject& sceneTarget = gl_->multisampled ? *gl_->multisampled : *gl_->hdr;
    sceneTarget.bind();
    f.glViewport(0, 0, width, height);
    f.glClearColor(scene_.background.r, scene_.background.g, scene_.background.b, 1.0f);
    f.glClearDepth(1.0);
    f.glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (gl_->indexCount > 0 && material_) {
        auto& slot = gl_->scenePrograms[material_->shaderKey()];
        if (!slot)
            slot = buildProgram(
                kSceneVertexGlsl,
                std::string(kSurfacePreludeGlsl) + material_->fragmentGlsl() + kSurfaceMainGlsl,
                "material '" + material_->shaderKey() + "'");
        QOpenGLShaderProgram& program = *slot;
        f.glEnable(GL_DEPTH_TEST);
        f.glDepthFunc(GL_LESS);
        f.glDisable(GL_CULL_FACE);
        program.bind();
        program.setUniformValue("uTiling", scene_.tiling);
        const glm::vec3 eye = scene_.camera.position();
        const glm::vec3 lightDir = lightDirection(scene_.light);
        const glm::vec3 radiance = scene_.light.color * scene_.light.intensity;
        program.setUniformValue("uEye", eye.x, eye.y, eye.z);
        program.setUniformValue("uLightDir", lightDir.x, lightDir.y, lightDir.z);
        program.setUniformValue("uLightRadiance", radiance.x, radiance.y, radiance.z);
        const LightSettings& light = scene_.light;
        program.setUniformValue("uSkyColor", light.skyColor.r, light.skyColor.g, light.skyColor.b);
        program.setUniformValue("uGroundColor", light.groundColor.r, light.groundColor.g,
                                light.groundColor.b);
        program.setUniformValue("uAmbient", light.ambient);
        material_->prepare(f);
        material_->bind(f, program, 0);
        // One draw per view: the whole target, or the two halves of a side-by-side comparison.
        struct View {
            int x, width;
            bool reference;
        };
        std::vector<View> views;
        if (scene_.comparison == ComparisonMode::SideBySide) {
            if (width / 2 > 0) views.push_back({0, width / 2, false});
            views.push_back({width / 2, width - width / 2, true});
        } else {
            views.push_back({0, width, false});
        }
        const float split = scene_.comparison == ComparisonMode::Split
                                ? splitColumn(scene_, width)
                                : 1e9f;  // beyond any framebuffer
        program.setUniformValue("uSplitX", split);
        for (const View& view : views) {
            f.glViewport(view.x, 0, view.width, height);
            const float aspect = float(view.width) / float(height);
            const glm::mat4 viewProjection =
                scene_.camera.projection(aspect) * scene_.camera.view();
            program.setUniformValue(program.uniformLocation("uViewProjection"),
                                    QMatrix4x4(glm::value_ptr(viewProjection)).transposed());
            program.setUniformValue("uReferenceSide", view.reference);
            f.glBindVertexArray(gl_->meshVao);
            f.glDrawElements(GL_TRIANGLES, gl_->indexCount, GL_UNSIGNED_INT, nullptr);
            f.glBindVertexArray(0);
        }
        f.glViewport(0, 0, width, height);
        program.release();
    }
    if (gl_->multisampled)
        QOpenGLFramebufferObject::blitFramebuffer(gl_->hdr.get(), gl_->multisampled.get(),
                                                  GL_COLOR_BUFFER_BIT, GL_NEAREST);

    dividerColumn_ = dividerColumn(scene_, width);
    runDisplayPass(gl_->hdr->texture(), targetFbo, width, height);
    dividerColumn_ = -1;
    f.glFinish();
    lastFrameMs_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

QImage Renderer::renderToImage(int width, int height) {
    if (!initialized_) initialize();
    if (width <= 0 || height <= 0) throw Error("viewport: image size must be positive");
    if (!gl_->output || gl_->output->width() != width || gl_->output->height() != height) {
        QOpenGLFramebufferObjectFormat format;
        format.setInternalTextureFormat(GL_RGBA8);
        gl_->output = std::make_unique<QOpenGLFramebufferObject>(width, height, format);
        if (!gl_->output->isValid()) throw Error("viewport: could not create the output target");
    }
    render(gl_->output->handle(), width, height);
    return gl_->output->toImage().convertToFormat(QImage::Format_RGB888);
}

Image Renderer::renderLinear(int width, int height) {
    if (!initialized_) initialize();
    if (width <= 0 || height <= 0) throw Error("viewport: image size must be positive");
    if (!gl_->output || gl_->output->width() != width || gl_->output->height() != height) {
        QOpenGLFramebufferObjectFormat format;
        format.setInternalTextureFormat(GL_RGBA8);
        gl_->output = std::make_unique<QOpenGLFramebufferObject>(width, height, format);
        if (!gl_->output->isValid()) throw Error("viewport: could not create the output target");
    }
    render(gl_->output->handle(), width, height);
    QOpenGLFunctions_4_1_Core& f = *gl_->f;
    std::vector<float> rgba(size_t(width) * size_t(height) * 4);
    f.glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->hdr->handle());
    f.glPixelStorei(GL_PACK_ALIGNMENT, 4);
    f.glReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, rgba.data());
    f.glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    Image image(width, height, {"r", "g", "b"});
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < 3; ++c)
                image.at(x, height - 1 - y, c) = rgba[(size_t(y) * width + x) * 4 + c];
    return image;
}

QImage Renderer::displayToImage(const Image& linearRgb) {
    if (!initialized_) initialize();
    if (linearRgb.empty() || linearRgb.channelCount() < 3)
        throw Error("viewport: displayToImage needs an RGB image");
    QOpenGLFunctions_4_1_Core& f = *gl_->f;
    const int w = linearRgb.width(), h = linearRgb.height();
    // The display pass reads texel (x, y) for framebuffer pixel (x, y), y from the bottom; the
    // image's row 0 must end up on top, so rows are uploaded bottom-up.
    std::vector<float> rgba(size_t(w) * size_t(h) * 4);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 4; ++c)
                rgba[(size_t(h - 1 - y) * w + x) * 4 + c] = c < 3 ? linearRgb.at(x, y, c) : 1.0f;
    if (!gl_->inputTexture) f.glGenTextures(1, &gl_->inputTexture);
    f.glBindTexture(GL_TEXTURE_2D, gl_->inputTexture);
    f.glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    f.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, rgba.data());
    f.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    f.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    QOpenGLFramebufferObjectFormat format;
    format.setInternalTextureFormat(GL_RGBA8);
    QOpenGLFramebufferObject target(w, h, format);
    if (!target.isValid()) throw Error("viewport: could not create the display target");
    runDisplayPass(gl_->inputTexture, target.handle(), w, h);
    f.glFinish();
    return target.toImage().convertToFormat(QImage::Format_RGB888);
}

}  // namespace mg

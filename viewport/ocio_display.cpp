#include "viewport/ocio_display.h"

#include <OpenColorIO/OpenColorIO.h>

#include <cstdlib>
#include <sstream>

#include "graph/error.h"

namespace OCIO = OCIO_NAMESPACE;

namespace mg {

extern const char* const kShippedOcioConfig;  // generated from viewport/ocio/config.ocio

struct OcioDisplay::Impl {
    OCIO::ConstConfigRcPtr config;

    OCIO::ConstProcessorRcPtr processor(const std::string& display, const std::string& view) const {
        bool displayFound = false, viewFound = false;
        std::string known;
        for (int d = 0; d < config->getNumDisplays(); ++d) {
            const std::string name = config->getDisplay(d);
            known += (known.empty() ? "" : ", ") + name;
            if (name != display) continue;
            displayFound = true;
            std::string views;
            for (int v = 0; v < config->getNumViews(name.c_str()); ++v) {
                const std::string viewName = config->getView(name.c_str(), v);
                views += (views.empty() ? "" : ", ") + viewName;
                viewFound = viewFound || viewName == view;
            }
            if (!viewFound)
                throw Error("OCIO: display '" + display + "' has no view '" + view +
                            "' (views: " + views + ")");
        }
        if (!displayFound)
            throw Error("OCIO: no display '" + display + "' (displays: " + known + ")");
        auto transform = OCIO::DisplayViewTransform::Create();
        transform->setSrc(OCIO::ROLE_SCENE_LINEAR);
        transform->setDisplay(display.c_str());
        transform->setView(view.c_str());
        try {
            return config->getProcessor(transform);
        } catch (const OCIO::Exception& e) {
            throw Error(std::string("OCIO: ") + e.what());
        }
    }
};

OcioDisplay::OcioDisplay(std::unique_ptr<Impl> impl, std::string source, std::string warning)
    : impl_(std::move(impl)), source_(std::move(source)), warning_(std::move(warning)) {}

OcioDisplay::~OcioDisplay() = default;

std::shared_ptr<const OcioDisplay> OcioDisplay::shipped() {
    static const std::shared_ptr<const OcioDisplay> display = [] {
        auto impl = std::make_unique<Impl>();
        std::istringstream stream(kShippedOcioConfig);
        impl->config = OCIO::Config::CreateFromStream(stream);
        return std::shared_ptr<const OcioDisplay>(new OcioDisplay(std::move(impl), "shipped", {}));
    }();
    return display;
}

std::shared_ptr<const OcioDisplay> OcioDisplay::fromFile(const std::string& path) {
    auto impl = std::make_unique<Impl>();
    try {
        impl->config = OCIO::Config::CreateFromFile(path.c_str());
        impl->config->validate();
    } catch (const OCIO::Exception& e) {
        throw Error("OCIO config '" + path + "': " + e.what());
    }
    if (impl->config->getNumDisplays() == 0) throw Error("OCIO config '" + path + "': no displays");
    return std::shared_ptr<const OcioDisplay>(new OcioDisplay(std::move(impl), path, {}));
}

std::shared_ptr<const OcioDisplay> OcioDisplay::fromEnvironment() {
    const char* env = std::getenv("OCIO");
    if (!env || !*env) return shipped();
    try {
        return fromFile(env);
    } catch (const Error& e) {
        auto fallback = shipped();
        auto impl = std::make_unique<Impl>();
        impl->config = fallback->impl_->config;
        return std::shared_ptr<const OcioDisplay>(new OcioDisplay(
            std::move(impl), "shipped", std::string(e.what()) + "; using the shipped config"));
    }
}

std::vector<std::string> OcioDisplay::displays() const {
    std::vector<std::string> result;
    for (int d = 0; d < impl_->config->getNumDisplays(); ++d)
        result.emplace_back(impl_->config->getDisplay(d));
    return result;
}

std::vector<std::string> OcioDisplay::views(const std::string& display) const {
    std::vector<std::string> result;
    for (int v = 0; v < impl_->config->getNumViews(display.c_str()); ++v)
        result.emplace_back(impl_->config->getView(display.c_str(), v));
    return result;
}

std::string OcioDisplay::defaultDisplay() const {
    return impl_->config->getDefaultDisplay();
}

std::string OcioDisplay::defaultView(const std::string& display) const {
    return impl_->config->getDefaultView(display.c_str());
}

OcioShader OcioDisplay::gpuShader(const std::string& display, const std::string& view,
                                  const std::string& functionName) const {
    const OCIO::ConstProcessorRcPtr processor = impl_->processor(display, view);
    OcioShader shader;
    shader.functionName = functionName;
    shader.identity = processor->isNoOp();
    OCIO::GpuShaderDescRcPtr desc = OCIO::GpuShaderDesc::CreateShaderDesc();
    desc->setLanguage(OCIO::GPU_LANGUAGE_GLSL_4_0);
    desc->setFunctionName(functionName.c_str());
    desc->setResourcePrefix("ocio_");
    try {
        processor->getDefaultGPUProcessor()->extractGpuShaderInfo(desc);
    } catch (const OCIO::Exception& e) {
        throw Error(std::string("OCIO GPU shader: ") + e.what());
    }
    shader.glsl = desc->getShaderText();

    for (unsigned i = 0; i < desc->getNumTextures(); ++i) {
        const char *textureName = nullptr, *samplerName = nullptr;
        unsigned width = 0, height = 0;
        OCIO::GpuShaderDesc::TextureType channel{};
        OCIO::Interpolation interpolation{};
        desc->getTexture(i, textureName, samplerName, width, height, channel, interpolation);
        const float* values = nullptr;
        desc->getTextureValues(i, values);
        OcioLut lut;
        lut.samplerName = samplerName;
        lut.dimensions = 1;
        lut.width = int(width);
        lut.height = int(height);
        lut.channels = channel == OCIO::GpuShaderDesc::TEXTURE_RED_CHANNEL ? 1 : 3;
        lut.linear = interpolation != OCIO::INTERP_NEAREST;
        lut.values.assign(values, values + size_t(width) * height * size_t(lut.channels));
        shader.luts.push_back(std::move(lut));
    }
    for (unsigned i = 0; i < desc->getNum3DTextures(); ++i) {
        const char *textureName = nullptr, *samplerName = nullptr;
        unsigned edge = 0;
        OCIO::Interpolation interpolation{};
        desc->get3DTexture(i, textureName, samplerName, edge, interpolation);
        const float* values = nullptr;
        desc->get3DTextureValues(i, values);
        OcioLut lut;
        lut.samplerName = samplerName;
        lut.dimensions = 3;
        lut.width = lut.height = lut.depth = int(edge);
        lut.channels = 3;
        lut.linear = interpolation != OCIO::INTERP_NEAREST;
        lut.values.assign(values, values + size_t(edge) * edge * edge * 3);
        shader.luts.push_back(std::move(lut));
    }
    for (unsigned i = 0; i < desc->getNumUniforms(); ++i) {
        OCIO::GpuShaderDesc::UniformData data;
        OcioUniform uniform;
        uniform.name = desc->getUniform(i, data);
        switch (data.m_type) {
            case OCIO::UNIFORM_DOUBLE: {
                auto get = data.m_getDouble;
                uniform.type = OcioUniform::Type::Float;
                uniform.values = [get] { return std::vector<float>{float(get())}; };
                break;
            }
            case OCIO::UNIFORM_BOOL: {
                auto get = data.m_getBool;
                uniform.type = OcioUniform::Type::Bool;
                uniform.values = [get] { return std::vector<float>{get() ? 1.0f : 0.0f}; };
                break;
            }
            case OCIO::UNIFORM_FLOAT3: {
                auto get = data.m_getFloat3;
                uniform.type = OcioUniform::Type::Float3;
                uniform.values = [get] {
                    const OCIO::Float3& v = get();
                    return std::vector<float>{v[0], v[1], v[2]};
                };
                break;
            }
            case OCIO::UNIFORM_VECTOR_FLOAT: {
                auto size = data.m_vectorFloat.m_getSize;
                auto get = data.m_vectorFloat.m_getVector;
                uniform.type = OcioUniform::Type::FloatArray;
                uniform.values = [size, get] {
                    const float* v = get();
                    return std::vector<float>(v, v + size());
                };
                break;
            }
            case OCIO::UNIFORM_VECTOR_INT: {
                auto size = data.m_vectorInt.m_getSize;
                auto get = data.m_vectorInt.m_getVector;
                uniform.type = OcioUniform::Type::IntArray;
                uniform.values = [size, get] {
                    const int* v = get();
                    return std::vector<float>(v, v + size());
                };
                break;
            }
            default:
                continue;
        }
        shader.uniforms.push_back(std::move(uniform));
    }
    return shader;
}

void OcioDisplay::applyCpu(const std::string& display, const std::string& view, float* rgb,
                           size_t pixelCount) const {
    const OCIO::ConstCPUProcessorRcPtr cpu =
        impl_->processor(display, view)->getDefaultCPUProcessor();
    OCIO::PackedImageDesc image(rgb, long(pixelCount), 1, 3);
    cpu->apply(image);
}

}  // namespace mg

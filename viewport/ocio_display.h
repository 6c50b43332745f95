#pragma once
// OpenColorIO display transforms for the viewport. The config is $OCIO when set (and
// loadable), otherwise the config shipped in viewport/ocio/config.ocio (compiled in): an sRGB
// display with "sRGB" and "Raw" views over a scene-linear Rec.709 working space.
// No GL here: the GPU form is GLSL text plus LUT arrays, uploaded by the renderer.
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace mg {

// One LUT texture of an OCIO shader. 1D LUTs come as width × height 2D textures (height 1:
// a 1D texture); 3D LUTs as edge³.
struct OcioLut {
    std::string samplerName;
    int dimensions = 1;  // 1 (1D/2D texture) or 3
    int width = 0, height = 0, depth = 0;
    int channels = 3;    // 1 (red) or 3 (rgb)
    bool linear = true;  // interpolation: linear or nearest
    std::vector<float> values;
};

// A dynamic-property uniform (exposure/contrast etc. in third-party configs), read at draw time.
struct OcioUniform {
    std::string name;
    enum class Type { Float, Bool, Float3, FloatArray, IntArray } type = Type::Float;
    std::function<std::vector<float>()> values;  // 1, 1, 3 or N floats (ints as floats)
};

struct OcioShader {
    std::string glsl;  // defines `vec4 <functionName>(vec4)` plus its resources
    std::string functionName;
    std::vector<OcioLut> luts;
    std::vector<OcioUniform> uniforms;
    bool identity = false;
};

class OcioDisplay {
public:
    // $OCIO if set and loadable (else the shipped config, with a warning()).
    static std::shared_ptr<const OcioDisplay> fromEnvironment();
    static std::shared_ptr<const OcioDisplay> shipped();
    // Throws mg::Error naming the file.
    static std::shared_ptr<const OcioDisplay> fromFile(const std::string& path);

    ~OcioDisplay();
    const std::string& source() const { return source_; }    // "shipped" or the file path
    const std::string& warning() const { return warning_; }  // why $OCIO was not used

    std::vector<std::string> displays() const;
    std::vector<std::string> views(const std::string& display) const;
    std::string defaultDisplay() const;
    std::string defaultView(const std::string& display) const;

    // scene_linear → display/view. Unknown display or view: mg::Error listing the valid ones.
    OcioShader gpuShader(const std::string& display, const std::string& view,
                         const std::string& functionName = "ocioDisplay") const;
    // The same transform on the CPU, in place on interleaved RGB.
    void applyCpu(const std::string& display, const std::string& view, float* rgb,
                  size_t pixelCount) const;

private:
    struct Impl;
    explicit OcioDisplay(std::unique_ptr<Impl> impl, std::string source, std::string warning);
    std::unique_ptr<Impl> impl_;
    std::string source_, warning_;
};

}  // namespace mg

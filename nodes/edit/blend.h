#pragma once
// Blend: combines two images a and b with a blend mode, weighted by an optional mask.
#include <optional>
#include <string>
#include <vector>

#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

enum class BlendMode { Add, Subtract, Multiply, Max, Min, Lerp, Screen, Overlay };

// Names as used by the node's `mode` parameter, in enum order.
const std::vector<std::string>& blendModeNames();
BlendMode blendModeFromName(const std::string& name);  // throws mg::Error for an unknown name

// op(a, b) of a mode: add a+b, subtract a−b, multiply a·b, max, min, lerp b,
// screen 1−(1−a)(1−b), overlay (a < 0.5 ? 2ab : 1 − 2(1−a)(1−b)).
float blendOp(BlendMode mode, float a, float b);

struct BlendOptions {
    BlendMode mode = BlendMode::Lerp;
    float opacity = 1.0f;
    // When b or the mask differ in size from a: false → mg::Error naming both sizes;
    // true → they are resampled to a's size (bilinear, wrapping, so tiling is kept).
    bool resample = false;
};

// out = a + (op(a, b) − a)·m with m = opacity·mask (mask absent: m = opacity); for lerp this
// is the mix a → b by m. m is not clamped (opacity > 1 extrapolates). The output has a's
// channels and names. b must have a's channel count or 1 channel (then it applies to every
// channel of a); the mask must have 1 channel. Row-parallel, deterministic.
Image blend(const Image& a, const Image& b, const Image* mask, const BlendOptions& options,
            const CancelToken* cancel = nullptr);

// Bilinear, wrapping resample of `in` to width × height: output texel (x, y) samples the input
// at ((x + 0.5)·in.w/width − 0.5, (y + 0.5)·in.h/height − 0.5), so texel centres line up and a
// tileable image stays tileable. Same size returns a copy.
Image resampleWrapped(const Image& in, int width, int height, const CancelToken* cancel = nullptr);

}  // namespace mg

#include "levels.h"

#include <cmath>
#include <string>

#include "graph/error.h"
#include "nodes/edit/pointwise.h"

namespace mg {
namespace {

void validate(const LevelsParams& p) {
    for (float v : {p.inLow, p.inHigh, p.outLow, p.outHigh, p.gamma})
        if (!std::isfinite(v)) throw Error("levels: parameters must be finite");
    if (!(p.gamma > 0.0f))
        throw Error("levels: gamma must be > 0, got " + std::to_string(p.gamma));
}

// The same arithmetic as levelsValue, with the division and 1/gamma hoisted out of the loop.
struct LevelsCurve {
    explicit LevelsCurve(const LevelsParams& p)
        : p(p),
          threshold(p.inHigh == p.inLow),
          invRange(threshold ? 0.0f : 1.0f / (p.inHigh - p.inLow)),
          invGamma(1.0f / p.gamma) {}
    float operator()(float v) const {
        float t = threshold ? (v >= p.inLow ? 1.0f : 0.0f) : (v - p.inLow) * invRange;
        if (p.clamp) t = std::fmin(std::fmax(t, 0.0f), 1.0f);
        if (invGamma != 1.0f) t = std::copysign(std::pow(std::fabs(t), invGamma), t);
        return p.outLow + (p.outHigh - p.outLow) * t;
    }
    LevelsParams p;
    bool threshold;
    float invRange, invGamma;
};

}  // namespace

float levelsValue(float v, const LevelsParams& p) {
    validate(p);
    return LevelsCurve(p)(v);
}

Image levels(const Image& in, const LevelsParams& p, const CancelToken* cancel) {
    validate(p);
    return edit_detail::mapValues(in, cancel, LevelsCurve(p));
}

}  // namespace mg

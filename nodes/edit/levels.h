#pragma once
// Levels: remaps the input range [inLow, inHigh] to [outLow, outHigh] with a gamma curve.
#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

struct LevelsParams {
    float inLow = 0.0f, inHigh = 1.0f;
    float outLow = 0.0f, outHigh = 1.0f;
    float gamma = 1.0f;  // > 0; > 1 lifts the mid-tones, < 1 lowers them
    bool clamp = true;   // clamp t to [0,1] (the output to [outLow, outHigh])
};

// Per value v: t = (v − inLow) / (inHigh − inLow); if clamp, t = clamp(t, 0, 1);
// t' = sign(t)·|t|^(1/gamma) (odd extension, so unclamped values below inLow stay finite and
// monotone); out = outLow + (outHigh − outLow)·t'. inHigh == inLow is a hard threshold:
// t = (v ≥ inLow ? 1 : 0). Every channel alike. Throws mg::Error if gamma ≤ 0 or a parameter is
// not finite.
float levelsValue(float v, const LevelsParams& p);
Image levels(const Image& in, const LevelsParams& p, const CancelToken* cancel = nullptr);

}  // namespace mg

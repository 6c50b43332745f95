#pragma once
// Bilinear sampling on the torus at double-precision texel coordinates, shared by transform
// and warp. Internal to nodes/edit.
#include <cmath>

namespace mg::edit_detail {

// Coordinates closer than this to an integer are snapped to it, so that offsets and
// displacements that are whole texels up to rounding reproduce the input exactly.
inline constexpr double kSnapTexels = 1e-6;

// A sampling position resolved once and reused for every channel.
struct WrapTap {
    int x0, x1, y0, y1;
    float tx, ty;
};

inline void wrapAxis(double q, int n, int& i0, int& i1, float& t) {
    const double r = std::round(q);
    if (std::fabs(q - r) < kSnapTexels) q = r;
    q -= double(n) * std::floor(q / double(n));  // into [0, n)
    double f = std::floor(q);
    int i = int(f);
    if (i >= n) {  // q rounded up to n
        i = 0;
        f = q = 0.0;
    }
    i0 = i;
    i1 = i + 1 == n ? 0 : i + 1;
    t = float(q - f);
}

// (x, y) in texel index coordinates: (i, j) hits texel (i, j) exactly.
inline WrapTap wrapTap(double x, double y, int width, int height) {
    WrapTap tap;
    wrapAxis(x, width, tap.x0, tap.x1, tap.tx);
    wrapAxis(y, height, tap.y0, tap.y1, tap.ty);
    return tap;
}

inline float sampleTap(const float* plane, int width, const WrapTap& tap) {
    const float* r0 = plane + size_t(tap.y0) * width;
    const float* r1 = plane + size_t(tap.y1) * width;
    const float a = r0[tap.x0], b = r0[tap.x1], c = r1[tap.x0], d = r1[tap.x1];
    // With t = 0 each lerp returns its first operand exactly, so integer taps copy texels.
    const float top = a + (b - a) * tap.tx;
    const float bottom = c + (d - c) * tap.tx;
    return top + (bottom - top) * tap.ty;
}

}  // namespace mg::edit_detail

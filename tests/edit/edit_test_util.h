#pragma once
// Shared fixtures of the heightfield-edit suites: tileable test patterns, seam measurements,
// rolls and thread-count switching.
#include <QtTest>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "graph/image.h"
#include "graph/parallel.h"

namespace edittest {

// A smooth but busy tileable pattern: a sum of cosines with whole periods per tile (so it is
// exactly periodic), random frequencies, phases and amplitudes from `seed`. Values ≈ [0, 1].
inline mg::Image tileablePattern(int width, int height, int channels = 1, uint32_t seed = 1,
                                 int maxFrequency = 4) {
    std::vector<std::string> names;
    for (int c = 0; c < channels; ++c) names.push_back("c" + std::to_string(c));
    mg::Image img(width, height, names);
    uint32_t state = seed * 2654435761u + 12345u;
    auto next = [&] {
        state = state * 1664525u + 1013904223u;
        return double(state >> 8) / double(1u << 24);
    };
    for (int c = 0; c < channels; ++c) {
        struct Wave {
            int fx, fy;
            double phase, amplitude;
        };
        std::vector<Wave> waves;
        for (int i = 0; i < 6; ++i) {
            const int fx = int(next() * (2 * maxFrequency + 1)) - maxFrequency;
            const int fy = int(next() * (2 * maxFrequency + 1)) - maxFrequency;
            waves.push_back({fx, fy == 0 && fx == 0 ? 1 : fy, next() * 6.283185307179586,
                             0.08 + 0.1 * next()});
        }
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                double v = 0.5;
                for (const Wave& w : waves)
                    v += w.amplitude * std::cos(6.283185307179586 *
                                                    (double(w.fx) * x / width +
                                                     double(w.fy) * y / height) +
                                                w.phase);
                img.at(x, y, c) = float(v);
            }
    }
    return img;
}

struct SeamStats {
    double interior = 0.0;  // largest |difference| between neighbours inside the tile
    double seam = 0.0;      // largest |difference| between neighbours across the wrap-around
};

inline SeamStats seamStats(const mg::Image& img) {
    SeamStats s;
    const int W = img.width(), H = img.height();
    for (int c = 0; c < img.channelCount(); ++c)
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const double v = img.at(x, y, c);
                const double right = img.at((x + 1) % W, y, c);
                const double down = img.at(x, (y + 1) % H, c);
                double& dx = x + 1 == W ? s.seam : s.interior;
                dx = std::max(dx, std::fabs(right - v));
                double& dy = y + 1 == H ? s.seam : s.interior;
                dy = std::max(dy, std::fabs(down - v));
            }
    return s;
}

// The tiling check of the issue: no step across the seam larger than `factor` times the
// largest step between interior neighbours.
inline bool seamless(const mg::Image& img, double factor = 1.5) {
    const SeamStats s = seamStats(img);
    return s.seam <= factor * s.interior + 1e-7;
}

// out(x, y) = in(x − dx, y − dy) with wrap: the content moves by (dx, dy).
inline mg::Image roll(const mg::Image& in, int dx, int dy) {
    mg::Image out(in.width(), in.height(), in.channelNames());
    for (int c = 0; c < in.channelCount(); ++c)
        for (int y = 0; y < in.height(); ++y)
            for (int x = 0; x < in.width(); ++x) out.at(x, y, c) = in.atWrapped(x - dx, y - dy, c);
    return out;
}

inline double maxAbsDiff(const mg::Image& a, const mg::Image& b) {
    if (!a.sameShape(b)) return INFINITY;
    double m = 0.0;
    for (size_t i = 0; i < a.pixels().size(); ++i)
        m = std::max(m, std::fabs(double(a.pixels()[i]) - double(b.pixels()[i])));
    return m;
}

inline mg::Image fromValues(int width, int height, const std::vector<float>& values,
                            const std::string& name = "height") {
    mg::Image img = mg::Image::single(width, height, name);
    img.pixels().assign(values.begin(), values.end());
    return img;
}

// Runs f with 1 and with 2 threads and checks the results are bit-identical.
template <typename F>
void checkThreadIndependent(F f) {
    const int before = mg::threadCount();
    mg::setThreadCount(1);
    const mg::Image one = f();
    mg::setThreadCount(2);
    const mg::Image two = f();
    mg::setThreadCount(before);
    QVERIFY(one == two);
}

}  // namespace edittest

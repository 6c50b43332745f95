#include "shade_height.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "graph/parallel.h"

namespace mg {

glm::vec3 heightNormal(const Image& height, int x, int y, float depth) {
    const float dx = 0.5f * depth * (height.atWrapped(x + 1, y) - height.atWrapped(x - 1, y));
    const float dy = 0.5f * depth * (height.atWrapped(x, y + 1) - height.atWrapped(x, y - 1));
    return glm::normalize(glm::vec3(-dx, -dy, 1.0f));
}

Image shadeHeight(const Image& height, const HeightShading& s, const CancelToken* cancel) {
    const int w = height.width(), h = height.height();
    Image out(w, h, {"R", "G", "B"});
    const float az = glm::radians(s.lightAzimuth), el = glm::radians(s.lightElevation);
    const glm::vec3 light(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const glm::vec3 view(0.0f, 0.0f, 1.0f);
    const glm::vec3 half = glm::normalize(light + view);
    const float alpha = std::max(1e-3f, s.roughness * s.roughness), a2 = alpha * alpha;
    const float k = alpha / 2.0f;  // Smith-Schlick visibility for GGX
    parallelForRows(
        h,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float* r = out.row(0, y);
                float* g = out.row(1, y);
                float* b = out.row(2, y);
                for (int x = 0; x < w; ++x) {
                    const glm::vec3 n = heightNormal(height, x, y, s.depth);
                    const float nl = std::max(0.0f, glm::dot(n, light));
                    const float nv = std::max(1e-4f, glm::dot(n, view));
                    const float nh = std::max(0.0f, glm::dot(n, half));
                    const float d = nh * nh * (a2 - 1.0f) + 1.0f;
                    const float ndf = a2 / (float(M_PI) * d * d);
                    const float vis = 1.0f / ((nl * (1 - k) + k) * (nv * (1 - k) + k) * 4.0f);
                    const float vh = std::max(0.0f, glm::dot(view, half));
                    const float fresnel = s.specular + (1.0f - s.specular) * std::pow(1.0f - vh, 5.0f);
                    const float spec = s.specular > 0.0f ? ndf * vis * fresnel * nl : 0.0f;
                    const glm::vec3 c = s.albedo * (s.ambient + nl) + glm::vec3(spec);
                    r[x] = c.r;
                    g[x] = c.g;
                    b[x] = c.b;
                }
            }
        },
        cancel);
    return out;
}

}  // namespace mg

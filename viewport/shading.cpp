#include "viewport/shading.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <numbers>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

namespace {
constexpr float kPi = std::numbers::pi_v<float>;
float radians(float degrees) {
    return degrees * 0.017453292519943295f;
}
}  // namespace

glm::vec3 lightDirection(const LightSettings& light) {
    const float theta = radians(light.thetaDegrees), phi = radians(light.phiDegrees);
    return glm::vec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                     std::sin(theta) * std::sin(phi));
}

const char* toneMapName(ToneMap toneMap) {
    switch (toneMap) {
        case ToneMap::None:
            return "none";
        case ToneMap::Reinhard:
            return "reinhard";
        case ToneMap::Filmic:
            return "filmic";
    }
    return "?";
}

ToneMap toneMapFromName(const std::string& name) {
    for (ToneMap t : {ToneMap::None, ToneMap::Reinhard, ToneMap::Filmic})
        if (name == toneMapName(t)) return t;
    throw Error("unknown tone map '" + name + "' (none, reinhard, filmic)");
}

glm::vec3 applyToneMap(const glm::vec3& linear, ToneMap toneMap, float exposure) {
    const glm::vec3 c = glm::max(linear, glm::vec3(0.0f)) * std::exp2(exposure);
    switch (toneMap) {
        case ToneMap::None:
            return linear * std::exp2(exposure);
        case ToneMap::Reinhard:
            return c / (glm::vec3(1.0f) + c);
        case ToneMap::Filmic: {
            // Narkowicz's fit of the ACES RRT+ODT curve (input pre-scaled by 0.6 as he suggests).
            const glm::vec3 x = 0.6f * c;
            return glm::clamp((x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f),
                              glm::vec3(0.0f), glm::vec3(1.0f));
        }
    }
    return c;
}

HeightfieldTexture makeHeightfieldTexture(const Image* heightfield) {
    HeightfieldTexture texture;
    if (!heightfield || heightfield->empty() || heightfield->channelCount() == 0) {
        texture.width = texture.height = 1;
        texture.rgba = {0.0f, 0.0f, 0.0f, 0.5f};
        return texture;
    }
    const int channel = std::max(0, heightfield->channelIndex("height"));
    const int w = heightfield->width(), h = heightfield->height();
    texture.width = w;
    texture.height = h;
    texture.rgba.resize(size_t(w) * size_t(h) * 4);
    const float* src = heightfield->channel(channel);
    float lo = src[0], hi = src[0];
    for (size_t i = 0; i < heightfield->pixelCount(); ++i) {
        lo = std::min(lo, src[i]);
        hi = std::max(hi, src[i]);
    }
    const float invRange = hi > lo ? 1.0f / (hi - lo) : 0.0f;
    parallelForRows(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* row = src + size_t(y) * w;
            const float* up = src + size_t(wrapIndex(y - 1, h)) * w;
            const float* down = src + size_t(wrapIndex(y + 1, h)) * w;
            float* out = texture.rgba.data() + size_t(y) * w * 4;
            for (int x = 0; x < w; ++x) {
                const int xl = x == 0 ? w - 1 : x - 1, xr = x + 1 == w ? 0 : x + 1;
                out[4 * x + 0] = 0.5f * (row[xr] - row[xl]);
                out[4 * x + 1] = 0.5f * (down[x] - up[x]);
                out[4 * x + 2] = row[x];
                out[4 * x + 3] = invRange > 0.0f ? (row[x] - lo) * invRange : 0.5f;
            }
        }
    });
    return texture;
}

glm::vec4 sampleBilinearWrapped(const HeightfieldTexture& texture, glm::vec2 uv) {
    const float x = uv.x * float(texture.width) - 0.5f;
    const float y = uv.y * float(texture.height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const float tx = x - fx, ty = y - fy;
    const int x0 = wrapIndex(int(fx), texture.width), y0 = wrapIndex(int(fy), texture.height);
    const int x1 = x0 + 1 == texture.width ? 0 : x0 + 1;
    const int y1 = y0 + 1 == texture.height ? 0 : y0 + 1;
    auto texel = [&](int xi, int yi) {
        const float* p = texture.rgba.data() + (size_t(yi) * texture.width + xi) * 4;
        return glm::vec4(p[0], p[1], p[2], p[3]);
    };
    return (1.0f - ty) * ((1.0f - tx) * texel(x0, y0) + tx * texel(x1, y0)) +
           ty * ((1.0f - tx) * texel(x0, y1) + tx * texel(x1, y1));
}

glm::vec3 shadeHeightfield(const HeightfieldTexture& texture, const HeightfieldLook& look,
                           const LightSettings& light, const SurfacePoint& point,
                           const glm::vec3& eye) {
    const glm::vec3 V = glm::normalize(eye - point.position);
    const glm::vec3 L = lightDirection(light);
    glm::vec2 uv = point.uv;
    if (look.parallax) {
        // One-step parallax: shift by the height (texels) along the view ray's tangent part.
        const glm::vec3 viewTs(glm::dot(V, point.tangent), glm::dot(V, point.bitangent),
                               std::max(glm::dot(V, point.normal), 0.2f));
        const float h = sampleBilinearWrapped(texture, uv).z * look.bumpStrength;
        uv += glm::vec2(viewTs.x / float(texture.width), viewTs.y / float(texture.height)) *
              (h / viewTs.z);
    }
    const glm::vec4 t = sampleBilinearWrapped(texture, uv);
    const glm::vec3 nTs =
        glm::normalize(glm::vec3(-look.bumpStrength * t.x, -look.bumpStrength * t.y, 1.0f));
    const glm::vec3 N =
        glm::normalize(nTs.x * point.tangent + nTs.y * point.bitangent + nTs.z * point.normal);
    const glm::vec3 albedo = look.albedo * (1.0f - look.cavity + look.cavity * t.w);

    // The mesh normal decides whether the light reaches the surface at all.
    const float horizon = std::clamp(glm::dot(point.normal, L) * 8.0f + 0.5f, 0.0f, 1.0f);
    const float nl = std::max(glm::dot(N, L), 0.0f) * horizon;
    const float nv = std::max(glm::dot(N, V), 1e-4f);
    const glm::vec3 H = glm::normalize(L + V);
    const float nh = std::max(glm::dot(N, H), 0.0f);
    const float vh = std::max(glm::dot(V, H), 0.0f);
    const float alpha = std::max(look.roughness * look.roughness, 1e-3f);
    const float a2 = alpha * alpha;
    const float dDenominator = nh * nh * (a2 - 1.0f) + 1.0f;
    const float D = a2 / (kPi * dDenominator * dDenominator);
    const float k = alpha / 2.0f;
    const float G = (nl / (nl * (1.0f - k) + k)) * (nv / (nv * (1.0f - k) + k));
    const float F = look.specular + (1.0f - look.specular) * std::pow(1.0f - vh, 5.0f);
    const float specular = nl > 0.0f ? D * G * F / (4.0f * nl * nv) : 0.0f;

    const glm::vec3 direct =
        (albedo / kPi + glm::vec3(specular)) * light.color * (light.intensity * nl);
    const float skyWeight = 0.5f + 0.5f * N.y;
    const glm::vec3 ambient = light.ambient * albedo *
                              (skyWeight * light.skyColor + (1.0f - skyWeight) * light.groundColor);
    return direct + ambient;
}

Image renderPlaneHeightfieldCpu(int width, int height, const OrbitCamera& camera,
                                const HeightfieldTexture& texture, const HeightfieldLook& look,
                                const LightSettings& light, float tiling,
                                const glm::vec3& background) {
    if (width <= 0 || height <= 0) throw Error("CPU render: image size must be positive");
    Image image(width, height, {"r", "g", "b"});
    const float aspect = float(width) / float(height);
    const glm::mat4 inverseViewProjection = glm::inverse(camera.projection(aspect) * camera.view());
    const glm::vec3 eye = camera.position();
    parallelForRows(height, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            for (int x = 0; x < width; ++x) {
                // Pixel centre in normalised device coordinates (row 0 at the top).
                const float ndcX = (float(x) + 0.5f) / float(width) * 2.0f - 1.0f;
                const float ndcY = 1.0f - (float(y) + 0.5f) / float(height) * 2.0f;
                glm::vec4 farPoint = inverseViewProjection * glm::vec4(ndcX, ndcY, 1.0f, 1.0f);
                const glm::vec3 direction = glm::normalize(glm::vec3(farPoint) / farPoint.w - eye);
                glm::vec3 colour = background;
                if (std::abs(direction.y) > 1e-8f) {
                    const float s = -eye.y / direction.y;
                    const glm::vec3 p = eye + s * direction;
                    if (s > 0.0f && std::abs(p.x) <= 1.0f && std::abs(p.z) <= 1.0f &&
                        eye.y > 0.0f) {
                        SurfacePoint point;
                        point.position = p;
                        point.tangent = {1, 0, 0};
                        point.bitangent = {0, 0, 1};
                        point.normal = {0, 1, 0};
                        point.uv = glm::vec2((p.x + 1.0f) / 2.0f, (p.z + 1.0f) / 2.0f) * tiling;
                        colour = shadeHeightfield(texture, look, light, point, eye);
                    }
                }
                image.at(x, y, 0) = colour.r;
                image.at(x, y, 1) = colour.g;
                image.at(x, y, 2) = colour.b;
            }
        }
    });
    return image;
}

}  // namespace mg

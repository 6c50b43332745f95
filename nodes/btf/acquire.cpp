#include "nodes/btf/acquire.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

namespace {

constexpr float kInvPi = float(1.0 / std::numbers::pi);

// A wrapped planar float grid with fast bilinear sampling (integer coordinates hit texels).
struct Grid {
    int w = 0, h = 0;
    std::vector<float> v;
    float at(int x, int y) const { return v[size_t(wrapIndex(y, h)) * w + wrapIndex(x, w)]; }
    float sample(float x, float y) const {
        float fx = std::floor(x), fy = std::floor(y);
        int x0 = wrapIndex(int(fx), w), y0 = wrapIndex(int(fy), h);
        int x1 = x0 + 1 == w ? 0 : x0 + 1, y1 = y0 + 1 == h ? 0 : y0 + 1;
        float tx = x - fx, ty = y - fy;
        const float* r0 = v.data() + size_t(y0) * w;
        const float* r1 = v.data() + size_t(y1) * w;
        float a = r0[x0] + tx * (r0[x1] - r0[x0]);
        float b = r1[x0] + tx * (r1[x1] - r1[x0]);
        return a + ty * (b - a);
    }
};

struct Scene {
    Grid height;  // in texels (already × depth)
    Grid nx, ny, nz;
    Grid red, green, blue;
    float hMin = 0, hMax = 0, hMean = 0;
    float shadowBias = 0;

    glm::vec3 normal(float x, float y) const {
        glm::vec3 n(nx.sample(x, y), ny.sample(x, y), nz.sample(x, y));
        return glm::normalize(n);
    }
    glm::vec3 albedo(float x, float y) const {
        return {red.sample(x, y), green.sample(x, y), blue.sample(x, y)};
    }

    // Where the view ray of texel (x, y) first meets the surface (see acquire.h).
    glm::vec2 visiblePoint(float x, float y, const glm::vec3& wo) const {
        float rxy = std::hypot(wo.x, wo.y);
        if (rxy < 1e-6f || hMax <= hMin) return {x, y};
        float wz = std::max(wo.z, 1e-3f);
        auto above = [&](float t) {  // ray height minus surface height at ray parameter t
            return hMean + t * wz - height.sample(x + t * wo.x, y + t * wo.y);
        };
        const float tTop = (hMax - hMean) / wz, tBottom = (hMin - hMean) / wz;
        const float dt = 0.5f / rxy;  // half a texel sideways per step
        float t = tTop;
        if (above(t) <= 0.0f) return {x + t * wo.x, y + t * wo.y};
        for (;;) {
            float tn = std::max(t - dt, tBottom);
            if (above(tn) <= 0.0f || tn <= tBottom) {
                float hi = t, lo = tn;  // above(hi) > 0 >= above(lo)
                for (int i = 0; i < 8; ++i) {
                    float mid = 0.5f * (hi + lo);
                    (above(mid) > 0.0f ? hi : lo) = mid;
                }
                float tHit = 0.5f * (hi + lo);
                return {x + tHit * wo.x, y + tHit * wo.y};
            }
            t = tn;
        }
    }

    // 1 if the light reaches the surface point (x, y, z) along wi, else 0.
    float lightVisibility(float x, float y, float z, const glm::vec3& wi) const {
        if (wi.z <= 0.0f) return 0.0f;
        float rxy = std::hypot(wi.x, wi.y);
        if (rxy < 1e-6f) return 1.0f;
        const float dt = 0.5f / rxy;
        const float tEnd = (hMax - z) / wi.z;
        for (int k = 1;; ++k) {
            float t = k * dt;
            if (t > tEnd) return 1.0f;
            if (height.sample(x + t * wi.x, y + t * wi.y) > z + t * wi.z + shadowBias)
                return 0.0f;
        }
    }

    // First surface point hit from (x, y, z) along d, or false when the ray escapes.
    bool traceUp(float x, float y, float z, const glm::vec3& d, glm::vec2& hit) const {
        float rxy = std::hypot(d.x, d.y);
        if (rxy < 1e-6f || d.z <= 0.0f) return false;
        const float dt = 0.5f / rxy;
        const float tEnd = (hMax - z) / d.z;
        for (int k = 1;; ++k) {
            float t = k * dt;
            if (t > tEnd) return false;
            if (height.sample(x + t * d.x, y + t * d.y) > z + t * d.z + shadowBias) {
                hit = {x + t * d.x, y + t * d.y};
                return true;
            }
        }
    }
};

Scene buildScene(const Image& heightImage, const Image* albedo, const AcquireParams& p) {
    const int w = heightImage.width(), h = heightImage.height();
    if (w <= 0 || h <= 0 || heightImage.channelCount() < 1)
        throw Error("btf.acquire: the height input is empty");
    if (!std::isfinite(p.depth) || p.depth < 0.0f)
        throw Error("btf.acquire: parameter 'depth' must be finite and >= 0");
    Scene s;
    auto grid = [&](Grid& g) { g.w = w, g.h = h, g.v.assign(size_t(w) * h, 0.0f); };
    for (Grid* g : {&s.height, &s.nx, &s.ny, &s.nz, &s.red, &s.green, &s.blue}) grid(*g);
    const float* src = heightImage.channel(0);
    double sum = 0.0;
    s.hMin = s.hMax = src[0] * p.depth;
    for (size_t i = 0; i < s.height.v.size(); ++i) {
        float v = src[i] * p.depth;
        if (!std::isfinite(v)) throw Error("btf.acquire: the height input holds NaN or infinity");
        s.height.v[i] = v;
        s.hMin = std::min(s.hMin, v), s.hMax = std::max(s.hMax, v);
        sum += v;
    }
    s.hMean = float(sum / double(s.height.v.size()));
    s.hMean = std::clamp(s.hMean, s.hMin, s.hMax);
    s.shadowBias = 1e-3f * std::max(1.0f, s.hMax - s.hMin);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            glm::vec3 n(-0.5f * (s.height.at(x + 1, y) - s.height.at(x - 1, y)),
                        -0.5f * (s.height.at(x, y + 1) - s.height.at(x, y - 1)), 1.0f);
            n = glm::normalize(n);
            size_t i = size_t(y) * w + x;
            s.nx.v[i] = n.x, s.ny.v[i] = n.y, s.nz.v[i] = n.z;
        }
    if (albedo) {
        if (albedo->width() != w || albedo->height() != h)
            throw Error("btf.acquire: the albedo input (" + std::to_string(albedo->width()) + "×" +
                        std::to_string(albedo->height()) + ") differs in size from the height (" +
                        std::to_string(w) + "×" + std::to_string(h) + ")");
        if (albedo->channelCount() != 1 && albedo->channelCount() < 3)
            throw Error("btf.acquire: the albedo input needs 1 (grey) or 3 (RGB) channels");
        bool rgb = albedo->channelCount() >= 3;
        std::copy_n(albedo->channel(0), s.red.v.size(), s.red.v.begin());
        std::copy_n(albedo->channel(rgb ? 1 : 0), s.red.v.size(), s.green.v.begin());
        std::copy_n(albedo->channel(rgb ? 2 : 0), s.red.v.size(), s.blue.v.begin());
    } else {
        std::fill(s.red.v.begin(), s.red.v.end(), p.albedo.x);
        std::fill(s.green.v.begin(), s.green.v.end(), p.albedo.y);
        std::fill(s.blue.v.begin(), s.blue.v.end(), p.albedo.z);
    }
    return s;
}

// 16 cosine-distributed directions (stratified 4 × 4) in a frame around n.
std::vector<glm::vec3> gatherDirections(const glm::vec3& n) {
    glm::vec3 t = std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    glm::vec3 b = glm::normalize(glm::cross(n, t));
    t = glm::cross(b, n);
    std::vector<glm::vec3> dirs;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            float u = (i + 0.5f) / 4.0f, phi = 2.0f * float(std::numbers::pi) * (j + 0.5f * (i & 1) + 0.25f) / 4.0f;
            float r = std::sqrt(u), z = std::sqrt(1.0f - u);
            dirs.push_back(glm::normalize(r * std::cos(phi) * t + r * std::sin(phi) * b + z * n));
        }
    return dirs;
}

}  // namespace

glm::vec3 evaluateBrdf(const BrdfParams& brdf, const glm::vec3& albedo, const glm::vec3& n,
                       const glm::vec3& wi, const glm::vec3& wo) {
    float nl = glm::dot(n, wi), nv = glm::dot(n, wo);
    if (nl <= 0.0f || nv <= 0.0f) return glm::vec3(0.0f);
    glm::vec3 f = albedo * kInvPi;
    if (brdf.model == BrdfModel::Lambert) return f;
    float alpha = std::max(brdf.roughness * brdf.roughness, 1e-4f), a2 = alpha * alpha;
    glm::vec3 hv = glm::normalize(wi + wo);
    float nh = std::max(glm::dot(n, hv), 0.0f), vh = std::max(glm::dot(wo, hv), 0.0f);
    float denom = nh * nh * (a2 - 1.0f) + 1.0f;
    float D = a2 * kInvPi / (denom * denom);
    // Height-correlated Smith: G / (4 nl nv) folded into one visibility term.
    float Vis = 0.5f / (nl * std::sqrt(nv * nv * (1.0f - a2) + a2) +
                        nv * std::sqrt(nl * nl * (1.0f - a2) + a2));
    glm::vec3 F0 = brdf.specular * brdf.tint;
    float m = 1.0f - vh, m5 = (m * m) * (m * m) * m;
    glm::vec3 F = F0 + (glm::vec3(1.0f) - F0) * m5;
    return f + D * Vis * F;
}

BtfData acquireBtf(const Image& heightImage, const Image* albedoImage, const AcquireParams& p,
                   const AngularSampling& lights, const AngularSampling& views,
                   const CancelToken* cancel, const ProgressFn& progress) {
    if (p.brdf.roughness < 0.0f || p.brdf.roughness > 1.0f)
        throw Error("btf.acquire: parameter 'roughness' must lie in [0, 1]");
    if (p.brdf.specular < 0.0f || p.brdf.specular > 1.0f)
        throw Error("btf.acquire: parameter 'specular' must lie in [0, 1]");
    const Scene scene = buildScene(heightImage, albedoImage, p);
    const int w = heightImage.width(), h = heightImage.height();
    BtfData btf(w, h, lights, views);
    const auto& L = btf.lights().directions;
    const auto& V = btf.views().directions;
    const int nl = int(L.size()), nv = int(V.size());

    // Optional bounce: per light, the diffuse irradiance that neighbouring surface points
    // reflect onto each texel (RGB, on the texel grid; sampled bilinearly at visible points).
    std::vector<Grid> bounce;  // [light * 3 + channel]
    if (p.interreflection) {
        const size_t texels = size_t(w) * h;
        constexpr int kRays = 16;
        std::vector<glm::vec2> hits(texels * kRays);
        std::vector<unsigned char> hitMask(texels * kRays, 0);
        parallelForRows(h, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < w; ++x) {
                    size_t i = size_t(y) * w + x;
                    glm::vec3 n(scene.nx.v[i], scene.ny.v[i], scene.nz.v[i]);
                    auto dirs = gatherDirections(n);
                    for (int k = 0; k < kRays; ++k)
                        hitMask[i * kRays + k] = scene.traceUp(float(x), float(y), scene.height.v[i],
                                                               dirs[k], hits[i * kRays + k]);
                }
        }, cancel, 4);
        bounce.resize(size_t(nl) * 3);
        Grid direct;
        direct.w = w, direct.h = h, direct.v.resize(texels);
        for (int l = 0; l < nl; ++l) {
            parallelForRows(h, [&](int y0, int y1) {
                for (int y = y0; y < y1; ++y)
                    for (int x = 0; x < w; ++x) {
                        size_t i = size_t(y) * w + x;
                        float c = scene.nx.v[i] * L[l].x + scene.ny.v[i] * L[l].y + scene.nz.v[i] * L[l].z;
                        direct.v[i] = c <= 0.0f ? 0.0f
                                      : p.shadows ? c * scene.lightVisibility(float(x), float(y), scene.height.v[i], L[l])
                                                  : c;
                    }
            }, cancel);
            for (int c = 0; c < 3; ++c) {
                Grid& g = bounce[size_t(l) * 3 + c];
                g.w = w, g.h = h, g.v.assign(texels, 0.0f);
            }
            parallelForRows(h, [&](int y0, int y1) {
                for (int y = y0; y < y1; ++y)
                    for (int x = 0; x < w; ++x) {
                        size_t i = size_t(y) * w + x;
                        glm::vec3 sum(0.0f);
                        for (int k = 0; k < kRays; ++k) {
                            if (!hitMask[i * kRays + k]) continue;
                            glm::vec2 q = hits[i * kRays + k];
                            sum += scene.albedo(q.x, q.y) * direct.sample(q.x, q.y);
                        }
                        sum /= float(kRays);  // (π / K) Σ ρ/π E = (1/K) Σ ρ E
                        for (int c = 0; c < 3; ++c) bounce[size_t(l) * 3 + c].v[i] = sum[c];
                    }
            }, cancel);
        }
    }

    std::atomic<int> rowsDone{0};
    parallelForRows(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            if (cancel) cancel->checkCancelled();
            for (int x = 0; x < w; ++x) {
                half* out = btf.abrdf(x, y);
                for (int v = 0; v < nv; ++v) {
                    const glm::vec3 wo = V[v];
                    const glm::vec2 q = scene.visiblePoint(float(x), float(y), wo);
                    const glm::vec3 n = scene.normal(q.x, q.y);
                    const glm::vec3 rho = scene.albedo(q.x, q.y);
                    const float zq = scene.height.sample(q.x, q.y);
                    for (int l = 0; l < nl; ++l) {
                        const glm::vec3 wi = L[l];
                        glm::vec3 c(0.0f);
                        float cosLight = glm::dot(n, wi);
                        if (cosLight > 0.0f) {
                            float vis = p.shadows ? scene.lightVisibility(q.x, q.y, zq, wi) : 1.0f;
                            if (vis > 0.0f) c = evaluateBrdf(p.brdf, rho, n, wi, wo) * (cosLight * vis);
                        }
                        if (!bounce.empty() && glm::dot(n, wo) > 0.0f)
                            for (int k = 0; k < 3; ++k)
                                c[k] += rho[k] * kInvPi * bounce[size_t(l) * 3 + k].sample(q.x, q.y);
                        half* o = out + (size_t(v) * nl + l) * 3;
                        o[0] = half(c.x), o[1] = half(c.y), o[2] = half(c.z);
                    }
                }
            }
            int done = ++rowsDone;
            if (progress) progress(float(done) / float(h));
        }
    }, cancel, 1);
    return btf;
}

}  // namespace mg

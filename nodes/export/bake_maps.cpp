#include "nodes/export/bake_maps.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/btf/reconstruct.h"

namespace mg {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr int kRoughnessSteps = 20;

float roughnessCandidate(int k) {
    return 0.05f + (1.0f - 0.05f) * float(k) / float(kRoughnessSteps - 1);
}

float ggxD(float cosH, float alpha) {
    const float a2 = alpha * alpha;
    const float d = cosH * cosH * (a2 - 1.0f) + 1.0f;
    return a2 / (kPi * d * d);
}

// Smith's Λ for GGX, for the height-correlated masking-shadowing G2 = 1 / (1 + Λi + Λo).
float ggxLambda(float cosTheta, float alpha) {
    const float c2 = std::max(cosTheta * cosTheta, 1e-6f);
    return 0.5f * (-1.0f + std::sqrt(1.0f + alpha * alpha * (1.0f - c2) / c2));
}

// The shape of a GGX lobe in BTF units (cosine included): D G F / (4 cosθo), F Schlick's with
// a dielectric F0 = 0.04 (the scale is fitted, only the angular shape matters).
float lobeShape(const glm::vec3& wi, const glm::vec3& wo, float roughness) {
    const float alpha = roughness * roughness;
    const glm::vec3 h = glm::normalize(wi + wo);
    const float g = 1.0f / (1.0f + ggxLambda(wi.z, alpha) + ggxLambda(wo.z, alpha));
    const float f = 0.04f + 0.96f * std::pow(1.0f - std::clamp(glm::dot(wi, h), 0.0f, 1.0f), 5.0f);
    return ggxD(std::max(h.z, 0.0f), alpha) * g * f / (4.0f * std::max(wo.z, 0.05f));
}

}  // namespace

void estimateRoughnessAndAlbedo(const Btf& btf, float maxThetaDegrees, Image& roughness,
                                Image& albedo, const CancelToken* cancel) {
    const auto& lights = btf.lights().directions;
    const auto& views = btf.views().directions;
    const float minCos = std::cos(maxThetaDegrees * kPi / 180.0f) - 1e-4f;
    std::vector<int> keptLights, keptViews;
    for (int l = 0; l < int(lights.size()); ++l)
        if (lights[size_t(l)].z >= minCos) keptLights.push_back(l);
    for (int v = 0; v < int(views.size()); ++v)
        if (views[size_t(v)].z >= minCos) keptViews.push_back(v);
    if (keptLights.size() < 2 || keptViews.empty())
        throw Error("bake: the BTF has too few directions within " +
                    std::to_string(int(maxThetaDegrees)) + "° of the normal");
    const size_t nl = keptLights.size(), nv = keptViews.size(), pairs = nl * nv;

    // Basis vectors over the kept pairs (view-major, light fastest).
    std::vector<float> lambert(pairs);
    std::vector<float> lobes(size_t(kRoughnessSteps) * pairs);
    for (size_t j = 0; j < nv; ++j) {
        const glm::vec3 wo = views[size_t(keptViews[j])];
        for (size_t i = 0; i < nl; ++i) {
            const glm::vec3 wi = lights[size_t(keptLights[i])];
            const size_t p = j * nl + i;
            lambert[p] = std::max(wi.z, 0.0f) / kPi;
            for (int k = 0; k < kRoughnessSteps; ++k)
                lobes[size_t(k) * pairs + p] = lobeShape(wi, wo, roughnessCandidate(k));
        }
    }
    auto dot = [](const float* a, const float* b, size_t n) {
        double s = 0.0;
        for (size_t i = 0; i < n; ++i) s += double(a[i]) * b[i];
        return s;
    };
    auto sum = [](const float* a, size_t n) {
        double s = 0.0;
        for (size_t i = 0; i < n; ++i) s += a[i];
        return s;
    };
    const double cc = dot(lambert.data(), lambert.data(), pairs), cSum = sum(lambert.data(), pairs);
    std::vector<double> cm(kRoughnessSteps), mm(kRoughnessSteps), mSum(kRoughnessSteps);
    for (int k = 0; k < kRoughnessSteps; ++k) {
        const float* m = lobes.data() + size_t(k) * pairs;
        cm[size_t(k)] = dot(lambert.data(), m, pairs);
        mm[size_t(k)] = dot(m, m, pairs);
        mSum[size_t(k)] = sum(m, pairs);
    }
    // Non-negative least squares for Y ≈ a c + s m with two unknowns: the unconstrained
    // solution, else the better of the two one-term fits.
    struct Fit {
        double a = 0, s = 0, residual = 0;
    };
    auto fit = [&](double yc, double ym, double yy, int k) {
        Fit f;
        const double det = cc * mm[size_t(k)] - cm[size_t(k)] * cm[size_t(k)];
        if (det > 1e-20) {
            f.a = (yc * mm[size_t(k)] - ym * cm[size_t(k)]) / det;
            f.s = (ym * cc - yc * cm[size_t(k)]) / det;
        }
        if (f.a < 0 || f.s < 0 || det <= 1e-20) {
            const double aOnly = std::max(yc / cc, 0.0), sOnly = std::max(ym / mm[size_t(k)], 0.0);
            const double rA = yy - aOnly * yc, rS = yy - sOnly * ym;
            f = rA <= rS ? Fit{aOnly, 0.0, 0.0} : Fit{0.0, sOnly, 0.0};
        }
        f.residual = yy - 2 * (f.a * yc + f.s * ym) + f.a * f.a * cc +
                     2 * f.a * f.s * cm[size_t(k)] + f.s * f.s * mm[size_t(k)];
        return f;
    };

    const int w = btf.width(), h = btf.height();
    roughness = Image(w, h, {"roughness"});
    albedo = Image(w, h, {"R", "G", "B"});
    double lightCos2 = 0.0;
    for (size_t i = 0; i < nl; ++i) lightCos2 += double(lambert[i]) * lambert[i] * kPi * kPi;
    parallelForRows(
        h,
        [&](int y0, int y1) {
            std::vector<float> rgb(pairs * 3), lum(pairs), channel(pairs);
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < w; ++x) {
                    for (size_t j = 0; j < nv; ++j)
                        for (size_t i = 0; i < nl; ++i) {
                            const glm::vec3 c = btf.value(x, y, keptLights[i], keptViews[j]);
                            const size_t p = j * nl + i;
                            rgb[p * 3 + 0] = c.r;
                            rgb[p * 3 + 1] = c.g;
                            rgb[p * 3 + 2] = c.b;
                            lum[p] = 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b;
                        }
                    const double yc = dot(lum.data(), lambert.data(), pairs);
                    const double yy = dot(lum.data(), lum.data(), pairs);
                    int best = kRoughnessSteps - 1;
                    Fit bestFit;
                    bestFit.residual = 1e300;
                    for (int k = 0; k < kRoughnessSteps; ++k) {
                        const double ym = dot(lum.data(), lobes.data() + size_t(k) * pairs, pairs);
                        const Fit f = fit(yc, ym, yy, k);
                        if (f.residual < bestFit.residual) {
                            bestFit = f;
                            best = k;
                        }
                    }
                    const double lobeEnergy = bestFit.s * mSum[size_t(best)];
                    const double total = bestFit.a * cSum + lobeEnergy;
                    const bool matte = !(total > 0.0) || lobeEnergy < 0.02 * total;
                    roughness.at(x, y, 0) = matte ? 1.0f : roughnessCandidate(best);

                    const float* m = lobes.data() + size_t(best) * pairs;
                    for (int c = 0; c < 3; ++c) {
                        for (size_t p = 0; p < pairs; ++p) channel[p] = rgb[p * 3 + size_t(c)];
                        const Fit f = matte ? Fit{}
                                            : fit(dot(channel.data(), lambert.data(), pairs),
                                                  dot(channel.data(), m, pairs),
                                                  dot(channel.data(), channel.data(), pairs), best);
                        double rho = 0.0;
                        for (size_t j = 0; j < nv; ++j) {
                            double s = 0.0;
                            for (size_t i = 0; i < nl; ++i) {
                                const size_t p = j * nl + i;
                                s += (channel[p] - f.s * m[p]) * double(lambert[p]) * kPi;
                            }
                            rho += kPi * s / lightCos2;
                        }
                        albedo.at(x, y, c) = std::clamp(float(rho / double(nv)), 0.0f, 1.0f);
                    }
                }
        },
        cancel, 2);
}

Image resampleWrapped(const Image& image, int size) {
    if (size <= 0 || (image.width() == size && image.height() == size)) return image;
    Image out(size, size, image.channelNames());
    const float sx = float(image.width()) / float(size), sy = float(image.height()) / float(size);
    parallelForRows(size, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < size; ++x)
                for (int c = 0; c < image.channelCount(); ++c)
                    out.at(x, y, c) = image.sampleWrapped((float(x) + 0.5f) * sx - 0.5f,
                                                          (float(y) + 0.5f) * sy - 0.5f, c);
    });
    return out;
}

namespace {

// Unit normals after resampling (bilinear blends shorten them).
Image renormalised(Image normals) {
    for (int y = 0; y < normals.height(); ++y)
        for (int x = 0; x < normals.width(); ++x) {
            glm::vec3 n(normals.at(x, y, 0), normals.at(x, y, 1), normals.at(x, y, 2));
            n = glm::length(n) > 0.0f ? glm::normalize(n) : glm::vec3(0, 0, 1);
            for (int c = 0; c < 3; ++c) normals.at(x, y, c) = n[c];
        }
    return normals;
}

}  // namespace

BakedMaps bakeBtfMaps(const Btf& btf, const BakeParams& params, const CancelToken* cancel,
                      const ProgressFn& progress) {
    if (params.size < 0 || params.size > 16384) throw Error("bake: size must be in [0, 16384]");
    if (btf.width() <= 0 || btf.height() <= 0) throw Error("bake: the BTF is empty");
    MesostructureReconstruction r = reconstructMesostructure(btf, ReconstructParams{}, cancel);
    if (progress) progress(0.4f);
    BakedMaps maps;
    estimateRoughnessAndAlbedo(btf, params.maxThetaDegrees, maps.roughness, maps.albedo, cancel);
    if (progress) progress(0.95f);
    maps.height = resampleWrapped(r.height, params.size);
    maps.normal = renormalised(resampleWrapped(r.normals, params.size));
    maps.albedo = resampleWrapped(maps.albedo, params.size);
    maps.roughness = resampleWrapped(maps.roughness, params.size);
    if (progress) progress(1.0f);
    return maps;
}

BakedMaps bakeHeightfieldMaps(const Image& height, float bumpStrength, int size) {
    if (height.empty() || height.channelCount() == 0) throw Error("bake: the heightfield is empty");
    const int channel = std::max(0, height.channelIndex("height"));
    const int w = height.width(), h = height.height();
    BakedMaps maps;
    maps.height = Image::single(w, h, "height");
    maps.normal = Image(w, h, {"normal.x", "normal.y", "normal.z"});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            maps.height.at(x, y) = height.at(x, y, channel);
            const float dx =
                0.5f * (height.atWrapped(x + 1, y, channel) - height.atWrapped(x - 1, y, channel));
            const float dy =
                0.5f * (height.atWrapped(x, y + 1, channel) - height.atWrapped(x, y - 1, channel));
            const glm::vec3 n =
                glm::normalize(glm::vec3(-bumpStrength * dx, -bumpStrength * dy, 1));
            for (int c = 0; c < 3; ++c) maps.normal.at(x, y, c) = n[c];
        }
    maps.height = resampleWrapped(maps.height, size);
    maps.normal = renormalised(resampleWrapped(maps.normal, size));
    return maps;
}

}  // namespace mg

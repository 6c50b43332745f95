#include "nodes/btf/reconstruct.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <glm/geometric.hpp>
#include <memory>
#include <mutex>
#include <numbers>
#include <numeric>

#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/btf/btf_data.h"

namespace mg {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr int kMinLights = 3;
constexpr float kMinNormalZ = 0.1f;  // caps |gradient| at ~10 for near-horizontal normals

// FFTW's planner is not thread-safe (execution is): every plan is made and destroyed under
// this lock. FFTW_ESTIMATE plans are a pure function of the sizes, so results are
// reproducible run to run.
std::mutex& fftwPlannerMutex() {
    static std::mutex m;
    return m;
}

struct FftwFree {
    void operator()(void* p) const { fftwf_free(p); }
};
using RealBuffer = std::unique_ptr<float[], FftwFree>;
using ComplexBuffer = std::unique_ptr<fftwf_complex[], FftwFree>;

class FftwPlan {
public:
    explicit FftwPlan(fftwf_plan plan) : plan_(plan) {
        if (!plan_) throw Error("FFTW could not create a plan");
    }
    ~FftwPlan() {
        std::lock_guard lock(fftwPlannerMutex());
        fftwf_destroy_plan(plan_);
    }
    FftwPlan(const FftwPlan&) = delete;
    FftwPlan& operator=(const FftwPlan&) = delete;
    void execute() const { fftwf_execute(plan_); }

private:
    fftwf_plan plan_;
};

float luminance(float r, float g, float b) {
    return 0.2126f * r + 0.7152f * g + 0.0722f * b;
}

// Solves (Σ L Lᵀ) b = Σ I L over the selected lights; false if the system is singular.
bool solveLambert(const std::vector<glm::dvec3>& dirs, const float* lum, const uint8_t* keep, int n,
                  glm::dvec3& b) {
    double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
    glm::dvec3 r(0.0);
    for (int l = 0; l < n; ++l) {
        if (!keep[l]) continue;
        const glm::dvec3& d = dirs[l];
        a00 += d.x * d.x, a01 += d.x * d.y, a02 += d.x * d.z;
        a11 += d.y * d.y, a12 += d.y * d.z, a22 += d.z * d.z;
        r += double(lum[l]) * d;
    }
    // Cramer's rule on the symmetric 3×3 system.
    const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22,
                 c02 = a01 * a12 - a02 * a11;
    const double det = a00 * c00 + a01 * c01 + a02 * c02;
    const double trace = a00 + a11 + a22;
    if (!(std::abs(det) > 1e-9 * trace * trace * trace)) return false;
    const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12,
                 c22 = a00 * a11 - a01 * a01;
    b = glm::dvec3(c00 * r.x + c01 * r.y + c02 * r.z, c01 * r.x + c11 * r.y + c12 * r.z,
                   c02 * r.x + c12 * r.y + c22 * r.z) /
        det;
    return true;
}

void validate(const Btf& btf, const ReconstructParams& p) {
    auto fraction = [](float f, const char* name) {
        if (!std::isfinite(f) || f < 0.0f || f >= 0.9f)
            throw Error(std::string("btf.reconstruct: parameter '") + name +
                        "' must lie in [0, 0.9)");
    };
    fraction(p.rejectLow, "rejectLow");
    fraction(p.rejectHigh, "rejectHigh");
    if (!std::isfinite(p.rejectDark) || p.rejectDark < 0.0f || p.rejectDark >= 1.0f)
        throw Error("btf.reconstruct: parameter 'rejectDark' must lie in [0, 1)");
    if (p.refineIterations < 0 || p.refineIterations > 20)
        throw Error("btf.reconstruct: parameter 'refineIterations' must lie in [0, 20]");
    if (!std::isfinite(p.heightScale))
        throw Error("btf.reconstruct: parameter 'heightScale' must be finite");
    if (btf.width() < 1 || btf.height() < 1 || btf.views().directions.empty())
        throw Error("btf.reconstruct: the BTF is empty");
}

}  // namespace

std::vector<float> integrateGradientsFrankotChellappa(const std::vector<float>& p,
                                                      const std::vector<float>& q, int w, int h) {
    const size_t n = size_t(w) * h;
    if (w < 1 || h < 1 || p.size() != n || q.size() != n)
        throw Error("Frankot–Chellappa: gradient fields do not match the size " +
                    std::to_string(w) + "×" + std::to_string(h));
    const int wc = w / 2 + 1;  // r2c output row length
    const size_t nc = size_t(wc) * h;
    RealBuffer real(fftwf_alloc_real(n));
    ComplexBuffer specP(fftwf_alloc_complex(nc)), specQ(fftwf_alloc_complex(nc));
    if (!real || !specP || !specQ) throw Error("Frankot–Chellappa: out of memory");
    std::unique_ptr<FftwPlan> forwardP, forwardQ, inverse;
    {
        std::lock_guard lock(fftwPlannerMutex());
        // Plans are made before the data is written: FFTW_ESTIMATE does not touch the arrays.
        forwardP = std::make_unique<FftwPlan>(
            fftwf_plan_dft_r2c_2d(h, w, real.get(), specP.get(), FFTW_ESTIMATE));
        forwardQ = std::make_unique<FftwPlan>(
            fftwf_plan_dft_r2c_2d(h, w, real.get(), specQ.get(), FFTW_ESTIMATE));
        inverse = std::make_unique<FftwPlan>(
            fftwf_plan_dft_c2r_2d(h, w, specP.get(), real.get(), FFTW_ESTIMATE));
    }
    std::copy(p.begin(), p.end(), real.get());
    forwardP->execute();
    std::copy(q.begin(), q.end(), real.get());
    forwardQ->execute();

    const double twoPi = 2.0 * std::numbers::pi;
    const float norm = 1.0f / float(n);  // FFTW's inverse is unnormalised
    for (int ky = 0; ky < h; ++ky) {
        const bool nyquistY = 2 * ky == h;
        const float wy = nyquistY ? 0.0f : float(twoPi * (2 * ky < h ? ky : ky - h) / h);
        for (int kx = 0; kx < wc; ++kx) {
            const bool nyquistX = 2 * kx == w;
            const float wx = nyquistX ? 0.0f : float(twoPi * kx / w);
            const float denom = wx * wx + wy * wy;
            fftwf_complex& z = specP[size_t(ky) * wc + kx];
            const fftwf_complex& qv = specQ[size_t(ky) * wc + kx];
            if (denom <= 0.0f) {
                z[0] = z[1] = 0.0f;
                continue;
            }
            // Z = −i (wx P + wy Q) / denom; −i (a + ib) = b − ia.
            const float re = wx * z[0] + wy * qv[0], im = wx * z[1] + wy * qv[1];
            z[0] = im / denom * norm;
            z[1] = -re / denom * norm;
        }
    }
    inverse->execute();
    std::vector<float> out(real.get(), real.get() + n);
    // Exactly mean zero (the DC term is zero; this removes float round-off).
    double mean = std::accumulate(out.begin(), out.end(), 0.0) / double(n);
    for (float& v : out) v = float(v - mean);
    return out;
}

Image integrateNormals(const Image& normals) {
    if (normals.empty() || normals.channelCount() < 3)
        throw Error("integrateNormals: the normal image needs 3 channels");
    const int w = normals.width(), h = normals.height();
    std::vector<float> p(normals.pixelCount()), q(normals.pixelCount());
    const float *nx = normals.channel(0), *ny = normals.channel(1), *nz = normals.channel(2);
    for (size_t i = 0; i < p.size(); ++i) {
        const float z = std::max(nz[i], kMinNormalZ);
        p[i] = -nx[i] / z;
        q[i] = -ny[i] / z;
    }
    Image out = Image::single(w, h, "height");
    std::vector<float> z = integrateGradientsFrankotChellappa(p, q, w, h);
    std::copy(z.begin(), z.end(), out.channel(0));
    return out;
}

MesostructureReconstruction reconstructMesostructure(const Btf& btf, const ReconstructParams& p,
                                                     const CancelToken* cancel,
                                                     const ProgressFn& progress) {
    validate(btf, p);
    const int w = btf.width(), h = btf.height();
    MesostructureReconstruction result;
    result.view = nearestDirection(btf.views(), glm::vec3(0.0f, 0.0f, 1.0f));
    const int view = result.view;

    // Lights above the horizon take part; the others cannot light a z-up surface.
    std::vector<int> lightIndex;
    std::vector<glm::dvec3> dirs;
    const auto& allLights = btf.lights().directions;
    for (size_t l = 0; l < allLights.size(); ++l)
        if (allLights[l].z > 1e-4f) {
            lightIndex.push_back(int(l));
            dirs.push_back(glm::normalize(glm::dvec3(allLights[l])));
        }
    const int n = int(lightIndex.size());
    const int dropLow = int(std::floor(p.rejectLow * n)),
              dropHigh = int(std::floor(p.rejectHigh * n));
    if (n - dropLow - dropHigh < kMinLights)
        throw Error("btf.reconstruct: " + std::to_string(n) + " lights above the horizon leave " +
                    std::to_string(std::max(0, n - dropLow - dropHigh)) +
                    " after the rejection fractions (rejectLow, rejectHigh); 3 are needed");

    const BtfData* data = dynamic_cast<const BtfData*>(&btf);
    const size_t nLightsAll = allLights.size();

    result.normals = Image(w, h, {"normal.x", "normal.y", "normal.z"});
    result.albedo = Image(w, h, {"R", "G", "B"});
    parallelForRows(
        h,
        [&](int y0, int y1) {
            std::vector<float> rgb(size_t(n) * 3), lum(n);
            std::vector<int> order(n);
            std::vector<uint8_t> keep(n), next(n);
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < w; ++x) {
                    // The texel's values under every light at the frontal view.
                    if (data) {
                        const half* a = data->abrdf(x, y) + size_t(view) * nLightsAll * 3;
                        for (int k = 0; k < n; ++k) {
                            const half* v = a + size_t(lightIndex[k]) * 3;
                            rgb[3 * k] = v[0], rgb[3 * k + 1] = v[1], rgb[3 * k + 2] = v[2];
                        }
                    } else {
                        for (int k = 0; k < n; ++k) {
                            glm::vec3 v = btf.value(x, y, lightIndex[k], view);
                            rgb[3 * k] = v.x, rgb[3 * k + 1] = v.y, rgb[3 * k + 2] = v.z;
                        }
                    }
                    for (int k = 0; k < n; ++k) {
                        lum[k] = luminance(rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]);
                        if (!std::isfinite(lum[k])) lum[k] = 0.0f;
                    }
                    // 1. Trimmed start: drop the lowest and highest ranks (ties by light index, so
                    // the selection is deterministic).
                    std::iota(order.begin(), order.end(), 0);
                    std::sort(order.begin(), order.end(), [&](int a, int b) {
                        return lum[a] < lum[b] || (lum[a] == lum[b] && a < b);
                    });
                    std::fill(keep.begin(), keep.end(), uint8_t(0));
                    for (int r = dropLow; r < n - dropHigh; ++r) keep[order[r]] = 1;
                    // Values near zero are shadowed whatever their rank: they only bound b·L ≤ 0
                    // and would pull the fit towards them. Dropped unless fewer than 3 remain.
                    {
                        const float bright = lum[order[n - dropHigh - 1]];
                        const float dark = p.rejectDark * bright;
                        int dim = 0;
                        for (int r = dropLow; r < n - dropHigh && lum[order[r]] < dark; ++r) ++dim;
                        if (n - dropHigh - dropLow - dim >= kMinLights)
                            for (int r = dropLow; r < dropLow + dim; ++r) keep[order[r]] = 0;
                    }
                    glm::dvec3 b(0.0);
                    bool ok = solveLambert(dirs, lum.data(), keep.data(), n, b);
                    // 2. Re-select from the current estimate: not in attached shadow, and the
                    // value within a factor [0.5, 1.5] of the Lambertian prediction.
                    for (int it = 0; ok && it < p.refineIterations; ++it) {
                        const double len = glm::length(b);
                        if (!(len > 0.0)) break;
                        const glm::dvec3 nrm = b / len;
                        int count = 0;
                        for (int k = 0; k < n; ++k) {
                            const double cosine = glm::dot(nrm, dirs[k]);
                            const double predicted = len * cosine;
                            next[k] = cosine >= 0.05 && lum[k] >= 0.5 * predicted &&
                                      lum[k] <= 1.5 * predicted;
                            count += next[k];
                        }
                        if (count < kMinLights || next == keep) break;
                        glm::dvec3 nb;
                        if (!solveLambert(dirs, lum.data(), next.data(), n, nb)) break;
                        keep.swap(next);
                        b = nb;
                    }
                    glm::dvec3 nrm(0.0, 0.0, 1.0);
                    const double len = ok ? glm::length(b) : 0.0;
                    if (len > 1e-12 && b.z > 0.0) nrm = b / len;
                    result.normals.at(x, y, 0) = float(nrm.x);
                    result.normals.at(x, y, 1) = float(nrm.y);
                    result.normals.at(x, y, 2) = float(nrm.z);
                    // Albedo per channel with the normal fixed: ρ = π Σ I (n·L) / Σ (n·L)².
                    double num[3] = {0, 0, 0}, den = 0;
                    for (int k = 0; k < n; ++k) {
                        if (!keep[k]) continue;
                        const double c = std::max(0.0, glm::dot(nrm, dirs[k]));
                        for (int ch = 0; ch < 3; ++ch) num[ch] += rgb[3 * k + ch] * c;
                        den += c * c;
                    }
                    for (int ch = 0; ch < 3; ++ch)
                        result.albedo.at(x, y, ch) = den > 0 ? float(kPi * num[ch] / den) : 0.0f;
                }
        },
        cancel, 4);
    if (progress) progress(0.8f);
    if (cancel) cancel->checkCancelled();

    result.height = integrateNormals(result.normals);
    float* z = result.height.channel(0);
    const size_t count = result.height.pixelCount();
    if (p.normalisation == HeightNormalisation::UnitRange) {
        auto [lo, hi] = std::minmax_element(z, z + count);
        const float a = *lo, range = *hi - *lo;
        for (size_t i = 0; i < count; ++i) z[i] = range > 0 ? (z[i] - a) / range : 0.0f;
    } else {
        for (size_t i = 0; i < count; ++i) z[i] *= p.heightScale;
    }
    if (progress) progress(1.0f);
    return result;
}

}  // namespace mg

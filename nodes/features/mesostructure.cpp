#include "nodes/features/mesostructure.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <mutex>
#include <numbers>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kPolarPairs = 15;    // (l, |m|) with 0 <= |m| <= l <= 4
constexpr int kTableSize = 1024;   // polar table entries over s = sin(horizon) in [0, 1]

int pairIndex(int l, int m) { return l * (l + 1) / 2 + m; }

double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }

double shNorm(int l, int m) {  // K_l^m, with the √2 of m ≠ 0 folded in
    double k = std::sqrt((2 * l + 1) / (4 * kPi) * factorial(l - m) / factorial(l + m));
    return m == 0 ? k : std::sqrt(2.0) * k;
}

// Associated Legendre P_l^m(x) without the Condon–Shortley phase, for all l, m <= 4.
void legendre(double x, double P[5][5]) {
    double s = std::sqrt(std::max(0.0, 1 - x * x));
    double pmm = 1.0;
    for (int m = 0; m <= 4; ++m) {
        if (m > 0) pmm *= (2 * m - 1) * s;
        P[m][m] = pmm;
        if (m < 4) P[m + 1][m] = x * (2 * m + 1) * pmm;
        for (int l = m + 2; l <= 4; ++l)
            P[l][m] = ((2 * l - 1) * x * P[l - 1][m] - (l + m - 1) * P[l - 2][m]) / (l - m);
    }
}

// table[i][p]: K'_l^m ∫_{s_i}^1 P_l^m(x) dx at s_i = i / (kTableSize - 1), i.e. the polar part
// of the SH projection of a visibility that is 1 from the zenith down to the horizon whose
// elevation has sine s_i. Integrated in θ (a smooth trigonometric polynomial) by Simpson.
struct PolarTable {
    std::vector<std::array<float, 16>> values;
    PolarTable() : values(kTableSize) {
        for (int i = 0; i < kTableSize; ++i) {
            double s = double(i) / (kTableSize - 1);
            double thetaB = std::acos(std::clamp(s, 0.0, 1.0));
            const int n = 64;
            double sum[kPolarPairs] = {};
            for (int k = 0; k <= n; ++k) {
                double t = thetaB * k / n, w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
                double P[5][5];
                legendre(std::cos(t), P);
                for (int l = 0; l <= 4; ++l)
                    for (int m = 0; m <= l; ++m) sum[pairIndex(l, m)] += w * P[l][m] * std::sin(t);
            }
            values[i].fill(0.0f);
            for (int l = 0; l <= 4; ++l)
                for (int m = 0; m <= l; ++m)
                    values[i][pairIndex(l, m)] = float(shNorm(l, m) * sum[pairIndex(l, m)] * thetaB / (3.0 * n));
        }
    }
};

const PolarTable& polarTable() {
    static const PolarTable table;
    return table;
}

// Horizon slopes for a direction that advances one column per step (dx = ±1) and `dy` rows,
// |dy| <= 1, on a w × h torus of heights `hf`; writes slope[y * w + x].
void sweepColumns(const std::vector<float>& hf, int w, int h, int dx, double dy,
                  float* slope, const CancelToken* cancel) {
    const double stepLength = std::sqrt(1.0 + dy * dy);
    const int length = 2 * w;  // one period ahead of every texel of the first period
    std::vector<float> lines(size_t(h) * w);  // [line y0][step i], i < w
    // Lines differ only by their integer start row, so the column, the row offset and the
    // interpolation weight of step i are shared by all of them.
    std::vector<int> column(length), rowOffset(length);
    std::vector<float> rowFrac(length);
    for (int i = 0; i < length; ++i) {
        double o = i * dy, fo = std::floor(o);
        column[i] = wrapIndex(i * dx, w);
        rowOffset[i] = wrapIndex(int(fo), h);
        rowFrac[i] = float(o - fo);
    }
    parallelFor(0, h, 16, [&](int64_t a, int64_t b) {
        std::vector<float> heights(length);
        std::vector<int> stack(length);
        for (int64_t y0 = a; y0 < b; ++y0) {
            for (int i = 0; i < length; ++i) {
                int r0 = int(y0) + rowOffset[i];
                if (r0 >= h) r0 -= h;
                int r1 = r0 + 1 == h ? 0 : r0 + 1;
                float h0 = hf[size_t(r0) * w + column[i]], h1 = hf[size_t(r1) * w + column[i]];
                heights[i] = h0 + rowFrac[i] * (h1 - h0);
            }
            int top = 0;  // stack[0..top) holds the upper hull of the points ahead
            float* out = lines.data() + size_t(y0) * w;
            for (int i = length - 1; i >= 0; --i) {
                const float hi = heights[i];
                // Pop hull points that lie under the line from i to the next one: they are no
                // horizon for i nor for any point behind it.
                while (top >= 2) {
                    int p = stack[top - 1], q = stack[top - 2];
                    if ((heights[p] - hi) * float(q - i) <= (heights[q] - hi) * float(p - i)) --top;
                    else break;
                }
                if (i < w) {
                    float s = 0.0f;
                    if (top >= 1) {
                        int p = stack[top - 1];
                        s = (heights[p] - hi) / (float(p - i) * float(stepLength));
                    }
                    out[i] = std::max(s, 0.0f);
                }
                stack[top++] = i;
            }
        }
    }, cancel);
    // Texel (x, Y): the line samples at column x lie at rows y0 + floor(o) + f, o = i·dy with
    // i = the step that reaches column x; interpolate between the two lines around Y.
    // Row-major over the output so both buffers are read almost sequentially.
    std::vector<int> stepOf(w), offset(w);
    std::vector<float> frac(w);
    for (int x = 0; x < w; ++x) {
        int i = dx > 0 ? x : wrapIndex(-x, w);
        double o = i * dy, fo = std::floor(o);
        stepOf[x] = i, offset[x] = int(fo), frac[x] = float(o - fo);
    }
    parallelForRows(h, [&](int y0, int y1) {
        for (int Y = y0; Y < y1; ++Y) {
            float* row = slope + size_t(Y) * w;
            for (int x = 0; x < w; ++x) {
                int la = wrapIndex(Y - offset[x], h), lb = la == 0 ? h - 1 : la - 1;
                float f = frac[x];
                row[x] = (1 - f) * lines[size_t(la) * w + stepOf[x]] + f * lines[size_t(lb) * w + stepOf[x]];
            }
        }
    }, cancel, 16);
}

// Blocked transpose of a w × h grid (result is h × w).
void transposeInto(const float* src, int w, int h, float* dst) {
    constexpr int B = 32;
    for (int by = 0; by < h; by += B)
        for (int bx = 0; bx < w; bx += B)
            for (int y = by; y < std::min(by + B, h); ++y)
                for (int x = bx; x < std::min(bx + B, w); ++x) dst[size_t(x) * h + y] = src[size_t(y) * w + x];
}

std::vector<float> scaledHeights(const Image& height, float scale) {
    std::vector<float> hf(height.pixelCount());
    const float* src = height.channel(0);
    for (size_t i = 0; i < hf.size(); ++i) {
        hf[i] = src[i] * scale;
        if (!std::isfinite(hf[i])) throw Error("features.mesostructure: the height input holds NaN or infinity");
    }
    return hf;
}

void validate(const Image& height, const MesostructureParams& p) {
    if (height.empty() || height.channelCount() < 1)
        throw Error("features.mesostructure: the height input is empty");
    if (p.azimuths < 4 || p.azimuths > 1024)
        throw Error("features.mesostructure: parameter 'azimuths' must lie in [4, 1024]");
    if (!std::isfinite(p.scale) || p.scale < 0)
        throw Error("features.mesostructure: parameter 'scale' must be finite and >= 0");
}

}  // namespace

std::array<float, kShCoefficients> evalRealSh(float x, float y, float z) {
    std::array<float, kShCoefficients> out{};
    double P[5][5];
    legendre(std::clamp(double(z), -1.0, 1.0), P);
    double phi = std::atan2(double(y), double(x));
    for (int l = 0; l <= 4; ++l) {
        out[l * (l + 1)] = float(shNorm(l, 0) * P[l][0]);
        for (int m = 1; m <= l; ++m) {
            double k = shNorm(l, m) * P[l][m];
            out[l * (l + 1) + m] = float(k * std::cos(m * phi));
            out[l * (l + 1) - m] = float(k * std::sin(m * phi));
        }
    }
    return out;
}

std::vector<std::string> mesostructureChannelNames() {
    std::vector<std::string> names{"height", "normal.x", "normal.y", "normal.z"};
    for (int j = 0; j < kShCoefficients; ++j)
        names.push_back(std::string("occ.sh") + char('0' + j / 10) + char('0' + j % 10));
    return names;
}

std::vector<float> computeHorizonSlopes(const Image& height, const MesostructureParams& p,
                                        const CancelToken* cancel) {
    validate(height, p);
    const int w = height.width(), h = height.height();
    const std::vector<float> hf = scaledHeights(height, p.scale);
    std::vector<float> hfT;  // transposed copy for directions that advance one row per step
    std::vector<float> slopes(size_t(p.azimuths) * w * h), tmp;
    for (int k = 0; k < p.azimuths; ++k) {
        double phi = 2 * kPi * k / p.azimuths;
        double c = std::cos(phi), s = std::sin(phi);
        float* out = slopes.data() + size_t(k) * w * h;
        if (std::abs(c) >= std::abs(s)) {
            sweepColumns(hf, w, h, c > 0 ? 1 : -1, s / std::abs(c), out, cancel);
        } else {
            if (hfT.empty()) {
                hfT.resize(hf.size());
                transposeInto(hf.data(), w, h, hfT.data());
            }
            tmp.resize(size_t(w) * h);
            sweepColumns(hfT, h, w, s > 0 ? 1 : -1, c / std::abs(s), tmp.data(), cancel);
            transposeInto(tmp.data(), h, w, out);
        }
    }
    return slopes;
}

Image computeMesostructureFeatures(const Image& height, const MesostructureParams& p,
                                   const CancelToken* cancel, const ProgressFn& progress) {
    validate(height, p);
    const int w = height.width(), h = height.height();
    const int n = p.azimuths;
    Image out(w, h, mesostructureChannelNames());
    std::copy_n(height.channel(0), height.pixelCount(), out.channel(0));
    const std::vector<float> hf = scaledHeights(height, p.scale);
    parallelForRows(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                auto at = [&](int xx, int yy) { return hf[size_t(wrapIndex(yy, h)) * w + wrapIndex(xx, w)]; };
                glm::vec3 nrm = glm::normalize(glm::vec3(-0.5f * (at(x + 1, y) - at(x - 1, y)),
                                                         -0.5f * (at(x, y + 1) - at(x, y - 1)), 1.0f));
                out.at(x, y, 1) = nrm.x, out.at(x, y, 2) = nrm.y, out.at(x, y, 3) = nrm.z;
            }
    }, cancel);
    if (progress) progress(0.05f);

    const std::vector<float> slopes = computeHorizonSlopes(height, p, cancel);
    if (progress) progress(0.6f);

    // Azimuth integrals of sector k (width Δ = 2π/N around φ_k) for m = -4..4 (index m + 4).
    std::vector<std::array<float, 9>> azimuthWeights(n);
    const double delta = 2 * kPi / n;
    for (int k = 0; k < n; ++k) {
        double phi = delta * k;
        azimuthWeights[k][4] = float(delta);
        for (int m = 1; m <= 4; ++m) {
            double f = 2 * std::sin(m * delta / 2) / m;
            azimuthWeights[k][4 + m] = float(f * std::cos(m * phi));
            azimuthWeights[k][4 - m] = float(f * std::sin(m * phi));
        }
    }
    // Per sector, the azimuth weight of each polar pair q = (l, |m|): cos part (m >= 0) and
    // sin part (m > 0), so the inner loop is two 16-lane multiply-adds.
    std::vector<std::array<float, 16>> weightCos(n), weightSin(n);
    int pairL[16] = {}, pairM[16] = {};
    for (int l = 0; l <= 4; ++l)
        for (int m = 0; m <= l; ++m) pairL[pairIndex(l, m)] = l, pairM[pairIndex(l, m)] = m;
    for (int k = 0; k < n; ++k) {
        weightCos[k].fill(0.0f);
        weightSin[k].fill(0.0f);
        for (int q = 0; q < kPolarPairs; ++q) {
            weightCos[k][q] = azimuthWeights[k][4 + pairM[q]];
            if (pairM[q] > 0) weightSin[k][q] = azimuthWeights[k][4 - pairM[q]];
        }
    }
    const auto& table = polarTable().values;
    // Per row: sectors outer, texels inner, so each sector's slopes stream sequentially and
    // the row's accumulators stay in cache.
    parallelForRows(h, [&](int y0, int y1) {
        std::vector<float> acc(size_t(w) * 32);
        for (int y = y0; y < y1; ++y) {
            std::fill(acc.begin(), acc.end(), 0.0f);
            for (int k = 0; k < n; ++k) {
                const float* srow = slopes.data() + size_t(k) * w * h + size_t(y) * w;
                const float* wc = weightCos[k].data();
                const float* ws = weightSin[k].data();
                for (int x = 0; x < w; ++x) {
                    float slope = srow[x];
                    float s = slope / std::sqrt(1.0f + slope * slope);  // sin(horizon elevation)
                    float u = s * (kTableSize - 1);
                    int i = std::min(int(u), kTableSize - 2);
                    float f = u - float(i);
                    const float* t0 = table[i].data();
                    const float* t1 = table[i + 1].data();
                    float* c = acc.data() + size_t(x) * 32;
                    for (int q = 0; q < 16; ++q) {
                        float T = t0[q] + f * (t1[q] - t0[q]);
                        c[q] += wc[q] * T;
                        c[16 + q] += ws[q] * T;
                    }
                }
            }
            for (int q = 0; q < kPolarPairs; ++q) {
                int l = pairL[q], m = pairM[q];
                float* dstCos = out.row(4 + l * (l + 1) + m, y);
                for (int x = 0; x < w; ++x) dstCos[x] = acc[size_t(x) * 32 + q];
                if (m > 0) {
                    float* dstSin = out.row(4 + l * (l + 1) - m, y);
                    for (int x = 0; x < w; ++x) dstSin[x] = acc[size_t(x) * 32 + 16 + q];
                }
            }
        }
    }, cancel, 4);
    if (progress) progress(1.0f);
    return out;
}

}  // namespace mg

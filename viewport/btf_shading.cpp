#include "viewport/btf_shading.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <map>
#include <numbers>
#include <sstream>

#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/btf/btf_data.h"
#include "nodes/synthesis/synthesized_btf.h"

namespace mg {

namespace {

constexpr double kPi = std::numbers::pi;

double cross2(glm::dvec2 a, glm::dvec2 b) {
    return a.x * b.y - a.y * b.x;
}

// Distance from p to the segment [a, b].
double segmentDistance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
    const glm::dvec2 d = b - a;
    const double len2 = glm::dot(d, d);
    const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
    return glm::length(p - (a + t * d));
}

}  // namespace

glm::vec2 projectToDiskFloat(const glm::vec3& dir) {
    const float rxy = std::sqrt(dir.x * dir.x + dir.y * dir.y);
    const float theta = std::atan2(rxy, dir.z);
    const float r = std::min(theta, 1.5707963267948966f) / 1.5707963267948966f;
    if (rxy <= 0.0f) return {0.0f, 0.0f};
    return {r * dir.x / rxy, r * dir.y / rxy};
}

DirectionLookup::DirectionLookup(const AngularSampling& sampling, int size)
    : size_(size), directionCount_(int(sampling.directions.size())) {
    if (size < 2 || size > 4096) throw Error("direction lookup: size must be in [2, 4096]");
    if (sampling.directions.empty()) throw Error("direction lookup: the sampling is empty");
    const HemisphereTriangulation triangulation(sampling);
    const std::vector<glm::dvec2>& points = triangulation.points();
    const auto& triangles = triangulation.triangles();

    auto pushElement = [&](std::array<int, 3> index, glm::dvec3 row1, glm::dvec3 row2) {
        const float e[12] = {float(index[0]), float(index[1]), float(index[2]), 0.0f,
                             float(row1.x),   float(row1.y),   float(row1.z),   0.0f,
                             float(row2.x),   float(row2.y),   float(row2.z),   0.0f};
        elements_.insert(elements_.end(), e, e + 12);
    };
    // Triangles: (w1, w2) = M (p − pa) with M the inverse of [pb − pa, pc − pa].
    for (const auto& t : triangles) {
        const glm::dvec2 pa = points[t[0]], e1 = points[t[1]] - pa, e2 = points[t[2]] - pa;
        const double det = cross2(e1, e2);
        const glm::dvec2 r1(e2.y / det, -e2.x / det), r2(-e1.y / det, e1.x / det);
        pushElement(t, {r1.x, r1.y, -glm::dot(r1, pa)}, {r2.x, r2.y, -glm::dot(r2, pa)});
    }
    // Hull edges (edges of one triangle only): w1 = the parameter of p's projection on [a, b].
    std::vector<std::array<int, 2>> hull;
    if (!triangles.empty()) {
        std::map<std::pair<int, int>, int> edgeUse;
        for (const auto& t : triangles)
            for (int k = 0; k < 3; ++k) {
                const int a = t[k], b = t[(k + 1) % 3];
                edgeUse[{std::min(a, b), std::max(a, b)}]++;
            }
        for (const auto& [edge, uses] : edgeUse)
            if (uses == 1) hull.push_back({edge.first, edge.second});
    } else if (points.size() == 2) {
        hull.push_back({0, 1});
    }
    const int firstEdge = int(triangles.size());
    for (const auto& e : hull) {
        const glm::dvec2 pa = points[e[0]], d = points[e[1]] - pa;
        const double len2 = std::max(glm::dot(d, d), 1e-30);
        pushElement({e[0], e[1], e[0]}, {d.x / len2, d.y / len2, -glm::dot(pa, d) / len2},
                    {0.0, 0.0, 0.0});
    }
    if (elements_.empty()) pushElement({0, 0, 0}, {0, 0, 0}, {0, 0, 0});  // one direction

    // Each cell: the triangle holding its centre (clamped onto the disk), else the nearest
    // hull edge.
    cells_.assign(size_t(size) * size, 0);
    parallelForRows(size, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < size; ++x) {
                glm::dvec2 c(-1.0 + (x + 0.5) * 2.0 / size, -1.0 + (y + 0.5) * 2.0 / size);
                if (glm::length(c) > 1.0) c /= glm::length(c);
                int best = -1;
                double bestMin = -1e-9;
                for (size_t t = 0; t < triangles.size(); ++t) {
                    const glm::dvec2 pa = points[triangles[t][0]];
                    const glm::dvec2 e1 = points[triangles[t][1]] - pa;
                    const glm::dvec2 e2 = points[triangles[t][2]] - pa;
                    const double det = cross2(e1, e2);
                    const double w1 = cross2(c - pa, e2) / det, w2 = cross2(e1, c - pa) / det;
                    const double m = std::min({1.0 - w1 - w2, w1, w2});
                    if (m > bestMin) {
                        bestMin = m;
                        best = int(t);
                    }
                }
                if (best < 0 && !hull.empty()) {
                    double nearest = 1e30;
                    for (size_t e = 0; e < hull.size(); ++e) {
                        const double d = segmentDistance(c, points[hull[e][0]], points[hull[e][1]]);
                        if (d < nearest) {
                            nearest = d;
                            best = firstEdge + int(e);
                        }
                    }
                }
                cells_[size_t(y) * size + x] = std::max(best, 0);
            }
    });

    // Solid angles by the midpoint rule over (θ, φ), normalised to exactly 2π.
    constexpr int kTheta = 90, kPhi = 360;
    std::vector<double> omega(size_t(directionCount_), 0.0);
    double total = 0.0;
    for (int i = 0; i < kTheta; ++i) {
        const double theta = (i + 0.5) * (kPi / 2) / kTheta;
        const double dOmega = std::sin(theta) * (kPi / 2 / kTheta) * (2 * kPi / kPhi);
        for (int j = 0; j < kPhi; ++j) {
            const double phi = (j + 0.5) * 2 * kPi / kPhi;
            const glm::vec3 d(float(std::sin(theta) * std::cos(phi)),
                              float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)));
            const DirectionWeights w = weights(d);
            for (int k = 0; k < 3; ++k) omega[size_t(w.index[k])] += w.weight[k] * dOmega;
            total += dOmega;
        }
    }
    solidAngles_.resize(omega.size());
    for (size_t k = 0; k < omega.size(); ++k) solidAngles_[k] = float(omega[k] * 2 * kPi / total);
}

DirectionWeights DirectionLookup::weights(const glm::vec3& dir) const {
    const glm::vec2 p = projectToDiskFloat(dir);
    const int cx = std::clamp(int((p.x * 0.5f + 0.5f) * float(size_)), 0, size_ - 1);
    const int cy = std::clamp(int((p.y * 0.5f + 0.5f) * float(size_)), 0, size_ - 1);
    const float* e = elements_.data() + size_t(cells_[size_t(cy) * size_ + cx]) * 12;
    const float w1 = e[4] * p.x + e[5] * p.y + e[6];
    const float w2 = e[8] * p.x + e[9] * p.y + e[10];
    float w[3] = {std::max(1.0f - w1 - w2, 0.0f), std::max(w1, 0.0f), std::max(w2, 0.0f)};
    const float sum = w[0] + w[1] + w[2];
    DirectionWeights out;
    for (int k = 0; k < 3; ++k) {
        out.index[k] = int(e[k]);
        out.weight[k] = sum > 0.0f ? w[k] / sum : (k == 0 ? 1.0f : 0.0f);
    }
    return out;
}

size_t BtfShadingModel::gpuBytes() const {
    size_t bytes = raw.size() / 3 * 8 + basis.size() * 4 + weights.size() * 4 +
                   sourceTexel.size() * 4 + average.size() / 3 * 16;
    for (const DirectionLookup* l : {&lights, &views})
        bytes += l->cells().size() * 4 + l->elements().size() * 4;
    return bytes;
}

std::string BtfShadingModel::describe() const {
    std::ostringstream s;
    s << (storage == Storage::Raw ? "raw" : "pca") << " " << sourceWidth << "x" << sourceHeight;
    if (!sourceTexel.empty()) s << " viewed as " << width << "x" << height;
    s << ", " << lightCount << " lights x " << viewCount << " views";
    if (storage == Storage::Pca)
        s << ", " << components << " components (rmse " << pcaRelativeRmse << ")";
    s << ", " << (gpuBytes() + (1 << 19)) / (1 << 20) << " MiB of textures";
    return s.str();
}

namespace {

// One texel's ABRDF as floats, in the BtfData order ((v · L + l) · 3 + c), without ambient.
void readAbrdf(const Btf& btf, const BtfData* data, int x, int y, float* out) {
    const int nl = int(btf.lights().directions.size()), nv = int(btf.views().directions.size());
    if (data) {
        const half* h = data->abrdf(x, y);
        for (size_t i = 0, n = size_t(nl) * nv * 3; i < n; ++i) out[i] = float(h[i]);
        return;
    }
    for (int v = 0; v < nv; ++v)
        for (int l = 0; l < nl; ++l) {
            const glm::vec3 c = btf.value(x, y, l, v);
            float* o = out + (size_t(v) * nl + l) * 3;
            o[0] = c.r;
            o[1] = c.g;
            o[2] = c.b;
        }
}

// Data (v · L + l) · 3 + c → model columns (v · (L + 1) + l) · 3 + c with the ambient column
// l = L filled with Σ_l Ω_l value.
void expandWithAmbient(const float* in, int nl, int nv, const std::vector<float>& omega,
                       float* out) {
    for (int v = 0; v < nv; ++v) {
        double ambient[3] = {0, 0, 0};
        for (int l = 0; l < nl; ++l)
            for (int c = 0; c < 3; ++c) {
                const float value = in[(size_t(v) * nl + l) * 3 + c];
                out[(size_t(v) * (nl + 1) + l) * 3 + c] = value;
                ambient[c] += double(omega[size_t(l)]) * value;
            }
        for (int c = 0; c < 3; ++c) out[(size_t(v) * (nl + 1) + nl) * 3 + c] = float(ambient[c]);
    }
}

void buildRaw(const Btf& btf, BtfShadingModel& m, const CancelToken* cancel) {
    const BtfData* data = dynamic_cast<const BtfData*>(&btf);
    const size_t d0 = size_t(m.lightCount) * m.viewCount * 3, d = size_t(m.pairCount()) * 3;
    const int w = m.sourceWidth;
    m.raw.resize(size_t(m.sourceWidth) * m.sourceHeight * d);
    parallelForRows(
        m.sourceHeight,
        [&](int y0, int y1) {
            std::vector<float> abrdf(d0), expanded(d);
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < w; ++x) {
                    readAbrdf(btf, data, x, y, abrdf.data());
                    expandWithAmbient(abrdf.data(), m.lightCount, m.viewCount,
                                      m.lights.solidAngles(), expanded.data());
                    half* out = m.raw.data() + (size_t(y) * w + x) * d;
                    for (size_t i = 0; i < d; ++i) out[i] = half(expanded[i]);
                }
        },
        cancel, 4);
}

// PCA of the ABRDFs: the mean and basis from `pcaSampleTexels` evenly strided texels (Gram
// matrix of the centred samples, eigen-decomposed in double), weights of every texel by
// projection. Partial Gram matrices over fixed column chunks keep it deterministic.
void buildPca(const Btf& btf, BtfShadingModel& m, const BtfModelOptions& options,
              const CancelToken* cancel) {
    const BtfData* data = dynamic_cast<const BtfData*>(&btf);
    const int d0 = m.lightCount * m.viewCount * 3;
    const int64_t n = int64_t(m.sourceWidth) * m.sourceHeight;
    const int samples = int(std::min<int64_t>(n, std::max(options.pcaSampleTexels, 1)));
    const int sw = m.sourceWidth;

    Eigen::MatrixXf a(d0, samples);  // one sampled ABRDF per column
    parallelFor(
        0, samples, 16,
        [&](int64_t s0, int64_t s1) {
            for (int64_t s = s0; s < s1; ++s) {
                const int64_t t = s * n / samples;
                readAbrdf(btf, data, int(t % sw), int(t / sw), a.col(Eigen::Index(s)).data());
            }
        },
        cancel);
    const Eigen::VectorXf mean = a.rowwise().mean();
    a.colwise() -= mean;

    constexpr int kChunk = 1024;
    const int chunks = (d0 + kChunk - 1) / kChunk;
    std::vector<Eigen::MatrixXd> partial(static_cast<size_t>(chunks));
    parallelFor(
        0, chunks, 1,
        [&](int64_t c0, int64_t c1) {
            for (int64_t c = c0; c < c1; ++c) {
                const int r0 = int(c) * kChunk, rows = std::min(kChunk, d0 - r0);
                const Eigen::MatrixXf block = a.middleRows(r0, rows);
                partial[size_t(c)] = (block.transpose() * block).cast<double>();
            }
        },
        cancel);
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(samples, samples);
    for (const auto& p : partial) gram += p;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gram);
    if (solver.info() != Eigen::Success) throw Error("BTF shading model: PCA did not converge");

    const int eigen = std::min(options.components - 1, samples);
    Eigen::MatrixXf basis = Eigen::MatrixXf::Zero(d0, options.components - 1);
    const double largest = std::max(solver.eigenvalues()(samples - 1), 1e-30);
    for (int k = 0; k < eigen; ++k) {
        const int index = samples - 1 - k;  // eigenvalues ascend
        if (solver.eigenvalues()(index) <= largest * 1e-10) break;
        const Eigen::VectorXf u = solver.eigenvectors().col(index).cast<float>();
        Eigen::VectorXf b = a * u;
        const float norm = b.norm();
        if (norm > 0.0f) basis.col(k) = b / norm;
    }

    // Weights of every texel: w_k = b_kᵀ (x − mean).
    const int c = options.components;
    m.components = c;
    m.weights.assign(size_t(n) * c, 0.0f);
    constexpr int kTexelBlock = 64;
    parallelFor(
        0, (n + kTexelBlock - 1) / kTexelBlock, 1,
        [&](int64_t b0, int64_t b1) {
            Eigen::MatrixXf x(d0, kTexelBlock);
            for (int64_t b = b0; b < b1; ++b) {
                const int64_t t0 = b * kTexelBlock, count = std::min<int64_t>(kTexelBlock, n - t0);
                for (int64_t i = 0; i < count; ++i) {
                    const int64_t t = t0 + i;
                    readAbrdf(btf, data, int(t % sw), int(t / sw), x.col(Eigen::Index(i)).data());
                }
                auto block = x.leftCols(Eigen::Index(count));
                block.colwise() -= mean;
                const Eigen::MatrixXf w = basis.transpose() * block;
                for (int64_t i = 0; i < count; ++i) {
                    float* out = m.weights.data() + size_t(t0 + i) * c;
                    out[0] = 1.0f;
                    for (int k = 1; k < c; ++k) out[k] = w(k - 1, Eigen::Index(i));
                }
            }
        },
        cancel);

    // Relative error on the sample texels (a holds them centred).
    const Eigen::MatrixXf coefficients = basis.transpose() * a;
    const Eigen::MatrixXf residual = a - basis * coefficients;
    const double dataNorm2 = (a.colwise() + mean).squaredNorm();
    m.pcaRelativeRmse = dataNorm2 > 0.0 ? std::sqrt(residual.squaredNorm() / dataNorm2) : 0.0;

    // Basis with ambient columns, component-fastest: ((pair · 3 + rgb) · C + k).
    const size_t d = size_t(m.pairCount()) * 3;
    m.basis.assign(d * c, 0.0f);
    std::vector<float> expanded(d);
    for (int k = 0; k < c; ++k) {
        const float* column = k == 0 ? mean.data() : basis.col(k - 1).data();
        expandWithAmbient(column, m.lightCount, m.viewCount, m.lights.solidAngles(),
                          expanded.data());
        for (size_t i = 0; i < d; ++i) m.basis[i * c + k] = expanded[i];
    }
}

// The mean ABRDF over the target texels (each source texel counted as often as the view
// shows it).
void computeAverage(BtfShadingModel& m) {
    const size_t sourceTexels = size_t(m.sourceWidth) * m.sourceHeight;
    std::vector<double> count(sourceTexels, m.sourceTexel.empty() ? 1.0 : 0.0);
    for (int32_t t : m.sourceTexel) count[size_t(t)] += 1.0;
    const double total = double(m.width) * m.height;
    const size_t d = size_t(m.pairCount()) * 3;
    std::vector<double> sum(d, 0.0);
    if (m.storage == BtfShadingModel::Storage::Raw) {
        for (size_t t = 0; t < sourceTexels; ++t) {
            if (count[t] == 0.0) continue;
            const half* v = m.raw.data() + t * d;
            for (size_t i = 0; i < d; ++i) sum[i] += count[t] * float(v[i]);
        }
    } else {
        std::vector<double> meanWeights(size_t(m.components), 0.0);
        for (size_t t = 0; t < sourceTexels; ++t)
            for (int k = 0; k < m.components; ++k)
                meanWeights[size_t(k)] += count[t] * m.weights[t * m.components + k];
        for (size_t i = 0; i < d; ++i)
            for (int k = 0; k < m.components; ++k)
                sum[i] += meanWeights[size_t(k)] * m.basis[i * m.components + k];
    }
    m.average.resize(d);
    for (size_t i = 0; i < d; ++i) m.average[i] = float(sum[i] / total);
}

}  // namespace

std::shared_ptr<const BtfShadingModel> buildBtfShadingModel(const Btf& btf,
                                                            const BtfModelOptions& options,
                                                            const CancelToken* cancel) {
    if (options.components < 4 || options.components % 4 != 0 || options.components > 64)
        throw Error("BTF shading model: components must be a multiple of 4 in [4, 64]");
    if (btf.width() <= 0 || btf.height() <= 0 || btf.lights().directions.empty() ||
        btf.views().directions.empty())
        throw Error("BTF shading model: the BTF is empty");

    // A synthesized view: the model of its source, seen through the coordinate map.
    if (const auto* view = dynamic_cast<const SynthesizedBtf*>(&btf)) {
        auto source = buildBtfShadingModel(view->source(), options, cancel);
        auto m = std::make_shared<BtfShadingModel>(*source);
        const CoordMap& coords = view->coords();
        m->width = coords.width();
        m->height = coords.height();
        m->sourceTexel.resize(size_t(m->width) * m->height);
        const int sw = view->source().width(), sh = view->source().height();
        for (size_t i = 0; i < m->sourceTexel.size(); ++i) {
            const int x = wrapIndex(int(std::lround(coords.uPlane()[i])), sw);
            const int y = wrapIndex(int(std::lround(coords.vPlane()[i])), sh);
            const int32_t inner = y * sw + x;
            m->sourceTexel[i] = source->sourceTexel.empty() ? inner : source->sourceTexel[inner];
        }
        computeAverage(*m);
        return m;
    }

    auto m = std::make_shared<BtfShadingModel>();
    m->width = m->sourceWidth = btf.width();
    m->height = m->sourceHeight = btf.height();
    m->lightSampling = btf.lights();
    m->viewSampling = btf.views();
    m->lightCount = int(btf.lights().directions.size());
    m->viewCount = int(btf.views().directions.size());
    m->lights = DirectionLookup(btf.lights(), options.lookupSize);
    m->views = DirectionLookup(btf.views(), options.lookupSize);
    const size_t rawValues = size_t(m->sourceWidth) * m->sourceHeight * m->pairCount();
    m->storage = options.forcePca || rawValues > options.rawValueBudget
                     ? BtfShadingModel::Storage::Pca
                     : BtfShadingModel::Storage::Raw;
    if (m->storage == BtfShadingModel::Storage::Raw)
        buildRaw(btf, *m, cancel);
    else
        buildPca(btf, *m, options, cancel);
    computeAverage(*m);
    return m;
}

std::shared_ptr<const BtfShadingModel> makeSyntheticPcaModel(int width, int height,
                                                             const AngularSampling& lights,
                                                             const AngularSampling& views,
                                                             int components) {
    if (components < 4 || components % 4 != 0) throw Error("components must be a multiple of 4");
    auto m = std::make_shared<BtfShadingModel>();
    m->storage = BtfShadingModel::Storage::Pca;
    m->width = m->sourceWidth = width;
    m->height = m->sourceHeight = height;
    m->lightSampling = lights;
    m->viewSampling = views;
    m->lightCount = int(lights.directions.size());
    m->viewCount = int(views.directions.size());
    m->lights = DirectionLookup(lights);
    m->views = DirectionLookup(views);
    m->components = components;
    const size_t d = size_t(m->pairCount()) * 3;
    m->basis.resize(d * components);
    for (int v = 0; v < m->viewCount; ++v)
        for (int l = 0; l <= m->lightCount; ++l) {
            const float cosL = l < m->lightCount ? lights.directions[size_t(l)].z : 1.0f;
            for (int c = 0; c < 3; ++c)
                for (int k = 0; k < components; ++k) {
                    const size_t i = ((size_t(v) * (m->lightCount + 1) + l) * 3 + c);
                    m->basis[i * components + k] =
                        k == 0 ? (0.1f + 0.05f * c) * cosL
                               : 0.02f * std::sin(0.37f * float(k * (l + 1)) + 0.11f * float(v));
                }
        }
    m->weights.resize(size_t(width) * height * components);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int k = 0; k < components; ++k)
                m->weights[(size_t(y) * width + x) * components + k] =
                    k == 0 ? 1.0f : std::sin(0.05f * float(x * (k + 1)) + 0.07f * float(y * k));
    computeAverage(*m);
    return m;
}

BtfTexelBlend btfTexelBlend(const BtfShadingModel& m, glm::vec2 uv) {
    const float x = uv.x * float(m.width) - 0.5f;
    const float y = uv.y * float(m.height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const float tx = x - fx, ty = y - fy;
    const int x0 = wrapIndex(int(fx), m.width), y0 = wrapIndex(int(fy), m.height);
    const int x1 = x0 + 1 == m.width ? 0 : x0 + 1;
    const int y1 = y0 + 1 == m.height ? 0 : y0 + 1;
    const int32_t target[4] = {y0 * m.width + x0, y0 * m.width + x1, y1 * m.width + x0,
                               y1 * m.width + x1};
    BtfTexelBlend blend;
    blend.weight = {(1.0f - tx) * (1.0f - ty), tx * (1.0f - ty), (1.0f - tx) * ty, tx * ty};
    for (int k = 0; k < 4; ++k)
        blend.sourceTexel[size_t(k)] =
            m.sourceTexel.empty() ? target[k] : m.sourceTexel[size_t(target[k])];
    return blend;
}

glm::vec3 evaluateBtfModel(const BtfShadingModel& m, const BtfTexelBlend& blend,
                           const DirectionWeights& light, const DirectionWeights& view,
                           glm::vec3* ambient) {
    const int columns = m.lightColumns();
    const size_t pairs = size_t(m.pairCount());
    glm::vec3 direct(0.0f), sky(0.0f);
    if (m.storage == BtfShadingModel::Storage::Raw) {
        auto value = [&](int pair) {
            glm::vec3 c(0.0f);
            for (int k = 0; k < 4; ++k) {
                const half* v = m.raw.data() + (size_t(blend.sourceTexel[k]) * pairs + pair) * 3;
                c += blend.weight[k] * glm::vec3(float(v[0]), float(v[1]), float(v[2]));
            }
            return c;
        };
        for (int j = 0; j < 3; ++j) {
            const int v = view.index[j];
            for (int i = 0; i < 3; ++i)
                direct += view.weight[j] * light.weight[i] * value(v * columns + light.index[i]);
            sky += view.weight[j] * value(v * columns + m.lightCount);
        }
    } else {
        const int c = m.components;
        float w[64];
        for (int k = 0; k < c; ++k) {
            w[k] = 0.0f;
            for (int t = 0; t < 4; ++t)
                w[k] += blend.weight[t] * m.weights[size_t(blend.sourceTexel[t]) * c + k];
        }
        auto value = [&](int pair) {
            glm::vec3 out(0.0f);
            for (int ch = 0; ch < 3; ++ch) {
                const float* b = m.basis.data() + (size_t(pair) * 3 + ch) * c;
                float s = 0.0f;
                for (int k = 0; k < c; ++k) s += w[k] * b[k];
                out[ch] = s;
            }
            return out;
        };
        for (int j = 0; j < 3; ++j) {
            const int v = view.index[j];
            for (int i = 0; i < 3; ++i)
                direct += view.weight[j] * light.weight[i] * value(v * columns + light.index[i]);
            sky += view.weight[j] * value(v * columns + m.lightCount);
        }
    }
    if (ambient) *ambient = sky;
    return direct;
}

namespace {

glm::vec3 evaluateAverage(const BtfShadingModel& m, const DirectionWeights& light,
                          const DirectionWeights& view, glm::vec3& ambient) {
    const int columns = m.lightColumns();
    auto value = [&](int pair) {
        const float* a = m.average.data() + size_t(pair) * 3;
        return glm::vec3(a[0], a[1], a[2]);
    };
    glm::vec3 direct(0.0f);
    ambient = glm::vec3(0.0f);
    for (int j = 0; j < 3; ++j) {
        const int v = view.index[j];
        for (int i = 0; i < 3; ++i)
            direct += view.weight[j] * light.weight[i] * value(v * columns + light.index[i]);
        ambient += view.weight[j] * value(v * columns + m.lightCount);
    }
    return direct;
}

// The minimal rotation taking unit n to +z, applied to w (Rodrigues with v = n × z):
// R w = w + v × w + v × (v × w) / (1 + n.z).
glm::vec3 rotateNormalToZ(const glm::vec3& n, const glm::vec3& w) {
    const glm::vec3 v(n.y, -n.x, 0.0f);
    const glm::vec3 vw = glm::cross(v, w);
    return w + vw + glm::cross(v, vw) / (1.0f + n.z);
}

}  // namespace

glm::vec3 shadeBtf(const BtfShadingModel& m, const BtfReference* ref, bool reference,
                   const LightSettings& light, const SurfacePoint& p, const glm::vec3& eye) {
    const glm::vec3 V = glm::normalize(eye - p.position);
    const glm::vec3 L = lightDirection(light);
    glm::vec3 wi(glm::dot(L, p.tangent), glm::dot(L, p.bitangent), glm::dot(L, p.normal));
    glm::vec3 wo(glm::dot(V, p.tangent), glm::dot(V, p.bitangent), glm::dot(V, p.normal));
    float fade = horizonFade(wi.z);
    glm::vec3 shadingNormal = p.normal, value, ambient;
    if (reference && ref) {
        const glm::vec4 t = sampleBilinearWrapped(ref->height, p.uv);
        const glm::vec3 n =
            glm::normalize(glm::vec3(-ref->bumpStrength * t.x, -ref->bumpStrength * t.y, 1.0f));
        wi = rotateNormalToZ(n, wi);
        wo = rotateNormalToZ(n, wo);
        fade *= horizonFade(wi.z);
        shadingNormal = glm::normalize(n.x * p.tangent + n.y * p.bitangent + n.z * p.normal);
        value = evaluateAverage(m, m.lights.weights(wi), m.views.weights(wo), ambient);
    } else {
        value = evaluateBtfModel(m, btfTexelBlend(m, p.uv), m.lights.weights(wi),
                                 m.views.weights(wo), &ambient);
    }
    const float skyWeight = 0.5f + 0.5f * shadingNormal.y;
    const glm::vec3 sky =
        light.ambient * (skyWeight * light.skyColor + (1.0f - skyWeight) * light.groundColor);
    return light.color * (light.intensity * fade) * value + sky * ambient;
}

}  // namespace mg

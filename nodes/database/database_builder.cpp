#include "nodes/database/database_builder.h"

#include <QByteArray>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <mutex>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "graph/hash.h"
#include "graph/parallel.h"
#include "nodes/btf/btf_data.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/btf_loader.h"
#include "nodes/io/image_file.h"

namespace mg {

namespace {

using RowMatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatF = Eigen::MatrixXf;
using MatD = Eigen::MatrixXd;

constexpr int kOversample = 8;
constexpr int64_t kColumnChunk = 1024;  // D-chunk of the sketch updates (fixed: deterministic)
constexpr int64_t kRowChunk = 16;       // row chunk of projections

uint64_t mix64(uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
double uniform01(uint64_t h) { return (double(h >> 11) + 0.5) * (1.0 / 9007199254740992.0); }

// A standard normal number that depends only on (seed, row, column): the random test matrix of
// the randomized SVD is the same however the rows are blocked or threaded.
float gaussian(uint64_t seed, uint64_t row, uint64_t col) {
    const uint64_t h = mix64(seed ^ mix64(row * 0x632BE59BD9B4E019ull + col));
    const double u1 = uniform01(h), u2 = uniform01(mix64(h));
    return float(std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2));
}

// Reads texels [t0, t1) of a Btf as rows of D floats.
void loadBlock(const Btf& btf, size_t t0, size_t t1, float* out, int abrdf) {
    if (const auto* data = dynamic_cast<const BtfData*>(&btf)) {
        const half* src = data->values().data() + t0 * size_t(abrdf);
        parallelFor(0, int64_t((t1 - t0) * abrdf), 1 << 16, [&](int64_t a, int64_t b) {
            for (int64_t i = a; i < b; ++i) out[i] = float(src[i]);
        });
        return;
    }
    const int w = btf.width();
    const int nL = int(btf.lights().directions.size()), nV = int(btf.views().directions.size());
    parallelFor(int64_t(t0), int64_t(t1), 4, [&](int64_t a, int64_t b) {
        for (int64_t t = a; t < b; ++t) {
            float* row = out + size_t(t - int64_t(t0)) * abrdf;
            const int x = int(t % w), y = int(t / w);
            for (int v = 0; v < nV; ++v)
                for (int l = 0; l < nL; ++l, row += 3) {
                    glm::vec3 c = btf.value(x, y, l, v);
                    row[0] = c.x;
                    row[1] = c.y;
                    row[2] = c.z;
                }
        }
    });
}

// Orthonormal basis of the columns of z (thin Householder QR).
MatD orthonormalize(const MatD& z) {
    Eigen::HouseholderQR<MatD> qr(z);
    return qr.householderQ() * MatD::Identity(z.rows(), z.cols());
}

// Randomized PCA of G groups of rows streamed from the materials' texels at once.
// group(material, texel) gives the group of every row (−1: none).
class StreamingGroupPca {
public:
    struct Result {
        std::vector<std::vector<double>> mean;  // G × D
        std::vector<MatF> basis;                // G × (D × rank)
        RowMatF coefficients;                   // rows (global texel index) × rank
        std::vector<uint64_t> count;
    };

    StreamingGroupPca(const std::vector<DatabaseMaterialSource>& materials, int abrdf,
                      const DatabaseBuildOptions& options, const CancelToken* cancel)
        : materials_(materials), abrdf_(abrdf), options_(options), cancel_(cancel) {
        rowOffset_.push_back(0);
        for (const auto& m : materials)
            rowOffset_.push_back(rowOffset_.back() +
                                 uint64_t(m.btf->width()) * uint64_t(m.btf->height()));
    }
    uint64_t totalRows() const { return rowOffset_.back(); }
    uint64_t rowOffset(size_t material) const { return rowOffset_[material]; }

    // `progress(f)` receives the fraction of this PCA's passes done.
    Result run(int groups, int rank, const std::function<int(size_t, uint64_t)>& group,
               uint64_t seed, const std::function<void(float)>& progress) {
        groups_ = groups;
        rank_ = rank;
        l_ = rank + kOversample;
        group_ = group;
        seed_ = seed;
        mean_.assign(size_t(groups), std::vector<double>(size_t(abrdf_), 0.0));
        count_.assign(size_t(groups), 0);
        const int passes = 3 + options_.powerIterations;
        int pass = 0;
        auto passProgress = [&](float f) {
            if (progress) progress((float(pass) + f) / float(passes));
        };

        stream(Pass::Mean, passProgress);
        ++pass;
        for (int g = 0; g < groups; ++g) {
            if (count_[size_t(g)] == 0) continue;
            for (double& v : mean_[size_t(g)]) v /= double(count_[size_t(g)]);
        }
        meanF_.assign(size_t(groups), std::vector<float>());
        for (int g = 0; g < groups; ++g)
            meanF_[size_t(g)].assign(mean_[size_t(g)].begin(), mean_[size_t(g)].end());

        z_.assign(size_t(groups), MatD::Zero(abrdf_, l_));
        stream(Pass::Sketch, passProgress);
        ++pass;
        setBasesFromSketch();
        for (int it = 0; it < options_.powerIterations; ++it) {
            for (auto& z : z_) z.setZero();
            stream(Pass::Power, passProgress);
            ++pass;
            setBasesFromSketch();
        }
        projections_ = RowMatF::Zero(Eigen::Index(totalRows()), l_);
        stream(Pass::Final, passProgress);
        ++pass;
        z_.clear();

        // Small SVD of each group's projections B = Xc Q: eigenvectors of BᵀB.
        Result r;
        r.mean = mean_;
        r.count = count_;
        r.basis.resize(size_t(groups));
        r.coefficients = RowMatF::Zero(Eigen::Index(totalRows()), rank);
        std::vector<MatD> gram(size_t(groups), MatD::Zero(l_, l_));
        std::vector<int> rowGroup(totalRows());
        for (size_t m = 0; m < materials_.size(); ++m)
            for (uint64_t t = 0; t < rowOffset_[m + 1] - rowOffset_[m]; ++t)
                rowGroup[rowOffset_[m] + t] = group_(m, t);
        for (uint64_t row = 0; row < totalRows(); ++row) {
            const int g = rowGroup[row];
            if (g < 0) continue;
            const Eigen::VectorXd b = projections_.row(Eigen::Index(row)).cast<double>().transpose();
            gram[size_t(g)].noalias() += b * b.transpose();
        }
        std::vector<MatD> rotation(static_cast<size_t>(groups));
        for (int g = 0; g < groups; ++g) {
            Eigen::SelfAdjointEigenSolver<MatD> eig(gram[size_t(g)]);
            MatD v(l_, rank);
            for (int c = 0; c < rank; ++c) v.col(c) = eig.eigenvectors().col(l_ - 1 - c);
            rotation[size_t(g)] = v;
            r.basis[size_t(g)] = (q_[size_t(g)] * v).cast<float>();
        }
        parallelFor(0, int64_t(totalRows()), 256, [&](int64_t a, int64_t b) {
            for (int64_t row = a; row < b; ++row) {
                const int g = rowGroup[size_t(row)];
                if (g < 0) continue;
                r.coefficients.row(row) =
                    (projections_.row(row).cast<double>() * rotation[size_t(g)]).cast<float>();
            }
        });
        projections_.resize(0, 0);
        return r;
    }

private:
    enum class Pass { Mean, Sketch, Power, Final };

    void setBasesFromSketch() {
        q_.assign(size_t(groups_), MatD());
        qF_.assign(size_t(groups_), MatF());
        for (int g = 0; g < groups_; ++g) {
            q_[size_t(g)] = orthonormalize(z_[size_t(g)]);
            qF_[size_t(g)] = q_[size_t(g)].cast<float>();
        }
    }

    void stream(Pass pass, const std::function<void(float)>& progress) {
        const size_t block = size_t(std::max(1, options_.blockTexels));
        RowMatF x(Eigen::Index(block), abrdf_);
        RowMatF xg;
        std::vector<std::vector<int>> rowsOf(static_cast<size_t>(groups_));
        const uint64_t total = totalRows();
        for (size_t m = 0; m < materials_.size(); ++m) {
            const Btf& btf = *materials_[m].btf;
            const size_t n = size_t(btf.width()) * size_t(btf.height());
            for (size_t t0 = 0; t0 < n; t0 += block) {
                if (cancel_) cancel_->checkCancelled();
                const size_t t1 = std::min(n, t0 + block);
                loadBlock(btf, t0, t1, x.data(), abrdf_);
                for (auto& r : rowsOf) r.clear();
                for (size_t t = t0; t < t1; ++t) {
                    const int g = group_(m, t);
                    if (g >= 0) rowsOf[size_t(g)].push_back(int(t - t0));
                }
                for (int g = 0; g < groups_; ++g) {
                    const auto& rows = rowsOf[size_t(g)];
                    if (rows.empty()) continue;
                    if (pass == Pass::Mean) {
                        accumulateMean(x, rows, g);
                        continue;
                    }
                    // Gather the group's rows, centred.
                    xg.resize(Eigen::Index(rows.size()), abrdf_);
                    const float* mu = meanF_[size_t(g)].data();
                    parallelFor(0, int64_t(rows.size()), kRowChunk, [&](int64_t a, int64_t b) {
                        for (int64_t i = a; i < b; ++i) {
                            const float* src = x.data() + size_t(rows[size_t(i)]) * abrdf_;
                            float* dst = xg.data() + size_t(i) * abrdf_;
                            for (int d = 0; d < abrdf_; ++d) dst[d] = src[d] - mu[d];
                        }
                    });
                    const uint64_t row0 = rowOffset_[m] + t0;
                    if (pass == Pass::Sketch) {
                        MatF omega(Eigen::Index(rows.size()), l_);
                        for (size_t i = 0; i < rows.size(); ++i)
                            for (int j = 0; j < l_; ++j)
                                omega(Eigen::Index(i), j) =
                                    gaussian(seed_, row0 + uint64_t(rows[i]), uint64_t(j));
                        accumulateSketch(xg, omega, g);
                    } else {
                        MatF w = project(xg, g);
                        if (pass == Pass::Power) {
                            accumulateSketch(xg, w, g);
                        } else {
                            for (size_t i = 0; i < rows.size(); ++i)
                                projections_.row(Eigen::Index(row0 + uint64_t(rows[i]))) =
                                    w.row(Eigen::Index(i));
                        }
                    }
                }
                if (progress) progress(float(rowOffset_[m] + t1) / float(total));
            }
        }
    }

    void accumulateMean(const RowMatF& x, const std::vector<int>& rows, int g) {
        double* mean = mean_[size_t(g)].data();
        parallelFor(0, abrdf_, kColumnChunk, [&](int64_t a, int64_t b) {
            for (int r : rows) {
                const float* src = x.data() + size_t(r) * abrdf_;
                for (int64_t d = a; d < b; ++d) mean[d] += double(src[d]);
            }
        });
        count_[size_t(g)] += rows.size();
    }

    // Z_g += xgᵀ · right, split over fixed D-chunks.
    void accumulateSketch(const RowMatF& xg, const MatF& right, int g) {
        MatD& z = z_[size_t(g)];
        parallelFor(0, abrdf_, kColumnChunk, [&](int64_t a, int64_t b) {
            MatF part = xg.middleCols(a, b - a).transpose() * right;
            z.middleRows(a, b - a) += part.cast<double>();
        });
    }

    // xg · Q_g, split over fixed row chunks.
    MatF project(const RowMatF& xg, int g) {
        MatF w(xg.rows(), l_);
        const MatF& q = qF_[size_t(g)];
        parallelFor(0, xg.rows(), kRowChunk, [&](int64_t a, int64_t b) {
            w.middleRows(a, b - a) = xg.middleRows(a, b - a) * q;
        });
        return w;
    }

    const std::vector<DatabaseMaterialSource>& materials_;
    int abrdf_;
    const DatabaseBuildOptions& options_;
    const CancelToken* cancel_;
    std::vector<uint64_t> rowOffset_;
    int groups_ = 0, rank_ = 0, l_ = 0;
    std::function<int(size_t, uint64_t)> group_;
    uint64_t seed_ = 0;
    std::vector<std::vector<double>> mean_;
    std::vector<std::vector<float>> meanF_;
    std::vector<uint64_t> count_;
    std::vector<MatD> z_, q_;
    std::vector<MatF> qF_;
    RowMatF projections_;
};

// k-means with k-means++ seeding from a fixed seed. Rows of `features` are the points.
// Deterministic: assignments are independent per point, centroid sums are accumulated per fixed
// chunk and added in chunk order.
std::vector<uint16_t> kmeans(const RowMatF& features, int k, uint64_t seed, int maxIterations,
                             int& iterationsRun, const CancelToken* cancel) {
    const int64_t n = features.rows();
    const int dims = int(features.cols());
    k = int(std::min<int64_t>(k, n));
    RowMatF centres(k, dims);
    std::vector<double> nearest(size_t(n), std::numeric_limits<double>::max());
    // k-means++: the first centre uniformly, then proportional to the squared distance.
    uint64_t rng = seed;
    auto next = [&] { return uniform01(rng = mix64(rng)); };
    int64_t first = std::min<int64_t>(n - 1, int64_t(next() * double(n)));
    centres.row(0) = features.row(first);
    for (int c = 1; c < k; ++c) {
        if (cancel) cancel->checkCancelled();
        parallelFor(0, n, 1024, [&](int64_t a, int64_t b) {
            for (int64_t i = a; i < b; ++i)
                nearest[size_t(i)] = std::min(
                    nearest[size_t(i)], double((features.row(i) - centres.row(c - 1)).squaredNorm()));
        });
        double total = 0;
        for (double d : nearest) total += d;
        double target = next() * total, run = 0;
        int64_t pick = n - 1;
        for (int64_t i = 0; i < n; ++i) {
            run += nearest[size_t(i)];
            if (run >= target && nearest[size_t(i)] > 0) {
                pick = i;
                break;
            }
        }
        centres.row(c) = features.row(pick);
    }

    std::vector<uint16_t> assign(size_t(n), 0);
    constexpr int64_t chunk = 1024;
    const int64_t chunks = (n + chunk - 1) / chunk;
    iterationsRun = 0;
    for (int it = 0; it < maxIterations; ++it) {
        if (cancel) cancel->checkCancelled();
        ++iterationsRun;
        std::vector<int64_t> changedPer(size_t(chunks), 0);
        std::vector<MatD> sums(static_cast<size_t>(chunks));
        std::vector<std::vector<int64_t>> counts(static_cast<size_t>(chunks));
        parallelFor(0, chunks, 1, [&](int64_t ca, int64_t cb) {
            for (int64_t ci = ca; ci < cb; ++ci) {
                MatD s = MatD::Zero(k, dims);
                std::vector<int64_t> cnt(size_t(k), 0);
                for (int64_t i = ci * chunk; i < std::min(n, (ci + 1) * chunk); ++i) {
                    int best = 0;
                    float bestD = std::numeric_limits<float>::max();
                    for (int c = 0; c < k; ++c) {
                        const float d = (features.row(i) - centres.row(c)).squaredNorm();
                        if (d < bestD) {
                            bestD = d;
                            best = c;
                        }
                    }
                    if (assign[size_t(i)] != best || it == 0) ++changedPer[size_t(ci)];
                    assign[size_t(i)] = uint16_t(best);
                    s.row(best) += features.row(i).cast<double>();
                    ++cnt[size_t(best)];
                }
                sums[size_t(ci)] = std::move(s);
                counts[size_t(ci)] = std::move(cnt);
            }
        });
        int64_t changed = 0;
        MatD total = MatD::Zero(k, dims);
        std::vector<int64_t> count(size_t(k), 0);
        for (int64_t ci = 0; ci < chunks; ++ci) {
            changed += changedPer[size_t(ci)];
            total += sums[size_t(ci)];
            for (int c = 0; c < k; ++c) count[size_t(c)] += counts[size_t(ci)][size_t(c)];
        }
        for (int c = 0; c < k; ++c) {
            if (count[size_t(c)] > 0) {
                centres.row(c) = (total.row(c) / double(count[size_t(c)])).cast<float>();
            } else {
                // An empty cluster restarts at the point farthest from its centre.
                int64_t far = 0;
                float farD = -1;
                for (int64_t i = 0; i < n; ++i) {
                    const float d =
                        (features.row(i) - centres.row(assign[size_t(i)])).squaredNorm();
                    if (d > farD) {
                        farD = d;
                        far = i;
                    }
                }
                centres.row(c) = features.row(far);
                changed = std::max<int64_t>(changed, 1);
            }
        }
        if (changed == 0) break;
    }
    return assign;
}

// One local-PCA step (Kambhatla & Leen 1997; Müller et al. 2003 for BTFs): the residual of
// texel x in cluster k is ‖x − μ_k‖² − ‖B_kᵀ(x − μ_k)‖² (B_k orthonormal); every texel moves
// to the cluster of the smallest residual (ties: the lower index). Texels are independent, so
// the result does not depend on the thread count. Returns whether any texel moved.
bool reassignToBestSubspace(const std::vector<DatabaseMaterialSource>& materials, int abrdf,
                            const StreamingGroupPca::Result& clusters,
                            const std::vector<uint64_t>& offsets, std::vector<uint16_t>& assign,
                            const CancelToken* cancel) {
    const int k = int(clusters.basis.size());
    std::vector<Eigen::RowVectorXf> means(static_cast<size_t>(k));
    for (int g = 0; g < k; ++g)
        means[size_t(g)] =
            Eigen::Map<const Eigen::RowVectorXd>(clusters.mean[size_t(g)].data(), abrdf)
                .cast<float>();
    constexpr size_t kBlock = 256;
    RowMatF x(Eigen::Index(kBlock), abrdf);
    std::atomic<bool> moved{false};
    for (size_t m = 0; m < materials.size(); ++m) {
        const Btf& btf = *materials[m].btf;
        const size_t n = size_t(btf.width()) * size_t(btf.height());
        for (size_t t0 = 0; t0 < n; t0 += kBlock) {
            if (cancel) cancel->checkCancelled();
            const size_t t1 = std::min(n, t0 + kBlock);
            loadBlock(btf, t0, t1, x.data(), abrdf);
            parallelFor(0, int64_t(t1 - t0), kRowChunk, [&](int64_t a, int64_t b) {
                Eigen::RowVectorXf y(abrdf);
                for (int64_t i = a; i < b; ++i) {
                    int best = 0;
                    double bestResidual = std::numeric_limits<double>::max();
                    for (int g = 0; g < k; ++g) {
                        if (clusters.count[size_t(g)] == 0) continue;
                        y = x.row(i) - means[size_t(g)];
                        const double residual =
                            double(y.squaredNorm()) -
                            double((y * clusters.basis[size_t(g)]).squaredNorm());
                        if (residual < bestResidual) {
                            bestResidual = residual;
                            best = g;
                        }
                    }
                    uint16_t& slot = assign[offsets[m] + t0 + size_t(i)];
                    if (slot != uint16_t(best)) {
                        slot = uint16_t(best);
                        moved.store(true, std::memory_order_relaxed);
                    }
                }
            });
        }
    }
    return moved.load();
}

std::string hex(uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
    return buf;
}

}  // namespace

BtfDatabase buildBtfDatabase(const std::vector<DatabaseMaterialSource>& materials,
                             const std::vector<std::string>& traitNames,
                             const DatabaseBuildOptions& options, const CancelToken* cancel,
                             const ProgressFn& progress) {
    const auto start = std::chrono::steady_clock::now();
    if (materials.empty()) throw Error("BTF database: no materials");
    if (materials.size() > 65535) throw Error("BTF database: too many materials");
    if (options.eigenImages < 1 || options.eigenImages > 1024)
        throw Error("BTF database: eigen_images must be in [1, 1024]");
    if (options.clusters < 1 || options.clusters > 65535)
        throw Error("BTF database: clusters must be in [1, 65535]");
    if (options.components < 0 || options.components > 64)
        throw Error("BTF database: components must be in [0, 64]");
    if (options.blockTexels < 1) throw Error("BTF database: block_texels must be ≥ 1");
    if (options.powerIterations < 0 || options.powerIterations > 8)
        throw Error("BTF database: power iterations must be in [0, 8]");
    if (options.refineIterations < 0 || options.refineIterations > 16)
        throw Error("BTF database: refine_iterations must be in [0, 16]");
    const Btf& first = *materials[0].btf;
    for (const auto& m : materials) {
        if (!m.btf) throw Error("BTF database: material '" + m.name + "' has no BTF");
        if (m.btf->lights() != first.lights() || m.btf->views() != first.views())
            throw Error("BTF database: material '" + m.name + "' uses another angular sampling "
                        "than '" + materials[0].name + "' (all materials must share one)");
        if (m.traits.size() != traitNames.size())
            throw Error("BTF database: material '" + m.name + "' has " +
                        std::to_string(m.traits.size()) + " trait scores for " +
                        std::to_string(traitNames.size()) + " traits");
        if (m.btf->width() > 65535 || m.btf->height() > 65535)
            throw Error("BTF database: material '" + m.name + "' is too large");
        if (!m.height.empty() &&
            (m.height.width() != m.btf->width() || m.height.height() != m.btf->height()))
            throw Error("BTF database: the heightfield of '" + m.name +
                        "' does not have the BTF's size");
    }
    const int abrdf =
        int(first.lights().directions.size() * first.views().directions.size() * 3);
    const int nMat = int(materials.size());
    auto report = [&](float f) {
        if (progress) progress(std::clamp(f, 0.0f, 1.0f));
    };

    StreamingGroupPca pca(materials, abrdf, options, cancel);
    const uint64_t rows = pca.totalRows();

    // 1. Per-material PCA (progress 0 – 0.45).
    const int m = std::min<int>(options.eigenImages, abrdf);
    auto perMaterial = pca.run(
        nMat, m, [](size_t material, uint64_t) { return int(material); }, options.seed,
        [&](float f) { report(0.45f * f); });

    // 2. Clustering features: coordinates of each texel's rank-m reconstruction in an
    //    orthonormal basis of the union of the materials' spaces (means and eigen-images).
    MatD unionSpan(abrdf, nMat * (m + 1));
    for (int i = 0; i < nMat; ++i) {
        unionSpan.col(i * (m + 1)) =
            Eigen::Map<const Eigen::VectorXd>(perMaterial.mean[size_t(i)].data(), abrdf);
        unionSpan.middleCols(i * (m + 1) + 1, m) = perMaterial.basis[size_t(i)].cast<double>();
    }
    const int featureDims = int(std::min<Eigen::Index>(unionSpan.cols(), abrdf));
    MatD u = orthonormalize(unionSpan).leftCols(featureDims);
    RowMatF features(Eigen::Index(rows), featureDims);
    for (int i = 0; i < nMat; ++i) {
        const Eigen::VectorXd offset =
            u.transpose() *
            Eigen::Map<const Eigen::VectorXd>(perMaterial.mean[size_t(i)].data(), abrdf);
        const MatF proj = (u.transpose() * perMaterial.basis[size_t(i)].cast<double>()).cast<float>();
        const Eigen::VectorXf off = offset.cast<float>();
        const int64_t r0 = int64_t(pca.rowOffset(size_t(i))), r1 = int64_t(pca.rowOffset(size_t(i) + 1));
        parallelFor(r0, r1, 256, [&](int64_t a, int64_t b) {
            for (int64_t r = a; r < b; ++r)
                features.row(r) =
                    (off + proj * perMaterial.coefficients.row(r).transpose()).transpose();
        });
    }
    perMaterial = {};
    u.resize(0, 0);
    report(0.5f);

    int iterations = 0;
    std::vector<uint16_t> assign =
        kmeans(features, options.clusters, options.seed, options.kmeansIterations, iterations,
               cancel);
    const int k = std::min<int>(options.clusters, int(rows));
    features.resize(0, 0);
    report(0.55f);

    // 3. PCA of the original ABRDFs per cluster (progress 0.55 – 0.95), then local-PCA
    //    refinement: every texel moves to the cluster whose mean + basis reconstructs it best,
    //    and the clusters' PCAs are recomputed.
    const int c = std::min(options.components, abrdf);
    std::vector<uint64_t> offsets;
    for (int i = 0; i <= nMat; ++i) offsets.push_back(pca.rowOffset(size_t(i)));
    const int rounds = 1 + options.refineIterations;
    auto clusterPca = [&](int round) {
        const float f0 = 0.55f + 0.4f * float(round) / float(rounds);
        return pca.run(
            k, c, [&](size_t material, uint64_t t) { return int(assign[offsets[material] + t]); },
            options.seed + 1, [&](float f) { report(f0 + 0.4f * f / float(rounds)); });
    };
    auto perCluster = clusterPca(0);
    for (int round = 1; round < rounds; ++round) {
        if (!reassignToBestSubspace(materials, abrdf, perCluster, offsets, assign, cancel))
            break;
        perCluster = clusterPca(round);
    }

    BtfDatabase::Tables t;
    t.lights = first.lights();
    t.views = first.views();
    t.traitNames = traitNames;
    t.clusters = k;
    t.components = c;
    t.clusterTable.resize(size_t(k) * abrdf * (c + 1));
    for (int g = 0; g < k; ++g) {
        half* table = t.clusterTable.data() + size_t(g) * abrdf * (c + 1);
        for (int d = 0; d < abrdf; ++d) {
            table[size_t(d) * (c + 1)] = half(float(perCluster.mean[size_t(g)][size_t(d)]));
            for (int j = 0; j < c; ++j)
                table[size_t(d) * (c + 1) + 1 + j] = half(perCluster.basis[size_t(g)](d, j));
        }
    }
    uint64_t sourceBytes = 0;
    for (int i = 0; i < nMat; ++i) {
        const auto& src = materials[size_t(i)];
        DatabaseMaterialInfo info;
        info.name = src.name;
        info.width = src.btf->width();
        info.height = src.btf->height();
        info.traits = src.traits;
        const uint64_t n = uint64_t(info.width) * info.height;
        sourceBytes += n * abrdf * 2;
        std::vector<uint16_t> ids(offsets[size_t(i)] + assign.begin(),
                                  offsets[size_t(i) + 1] + assign.begin());
        std::vector<half> coefs(n * c);
        for (uint64_t r = 0; r < n; ++r)
            for (int j = 0; j < c; ++j)
                coefs[r * c + j] = half(perCluster.coefficients(Eigen::Index(offsets[size_t(i)] + r), j));
        t.materials.push_back(std::move(info));
        t.clusterIds.push_back(std::move(ids));
        t.coefficients.push_back(std::move(coefs));
        t.heights.push_back(src.height.empty() ? Image() : src.height);
    }
    t.build.eigenImages = m;
    t.build.iterations = iterations;
    t.build.sourceBytes = sourceBytes;

    // Measured error of what is stored (half tables included) against the sources.
    BtfDatabase draft(std::move(t));
    BtfDatabase::Tables final = draft.copyTables();
    for (int i = 0; i < nMat; ++i) {
        final.materials[size_t(i)].relativeRmse =
            databaseRelativeRmse(draft, i, *materials[size_t(i)].btf, cancel);
        report(0.95f + 0.05f * float(i + 1) / float(nMat));
    }
    final.build.buildSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return BtfDatabase(std::move(final));
}

double ReconstructionError::relative() const {
    return squaredReference > 0 ? std::sqrt(squaredError / squaredReference)
                                : std::sqrt(squaredError);
}

double databaseRelativeRmse(const BtfDatabase& db, int material, const Btf& source,
                            const CancelToken* cancel) {
    return databaseReconstructionError(db, material, source, cancel).relative();
}

ReconstructionError databaseReconstructionError(const BtfDatabase& db, int material,
                                                const Btf& source, const CancelToken* cancel) {
    const auto& info = db.material(material);
    if (source.width() != info.width || source.height() != info.height ||
        source.lights() != db.lights() || source.views() != db.views())
        throw Error("BTF database: source of '" + info.name + "' does not match its shape");
    const int abrdf = db.abrdfSize();
    const int64_t n = int64_t(info.width) * info.height;
    constexpr int64_t chunk = 64;
    const int64_t chunks = (n + chunk - 1) / chunk;
    std::vector<double> err(size_t(chunks), 0.0), ref(size_t(chunks), 0.0);
    parallelFor(
        0, chunks, 1,
        [&](int64_t ca, int64_t cb) {
            std::vector<float> orig(size_t(chunk) * abrdf), rec(static_cast<size_t>(abrdf));
            for (int64_t ci = ca; ci < cb; ++ci) {
                const int64_t t0 = ci * chunk, t1 = std::min(n, t0 + chunk);
                loadBlock(source, size_t(t0), size_t(t1), orig.data(), abrdf);
                double e = 0, r = 0;
                for (int64_t t = t0; t < t1; ++t) {
                    db.reconstructAbrdf(material, int(t % info.width), int(t / info.width),
                                        rec.data());
                    const float* o = orig.data() + size_t(t - t0) * abrdf;
                    for (int d = 0; d < abrdf; ++d) {
                        const double diff = double(rec[size_t(d)]) - double(o[d]);
                        e += diff * diff;
                        r += double(o[d]) * double(o[d]);
                    }
                }
                err[size_t(ci)] = e;
                ref[size_t(ci)] = r;
            }
        },
        cancel);
    ReconstructionError out;
    for (int64_t ci = 0; ci < chunks; ++ci) {
        out.squaredError += err[size_t(ci)];
        out.squaredReference += ref[size_t(ci)];
    }
    return out;
}

// ---- manifest --------------------------------------------------------------------------------

namespace {

[[noreturn]] void manifestError(const std::string& file, const std::string& path,
                                const std::string& what) {
    throw Error("manifest '" + file + "': " + (path.empty() ? "" : path + ": ") + what);
}

int readOption(const QJsonObject& options, const char* key, int fallback, int lo, int hi,
               const std::string& file) {
    if (!options.contains(key)) return fallback;
    const QJsonValue v = options[key];
    const std::string path = std::string("options.") + key;
    if (!v.isDouble() || v.toDouble() != std::floor(v.toDouble()))
        manifestError(file, path, "expected an integer");
    const double d = v.toDouble();
    if (d < lo || d > hi)
        manifestError(file, path,
                      "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return int(d);
}

}  // namespace

DatabaseManifest parseDatabaseManifest(const std::string& json, const std::string& file,
                                       const std::filesystem::path& baseDir) {
    QJsonParseError err{};
    const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(json), &err);
    if (err.error != QJsonParseError::NoError)
        manifestError(file, "", "invalid JSON at offset " + std::to_string(err.offset) + ": " +
                                    err.errorString().toStdString());
    if (!doc.isObject()) manifestError(file, "", "the top level must be an object");
    const QJsonObject root = doc.object();
    DatabaseManifest man;

    if (!root.contains("traits")) manifestError(file, "traits", "missing");
    if (!root["traits"].isArray()) manifestError(file, "traits", "expected an array of names");
    const QJsonArray traits = root["traits"].toArray();
    for (qsizetype i = 0; i < traits.size(); ++i) {
        const std::string path = "traits[" + std::to_string(i) + "]";
        if (!traits[i].isString() || traits[i].toString().isEmpty())
            manifestError(file, path, "expected a non-empty name");
        const std::string name = traits[i].toString().toStdString();
        if (std::find(man.traits.begin(), man.traits.end(), name) != man.traits.end())
            manifestError(file, path, "duplicate trait '" + name + "'");
        man.traits.push_back(name);
    }

    if (!root.contains("materials")) manifestError(file, "materials", "missing");
    if (!root["materials"].isArray()) manifestError(file, "materials", "expected an array");
    const QJsonArray mats = root["materials"].toArray();
    if (mats.isEmpty()) manifestError(file, "materials", "no materials");
    for (qsizetype i = 0; i < mats.size(); ++i) {
        const std::string path = "materials[" + std::to_string(i) + "]";
        if (!mats[i].isObject()) manifestError(file, path, "expected an object");
        const QJsonObject mo = mats[i].toObject();
        DatabaseManifest::Material mat;
        if (!mo["name"].isString() || mo["name"].toString().isEmpty())
            manifestError(file, path + ".name", "expected a non-empty string");
        mat.name = mo["name"].toString().toStdString();
        for (const auto& other : man.materials)
            if (other.name == mat.name)
                manifestError(file, path + ".name", "duplicate material '" + mat.name + "'");
        if (!mo["file"].isString() || mo["file"].toString().isEmpty())
            manifestError(file, path + ".file", "expected the path of a BTF file");
        mat.file = mo["file"].toString().toStdString();
        if (mat.file.is_relative()) mat.file = baseDir / mat.file;
        if (mo.contains("height")) {
            if (!mo["height"].isString())
                manifestError(file, path + ".height", "expected the path of an image file");
            mat.height = mo["height"].toString().toStdString();
            if (mat.height.is_relative()) mat.height = baseDir / mat.height;
        }
        if (!mo["traits"].isObject())
            manifestError(file, path + ".traits", "expected an object {trait: score}");
        const QJsonObject scores = mo["traits"].toObject();
        for (auto it = scores.begin(); it != scores.end(); ++it)
            if (std::find(man.traits.begin(), man.traits.end(), it.key().toStdString()) ==
                man.traits.end())
                manifestError(file, path + ".traits." + it.key().toStdString(),
                              "not one of the database's traits");
        for (const auto& name : man.traits) {
            const std::string tp = path + ".traits." + name;
            if (!scores.contains(QString::fromStdString(name))) manifestError(file, tp, "missing");
            const QJsonValue v = scores[QString::fromStdString(name)];
            if (!v.isDouble() || !std::isfinite(v.toDouble()))
                manifestError(file, tp, "expected a number");
            mat.traits.push_back(float(v.toDouble()));
        }
        man.materials.push_back(std::move(mat));
    }

    if (root.contains("options")) {
        if (!root["options"].isObject()) manifestError(file, "options", "expected an object");
        const QJsonObject o = root["options"].toObject();
        static const char* const known[] = {"eigen_images",     "clusters",
                                            "components",       "block_texels",
                                            "power_iterations", "refine_iterations",
                                            "seed"};
        for (auto it = o.begin(); it != o.end(); ++it)
            if (std::none_of(std::begin(known), std::end(known),
                             [&](const char* k) { return it.key() == k; }))
                manifestError(file, "options." + it.key().toStdString(), "unknown option");
        DatabaseBuildOptions& opt = man.options;
        opt.eigenImages = readOption(o, "eigen_images", opt.eigenImages, 1, 1024, file);
        opt.clusters = readOption(o, "clusters", opt.clusters, 1, 65535, file);
        opt.components = readOption(o, "components", opt.components, 0, 64, file);
        opt.blockTexels = readOption(o, "block_texels", opt.blockTexels, 1, 1 << 20, file);
        opt.powerIterations = readOption(o, "power_iterations", opt.powerIterations, 0, 8, file);
        opt.refineIterations =
            readOption(o, "refine_iterations", opt.refineIterations, 0, 16, file);
        opt.seed = uint64_t(readOption(o, "seed", int(opt.seed), 0, 1 << 30, file));
    }
    return man;
}

DatabaseManifest readDatabaseManifest(const std::filesystem::path& path) {
    return parseDatabaseManifest(readFile(path), path.string(),
                                 std::filesystem::absolute(path).parent_path());
}

std::vector<DatabaseMaterialSource> loadManifestMaterials(const DatabaseManifest& manifest) {
    std::vector<DatabaseMaterialSource> out;
    for (const auto& m : manifest.materials) {
        DatabaseMaterialSource s;
        s.name = m.name;
        s.btf = loadBtf(m.file.string());
        s.traits = m.traits;
        if (!m.height.empty()) {
            Image h = readImageFile(m.height.string());
            if (h.channelCount() > 1) {
                Image one = Image::single(h.width(), h.height());
                std::copy(h.channel(0), h.channel(0) + h.pixelCount(), one.channel(0));
                h = std::move(one);
            }
            s.height = std::move(h);
        }
        out.push_back(std::move(s));
    }
    return out;
}

std::string hashManifestInputs(const DatabaseManifest& manifest) {
    Hasher h;
    h.add("mgdb-inputs");
    for (const auto& t : manifest.traits) h.add(t);
    const auto& o = manifest.options;
    h.add(o.eigenImages).add(o.clusters).add(o.components).add(o.blockTexels)
        .add(o.powerIterations).add(o.refineIterations).add(o.seed);
    for (const auto& m : manifest.materials) {
        h.add(m.name);
        for (float s : m.traits) h.add(s);
        for (const auto& p : {m.file, m.height}) {
            if (p.empty()) continue;
            // Streamed in 1 MiB pieces: inputs may be larger than memory.
            std::ifstream in(p, std::ios::binary);
            if (!in) throw Error("cannot read '" + p.string() + "'");
            std::vector<char> buf(1 << 20);
            uint64_t total = 0;
            while (in) {
                in.read(buf.data(), std::streamsize(buf.size()));
                const auto got = size_t(in.gcount());
                h.bytes(buf.data(), got);
                total += got;
            }
            h.add(total);
        }
    }
    return hex(h.value());
}

}  // namespace mg

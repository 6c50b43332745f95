#include "transform.h"

#include <cmath>
#include <string>

#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/edit/wrap_sample.h"

namespace mg {
namespace {

// cos and sin of an angle in degrees, exact for multiples of 90°.
void cosSinDegrees(double degrees, double& c, double& s) {
    const double quarter = degrees / 90.0;
    if (quarter == std::round(quarter)) {
        const long long q = ((static_cast<long long>(quarter) % 4) + 4) % 4;
        static const double cq[4] = {1, 0, -1, 0}, sq[4] = {0, 1, 0, -1};
        c = cq[q];
        s = sq[q];
        return;
    }
    const double r = degrees * (M_PI / 180.0);
    c = std::cos(r);
    s = std::sin(r);
}

glm::dmat2 snapToLattice(const glm::dmat2& m, int width, int height) {
    // glm is column-major: m[col][row]. Tile units: A = N⁻¹·M·N, A[col][row] = M·N_col/N_row.
    const double n[2] = {double(width), double(height)};
    double a[2][2];  // a[row][col]
    for (int row = 0; row < 2; ++row)
        for (int col = 0; col < 2; ++col) a[row][col] = m[col][row] * n[col] / n[row];
    double k[2][2];
    for (int row = 0; row < 2; ++row) {
        for (int col = 0; col < 2; ++col) k[row][col] = std::round(a[row][col]);
        if (k[row][0] == 0.0 && k[row][1] == 0.0) {
            const int big = std::fabs(a[row][0]) >= std::fabs(a[row][1]) ? 0 : 1;
            k[row][big] = a[row][big] < 0.0 ? -1.0 : 1.0;
        }
    }
    if (k[0][0] * k[1][1] - k[0][1] * k[1][0] == 0.0) {
        k[0][0] = k[1][1] = 1.0;
        k[0][1] = k[1][0] = 0.0;
    }
    glm::dmat2 out;
    for (int row = 0; row < 2; ++row)
        for (int col = 0; col < 2; ++col) out[col][row] = k[row][col] * n[row] / n[col];
    return out;
}

}  // namespace

glm::dmat2 transformInverseMatrix(const TransformParams& p, int width, int height) {
    if (!std::isfinite(p.scale.x) || !std::isfinite(p.scale.y) || p.scale.x == 0.0 ||
        p.scale.y == 0.0)
        throw Error("transform: scale must be finite and non-zero, got (" +
                    std::to_string(p.scale.x) + ", " + std::to_string(p.scale.y) + ")");
    if (!std::isfinite(p.rotationDegrees) || !std::isfinite(p.offset.x) ||
        !std::isfinite(p.offset.y))
        throw Error("transform: rotation and offset must be finite");
    double c, s;
    cosSinDegrees(p.rotationDegrees, c, s);
    // Forward content map F = R(θ)·S; the sampler needs M = F⁻¹ = S⁻¹·R(−θ).
    // Row-major: M = [[c/sx, s/sx], [−s/sy, c/sy]]; glm columns below.
    const glm::dmat2 m(c / p.scale.x, -s / p.scale.y,  // column 0
                       s / p.scale.x, c / p.scale.y);  // column 1
    return p.keepTiling ? snapToLattice(m, width, height) : m;
}

Image transformImage(const Image& in, const TransformParams& params, const CancelToken* cancel) {
    const int W = in.width(), H = in.height();
    const glm::dmat2 m = transformInverseMatrix(params, W, H);
    const double cx = 0.5 * W, cy = 0.5 * H;
    const double ox = params.offset.x * W, oy = params.offset.y * H;
    Image out(W, H, in.channelNames());
    const int C = in.channelCount();
    parallelForRows(
        H,
        [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const double py = y + 0.5 - cy - oy;
                for (int x = 0; x < W; ++x) {
                    const double px = x + 0.5 - cx - ox;
                    // Back to index coordinates (texel i's centre is i + 0.5).
                    const double qx = cx + m[0][0] * px + m[1][0] * py - 0.5;
                    const double qy = cy + m[0][1] * px + m[1][1] * py - 0.5;
                    const edit_detail::WrapTap tap = edit_detail::wrapTap(qx, qy, W, H);
                    for (int c = 0; c < C; ++c)
                        out.at(x, y, c) = edit_detail::sampleTap(in.channel(c), W, tap);
                }
            }
        },
        cancel);
    return out;
}

}  // namespace mg

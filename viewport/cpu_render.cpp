#include "viewport/cpu_render.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

const char* comparisonModeName(ComparisonMode mode) {
    switch (mode) {
        case ComparisonMode::Off:
            return "off";
        case ComparisonMode::Split:
            return "split";
        case ComparisonMode::SideBySide:
            return "side_by_side";
    }
    return "?";
}

ComparisonMode comparisonModeFromName(const std::string& name) {
    for (ComparisonMode m :
         {ComparisonMode::Off, ComparisonMode::Split, ComparisonMode::SideBySide})
        if (name == comparisonModeName(m)) return m;
    throw Error("unknown comparison mode '" + name + "' (off, split, side_by_side)");
}

void setCameraDirection(OrbitCamera& camera, float thetaDegrees, float phiDegrees) {
    // position − target ∝ (cos p sin yaw, sin p, cos p cos yaw) = (sinθ cosφ, cosθ, sinθ sinφ).
    camera.pitchDegrees = 90.0f - thetaDegrees;
    camera.yawDegrees = 90.0f - phiDegrees;
}

int dividerColumn(const ViewportScene& scene, int width) {
    if (scene.comparison == ComparisonMode::Split)
        return std::clamp(int(std::floor(splitColumn(scene, width))), 0, width - 1);
    if (scene.comparison == ComparisonMode::SideBySide) return width / 2;
    return -1;
}

namespace {

struct ProjectedVertex {
    glm::vec3 window;  // x, y in pixels (GL window coordinates, y up), z = NDC depth
    float invW;
    bool valid;
};

// (p1 − q) × (p2 − q): positive when q is left of p1 → p2 (counter-clockwise inside).
float edgeFunction(const glm::vec3& p1, const glm::vec3& p2, float qx, float qy) {
    return (p1.x - qx) * (p2.y - qy) - (p1.y - qy) * (p2.x - qx);
}

// Rasterises into columns [x0, x0 + w) of the image, with its own camera aspect.
void rasterizeView(const SurfaceMesh& mesh, const ViewportScene& scene, int imageWidth,
                   int imageHeight, int x0, int viewWidth, int forcedSide, const CpuShadeFn& shade,
                   Image& out, const CancelToken* cancel) {
    const float aspect = float(viewWidth) / float(imageHeight);
    const glm::mat4 viewProjection = scene.camera.projection(aspect) * scene.camera.view();
    const glm::vec3 eye = scene.camera.position();
    const size_t n = mesh.vertexCount();
    std::vector<ProjectedVertex> projected(n);
    parallelFor(0, int64_t(n), 4096, [&](int64_t a, int64_t b) {
        for (int64_t i = a; i < b; ++i) {
            const glm::vec4 clip = viewProjection * glm::vec4(mesh.positions[size_t(i)], 1.0f);
            ProjectedVertex& p = projected[size_t(i)];
            p.valid = clip.w > 1e-6f;
            p.invW = p.valid ? 1.0f / clip.w : 0.0f;
            const glm::vec3 ndc = glm::vec3(clip) * p.invW;
            p.window = {float(x0) + (ndc.x * 0.5f + 0.5f) * float(viewWidth),
                        (ndc.y * 0.5f + 0.5f) * float(imageHeight), ndc.z};
        }
    });

    const float split = scene.comparison == ComparisonMode::Split
                            ? splitColumn(scene, imageWidth)
                            : std::numeric_limits<float>::infinity();
    const size_t triangles = mesh.triangleCount();
    constexpr int kBand = 16;
    const int bands = (imageHeight + kBand - 1) / kBand;
    parallelFor(
        0, bands, 1,
        [&](int64_t b0, int64_t b1) {
            std::vector<float> depth;
            std::vector<int32_t> hit;
            std::vector<glm::vec3> bary;
            for (int64_t band = b0; band < b1; ++band) {
                // Rows in GL window coordinates (y up) of this band.
                const int gy0 = int(band) * kBand, gy1 = std::min(imageHeight, gy0 + kBand);
                const size_t cells = size_t(gy1 - gy0) * size_t(viewWidth);
                depth.assign(cells, std::numeric_limits<float>::infinity());
                hit.assign(cells, -1);
                bary.assign(cells, glm::vec3(0.0f));
                for (size_t t = 0; t < triangles; ++t) {
                    const uint32_t* idx = mesh.indices.data() + 3 * t;
                    const ProjectedVertex& a = projected[idx[0]];
                    const ProjectedVertex& b = projected[idx[1]];
                    const ProjectedVertex& c = projected[idx[2]];
                    if (!a.valid || !b.valid || !c.valid) continue;
                    const float minY = std::min({a.window.y, b.window.y, c.window.y});
                    const float maxY = std::max({a.window.y, b.window.y, c.window.y});
                    if (maxY < float(gy0) + 0.5f - 1.0f || minY > float(gy1)) continue;
                    const float area = (b.window.x - a.window.x) * (c.window.y - a.window.y) -
                                       (b.window.y - a.window.y) * (c.window.x - a.window.x);
                    if (area == 0.0f) continue;
                    const float minX = std::min({a.window.x, b.window.x, c.window.x});
                    const float maxX = std::max({a.window.x, b.window.x, c.window.x});
                    const int px0 = std::max(x0, int(std::ceil(minX - 0.5f)));
                    const int px1 = std::min(x0 + viewWidth - 1, int(std::floor(maxX - 0.5f)));
                    const int py0 = std::max(gy0, int(std::ceil(minY - 0.5f)));
                    const int py1 = std::min(gy1 - 1, int(std::floor(maxY - 0.5f)));
                    for (int py = py0; py <= py1; ++py)
                        for (int px = px0; px <= px1; ++px) {
                            const float qx = float(px) + 0.5f, qy = float(py) + 0.5f;
                            // Edge functions, normalised by the signed area (either winding).
                            // Each edge's function is computed the same way (up to sign) by the
                            // two triangles sharing it, so no pixel centre falls between them.
                            const float e0 = edgeFunction(b.window, c.window, qx, qy);
                            const float e1 = edgeFunction(c.window, a.window, qx, qy);
                            const float e2 = edgeFunction(a.window, b.window, qx, qy);
                            if (area > 0.0f ? (e0 < 0.0f || e1 < 0.0f || e2 < 0.0f)
                                            : (e0 > 0.0f || e1 > 0.0f || e2 > 0.0f))
                                continue;
                            const float sum = e0 + e1 + e2;
                            if (sum == 0.0f) continue;
                            const float l0 = e0 / sum, l1 = e1 / sum, l2 = e2 / sum;
                            const float z = l0 * a.window.z + l1 * b.window.z + l2 * c.window.z;
                            if (z < -1.0f || z > 1.0f) continue;
                            const size_t cell = size_t(py - gy0) * viewWidth + size_t(px - x0);
                            if (!(z < depth[cell])) continue;
                            depth[cell] = z;
                            hit[cell] = int32_t(t);
                            // Perspective-correct barycentrics; the sign of `area` says which face.
                            glm::vec3 w(l0 * a.invW, l1 * b.invW, l2 * c.invW);
                            w /= (w.x + w.y + w.z);
                            bary[cell] = area > 0.0f ? w : -w;
                        }
                }
                // Shade the band's visible points.
                for (int py = gy0; py < gy1; ++py)
                    for (int px = x0; px < x0 + viewWidth; ++px) {
                        const size_t cell = size_t(py - gy0) * viewWidth + size_t(px - x0);
                        const int imageRow = imageHeight - 1 - py;
                        glm::vec3 colour = scene.background;
                        if (hit[cell] >= 0) {
                            const uint32_t* idx = mesh.indices.data() + 3 * size_t(hit[cell]);
                            glm::vec3 w = bary[cell];
                            const bool frontFacing = w.x + w.y + w.z > 0.0f;
                            if (!frontFacing) w = -w;
                            auto lerp3 = [&](const std::vector<glm::vec3>& attr) {
                                return w.x * attr[idx[0]] + w.y * attr[idx[1]] + w.z * attr[idx[2]];
                            };
                            // The GLSL main(): rebuild an orthonormal frame, T along +u.
                            glm::vec3 N = glm::normalize(lerp3(mesh.normals));
                            if (!frontFacing) N = -N;
                            const glm::vec3 tangent = lerp3(mesh.tangents);
                            const glm::vec3 T = glm::normalize(tangent - N * glm::dot(N, tangent));
                            glm::vec3 B = glm::cross(N, T);
                            if (glm::dot(B, lerp3(mesh.bitangents)) < 0.0f) B = -B;
                            SurfacePoint point;
                            point.position = lerp3(mesh.positions);
                            point.tangent = T;
                            point.bitangent = B;
                            point.normal = N;
                            point.uv = (w.x * mesh.uvs[idx[0]] + w.y * mesh.uvs[idx[1]] +
                                        w.z * mesh.uvs[idx[2]]) *
                                       scene.tiling;
                            const bool reference =
                                forcedSide >= 0 ? forcedSide == 1 : float(px) + 0.5f >= split;
                            colour = shade(point, eye, reference);
                        }
                        for (int ch = 0; ch < 3; ++ch) out.at(px, imageRow, ch) = colour[ch];
                    }
            }
        },
        cancel);
}

}  // namespace

Image renderMeshCpu(const SurfaceMesh& mesh, const ViewportScene& scene, int width, int height,
                    const CpuShadeFn& shade, const CancelToken* cancel) {
    if (width <= 0 || height <= 0) throw Error("CPU render: image size must be positive");
    Image image(width, height, {"r", "g", "b"});
    if (scene.comparison == ComparisonMode::SideBySide) {
        const int left = width / 2;
        if (left > 0) rasterizeView(mesh, scene, width, height, 0, left, 0, shade, image, cancel);
        rasterizeView(mesh, scene, width, height, left, width - left, 1, shade, image, cancel);
    } else {
        rasterizeView(mesh, scene, width, height, 0, width,
                      scene.comparison == ComparisonMode::Off ? 0 : -1, shade, image, cancel);
    }
    return image;
}

Image displayCpu(const Image& linear, const ViewportScene& scene, const OcioDisplay& ocio) {
    const int w = linear.width(), h = linear.height();
    std::vector<float> rgb(linear.pixelCount() * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::vec3 c =
                applyToneMap({linear.at(x, y, 0), linear.at(x, y, 1), linear.at(x, y, 2)},
                             scene.toneMap, scene.exposure);
            for (int k = 0; k < 3; ++k) rgb[(size_t(y) * w + x) * 3 + k] = c[k];
        }
    const std::string display =
        scene.ocioDisplay.empty() ? ocio.defaultDisplay() : scene.ocioDisplay;
    const std::string view = scene.ocioView.empty() ? ocio.defaultView(display) : scene.ocioView;
    ocio.applyCpu(display, view, rgb.data(), linear.pixelCount());
    const int divider = dividerColumn(scene, w);
    Image out(w, h, {"R", "G", "B"});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < 3; ++k)
                out.at(x, y, k) = x == divider
                                      ? kDividerValue
                                      : std::clamp(rgb[(size_t(y) * w + x) * 3 + k], 0.0f, 1.0f);
    return out;
}

CpuShadeFn heightfieldShadeFn(std::shared_ptr<const HeightfieldTexture> texture,
                              const HeightfieldLook& look, const LightSettings& light) {
    return [texture, look, light](const SurfacePoint& p, const glm::vec3& eye, bool) {
        return shadeHeightfield(*texture, look, light, p, eye);
    };
}

CpuShadeFn btfShadeFn(std::shared_ptr<const BtfShadingModel> model,
                      std::shared_ptr<const BtfReference> reference, const LightSettings& light) {
    return [model, reference, light](const SurfacePoint& p, const glm::vec3& eye, bool ref) {
        return shadeBtf(*model, reference.get(), ref && reference, light, p, eye);
    };
}

}  // namespace mg

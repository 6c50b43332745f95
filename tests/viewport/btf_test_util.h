#pragma once
// Known BTFs for the viewport's BTF tests (CPU and GPU suites).
#include <cmath>
#include <memory>

#include "nodes/btf/acquire.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/btf/btf_data.h"
#include "viewport/cpu_render.h"

namespace mg::test {

// A view-independent BTF made of constant blocks of `block`² texels: every pixel well inside a
// block shows exactly the stored value for the light, whatever the view interpolation does.
inline std::shared_ptr<BtfData> blockBtf(int blocks, int block, const AngularSampling& sampling) {
    const int size = blocks * block;
    auto btf = std::make_shared<BtfData>(size, size, sampling, sampling);
    const int n = int(sampling.directions.size());
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const int bx = x / block, by = y / block;
            for (int l = 0; l < n; ++l) {
                const float cosL = sampling.directions[size_t(l)].z;
                const glm::vec3 c(0.05f + 0.1f * float((bx + 2 * by) % 5) * cosL,
                                  0.08f + 0.05f * float((3 * bx + by + l) % 7),
                                  0.3f * cosL + 0.02f * float(l % 4));
                for (int v = 0; v < n; ++v) btf->set(x, y, l, v, c);
            }
        }
    return btf;
}

// A tileable relief (heights in texels).
inline Image sineHeight(int size, float amplitude) {
    Image image = Image::single(size, size);
    const float k = 2.0f * 3.14159265f / float(size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            image.at(x, y) = amplitude * (std::sin(k * x) * std::cos(2.0f * k * y) +
                                          0.5f * std::sin(3.0f * k * float(x + y)));
    return image;
}

// A view-dependent BTF with shadows, masking and a GGX lobe, from synthetic acquisition.
inline std::shared_ptr<BtfData> acquiredBtf(int size, const AngularSampling& sampling,
                                            float amplitude = 1.5f) {
    const Image height = sineHeight(size, amplitude);
    Image albedo(size, size, {"R", "G", "B"});
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            albedo.at(x, y, 0) = 0.35f + 0.3f * float((x / 3 + y / 2) % 3) / 2.0f;
            albedo.at(x, y, 1) = 0.25f;
            albedo.at(x, y, 2) = 0.15f + 0.1f * float(x % 2);
        }
    AcquireParams p;
    p.brdf.roughness = 0.35f;
    p.brdf.specular = 0.06f;
    return std::make_shared<BtfData>(acquireBtf(height, &albedo, p, sampling, sampling));
}

// A camera looking straight down at the plane from far away with a narrow field of view.
inline ViewportScene topDownScene() {
    ViewportScene scene;
    scene.camera.target = {0.0f, 0.0f, 0.0f};
    setCameraDirection(scene.camera, 0.0f, 90.0f);
    scene.camera.fovYDegrees = 4.0f;
    scene.camera.distance = 1.02f / std::tan(2.0f * 3.14159265f / 180.0f);
    scene.background = glm::vec3(0.0f);
    scene.toneMap = ToneMap::None;
    scene.samples = 1;
    scene.light.intensity = 1.0f;
    scene.light.ambient = 0.0f;
    return scene;
}

inline LightSettings lightFrom(const glm::vec3& dir, LightSettings light) {
    const glm::dvec2 tp = directionToDegrees(dir);
    light.thetaDegrees = float(tp.x);
    light.phiDegrees = float(tp.y);
    return light;
}

}  // namespace mg::test

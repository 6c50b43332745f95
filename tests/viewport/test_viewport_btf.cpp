// BTF shading without GL: the direction lookup tables, the raw and PCA shading models (against
// the stored values and nodes/btf's BtfInterpolator), synthesized views, the CPU renderer on
// the plane, the comparison reference, and thread-count determinism.
#include <QtTest>
#include <cmath>
#include <random>
#include <thread>

#include "btf_test_util.h"
#include "graph/parallel.h"
#include "nodes/synthesis/synthesized_btf.h"
#include "viewport/subdivision.h"

using namespace mg;
using namespace mg::test;

namespace {

std::vector<float> denseWeights(const DirectionWeights& w, int n) {
    std::vector<float> dense(size_t(n), 0.0f);
    for (int k = 0; k < 3; ++k) dense[size_t(w.index[k])] += w.weight[k];
    return dense;
}

glm::vec3 randomHemisphere(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const float z = u(rng), phi = 6.2831853f * u(rng);
    const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
}

// The expected pixel of a top-down plane render: bilinear over the four texels around `uv`
// of the BtfInterpolator's value (independent implementation in nodes/btf).
glm::vec3 interpolatorReference(const BtfInterpolator& interp, int w, int h, glm::vec2 uv,
                                const glm::vec3& wi, const glm::vec3& wo) {
    const float x = uv.x * float(w) - 0.5f, y = uv.y * float(h) - 0.5f;
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    const float tx = x - float(x0), ty = y - float(y0);
    return (1 - tx) * (1 - ty) * interp.sample(x0, y0, wi, wo) +
           tx * (1 - ty) * interp.sample(x0 + 1, y0, wi, wo) +
           (1 - tx) * ty * interp.sample(x0, y0 + 1, wi, wo) +
           tx * ty * interp.sample(x0 + 1, y0 + 1, wi, wo);
}

}  // namespace

class TestViewportBtf : public QObject {
    Q_OBJECT

private slots:
    void lookupIsExactAtSampledDirections_data() {
        QTest::addColumn<QString>("sampling");
        QTest::newRow("bonn81") << "bonn81";
        QTest::newRow("small") << "small";
    }
    void lookupIsExactAtSampledDirections() {
        QFETCH(QString, sampling);
        const AngularSampling s = samplingByName(sampling.toStdString());
        const DirectionLookup lookup(s);
        for (int i = 0; i < int(s.directions.size()); ++i) {
            const std::vector<float> w =
                denseWeights(lookup.weights(s.directions[size_t(i)]), int(s.directions.size()));
            QVERIFY2(std::abs(w[size_t(i)] - 1.0f) < 1e-4f,
                     qPrintable(QString("direction %1: weight %2").arg(i).arg(w[size_t(i)])));
        }
    }

    void lookupAgreesWithTheTriangulation() {
        // Inside the hull both are barycentric coordinates in the same Delaunay triangles; the
        // lookup only differs in cells that straddle a triangle edge (clamped weights).
        const AngularSampling s = bonn81Sampling();
        const DirectionLookup lookup(s);
        const HemisphereTriangulation tri(s);
        std::mt19937 rng(5);
        int close = 0, total = 0;
        float worst = 0.0f;
        for (int i = 0; i < 4000; ++i) {
            const glm::vec3 d = randomHemisphere(rng);
            const auto a = denseWeights(lookup.weights(d), 81);
            const auto b = denseWeights(tri.weights(d), 81);
            float l1 = 0.0f;
            for (int k = 0; k < 81; ++k) l1 += std::abs(a[size_t(k)] - b[size_t(k)]);
            close += l1 < 1e-3f;
            worst = std::max(worst, l1);
            ++total;
        }
        QVERIFY2(close >= total * 97 / 100, qPrintable(QString("%1 of %2").arg(close).arg(total)));
        QVERIFY2(worst < 0.15f, qPrintable(QString("worst L1 %1").arg(worst)));
    }

    void ambientColumnIntegratesTheLightHemisphere() {
        // A flat Lambertian of albedo ρ stores ρ/π cosθ_l: ∫ value dω_l = ρ for every view.
        const AngularSampling s = bonn81Sampling();
        auto btf = std::make_shared<BtfData>(2, 2, s, s);
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x)
                for (int l = 0; l < 81; ++l)
                    for (int v = 0; v < 81; ++v)
                        btf->set(
                            x, y, l, v,
                            glm::vec3(0.6f, 0.3f, 0.1f) / 3.14159265f * s.directions[size_t(l)].z);
        const auto model = buildBtfShadingModel(*btf);
        double omegaSum = 0.0;
        for (float o : model->lights.solidAngles()) omegaSum += o;
        QVERIFY(std::abs(omegaSum - 2.0 * 3.14159265) < 1e-4);
        // Beyond the outermost ring (75°) the interpolation holds the ring's values up to the
        // horizon, so the integral overshoots ∫cos/π = 1 by ≈ 5 %.
        for (int v = 0; v < 81; ++v) {
            const size_t pair = size_t(v) * 82 + 81;
            const float red = float(model->raw[pair * 3]);
            QVERIFY2(red > 0.6f && red < 0.6f * 1.07f, qPrintable(QString::number(red)));
        }
        // A value constant over the lights integrates to exactly 2π times it.
        auto flat = std::make_shared<BtfData>(1, 1, s, smallSampling());
        for (int l = 0; l < 81; ++l)
            for (int v = 0; v < 13; ++v) flat->set(0, 0, l, v, glm::vec3(0.1f, 0.2f, 0.05f));
        const auto flatModel = buildBtfShadingModel(*flat);
        for (int v = 0; v < 13; ++v) {
            const size_t pair = size_t(v) * 82 + 81;
            QVERIFY(std::abs(float(flatModel->raw[pair * 3 + 1]) - 0.2f * 6.2831853f) < 2e-3f);
        }
    }

    void rawModelReproducesStoredValues() {
        const AngularSampling s = smallSampling();
        auto btf = acquiredBtf(8, s);
        const auto model = buildBtfShadingModel(*btf);
        QCOMPARE(model->storage, BtfShadingModel::Storage::Raw);
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                const glm::vec2 uv((x + 0.5f) / 8.0f, (y + 0.5f) / 8.0f);
                const BtfTexelBlend blend = btfTexelBlend(*model, uv);
                for (int l = 0; l < 13; l += 3)
                    for (int v = 0; v < 13; v += 4) {
                        const glm::vec3 got = evaluateBtfModel(
                            *model, blend, model->lights.weights(s.directions[size_t(l)]),
                            model->views.weights(s.directions[size_t(v)]), nullptr);
                        const glm::vec3 want = btf->value(x, y, l, v);
                        for (int c = 0; c < 3; ++c)
                            QVERIFY2(
                                std::abs(got[c] - want[c]) <= 1e-3f * std::abs(want[c]) + 1e-5f,
                                qPrintable(QString("texel %1,%2 l %3 v %4: %5 vs %6")
                                               .arg(x)
                                               .arg(y)
                                               .arg(l)
                                               .arg(v)
                                               .arg(got[c])
                                               .arg(want[c])));
                    }
            }
    }

    void pcaIsExactForALowRankBtf() {
        // value = a(x,y) A(l,v) + b(x,y) B(l,v): the mean plus 2 components span it.
        const AngularSampling s = smallSampling();
        auto btf = std::make_shared<BtfData>(12, 10, s, s);
        for (int y = 0; y < 10; ++y)
            for (int x = 0; x < 12; ++x)
                for (int l = 0; l < 13; ++l)
                    for (int v = 0; v < 13; ++v) {
                        const float a = 0.5f + 0.3f * std::sin(0.7f * x + 0.2f * y);
                        const float b = 0.2f * std::cos(0.4f * y - 0.3f * x);
                        const glm::vec3 A(0.2f * s.directions[size_t(l)].z, 0.1f, 0.05f * v);
                        const glm::vec3 B(0.03f * l, 0.1f * s.directions[size_t(v)].z, 0.02f);
                        btf->set(x, y, l, v, a * A + b * B);
                    }
        BtfModelOptions options;
        options.forcePca = true;
        options.components = 4;
        const auto model = buildBtfShadingModel(*btf, options);
        QCOMPARE(model->storage, BtfShadingModel::Storage::Pca);
        QVERIFY2(model->pcaRelativeRmse < 1e-3,
                 qPrintable(QString::number(model->pcaRelativeRmse)));
        double maxError = 0.0;
        for (int y = 0; y < 10; ++y)
            for (int x = 0; x < 12; ++x) {
                const BtfTexelBlend blend =
                    btfTexelBlend(*model, {(x + 0.5f) / 12.0f, (y + 0.5f) / 10.0f});
                for (int l = 0; l < 13; ++l)
                    for (int v = 0; v < 13; v += 3) {
                        const glm::vec3 got = evaluateBtfModel(
                            *model, blend, model->lights.weights(s.directions[size_t(l)]),
                            model->views.weights(s.directions[size_t(v)]), nullptr);
                        const glm::vec3 want = btf->value(x, y, l, v);
                        for (int c = 0; c < 3; ++c)
                            maxError = std::max(maxError, double(std::abs(got[c] - want[c])));
                    }
            }
        QVERIFY2(maxError < 2e-3, qPrintable(QString::number(maxError)));  // half storage
    }

    void pcaApproximatesAnAcquiredBtf() {
        // Shallow relief: albedo and a gentle shading variation, well within 16 components.
        // Deep relief (sharp cast shadows at 13 directions) needs more; the error falls
        // monotonically with the component count.
        const AngularSampling s = smallSampling();
        BtfModelOptions options;
        options.forcePca = true;
        options.components = 16;
        const double shallow =
            buildBtfShadingModel(*acquiredBtf(16, s, 0.3f), options)->pcaRelativeRmse;
        QVERIFY2(shallow < 0.05, qPrintable(QString::number(shallow)));
        auto deep = acquiredBtf(16, s, 1.5f);
        double previous = 1.0;
        for (int c : {4, 16, 32, 64}) {
            options.components = c;
            const double e = buildBtfShadingModel(*deep, options)->pcaRelativeRmse;
            qInfo("deep relief, %d components: relative rmse %.3f", c, e);
            QVERIFY(e < previous);
            previous = e;
        }
    }

    void modelIsDeterministicForAnyThreadCount() {
        const AngularSampling s = smallSampling();
        auto btf = acquiredBtf(16, s);
        BtfModelOptions options;
        options.forcePca = true;
        options.pcaSampleTexels = 200;
        setThreadCount(1);
        const auto one = buildBtfShadingModel(*btf, options);
        setThreadCount(2);
        const auto two = buildBtfShadingModel(*btf, options);
        setThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
        QVERIFY(one->basis == two->basis);
        QVERIFY(one->weights == two->weights);
        QVERIFY(one->lights.cells() == two->lights.cells());
    }

    void synthesizedViewReadsTheSourceThroughTheMap() {
        const AngularSampling s = smallSampling();
        auto source = acquiredBtf(8, s);
        auto coords = std::make_shared<CoordMap>(6, 5, 8, 8);
        for (int y = 0; y < 5; ++y)
            for (int x = 0; x < 6; ++x) {
                coords->u(x, y) = float((3 * x + y) % 8);
                coords->v(x, y) = float((x + 5 * y) % 8);
            }
        const SynthesizedBtf view(coords, source);
        const auto model = buildBtfShadingModel(view);
        QCOMPARE(model->width, 6);
        QCOMPARE(model->height, 5);
        QCOMPARE(int(model->sourceTexel.size()), 30);
        for (int y = 0; y < 5; ++y)
            for (int x = 0; x < 6; ++x) {
                const BtfTexelBlend blend =
                    btfTexelBlend(*model, {(x + 0.5f) / 6.0f, (y + 0.5f) / 5.0f});
                const glm::vec3 got =
                    evaluateBtfModel(*model, blend, model->lights.weights(s.directions[4]),
                                     model->views.weights(s.directions[7]), nullptr);
                const glm::vec3 want = view.value(x, y, 4, 7);
                QVERIFY(glm::length(got - want) <= 1e-3f * glm::length(want) + 1e-5f);
            }
        // The comparison average counts source texels as often as the view shows them.
        double sum = 0.0;
        for (int y = 0; y < 5; ++y)
            for (int x = 0; x < 6; ++x) sum += view.value(x, y, 4, 7).r;
        const float average = model->average[(size_t(7) * 14 + 4) * 3];
        QVERIFY(std::abs(average - float(sum / 30.0)) < 1e-3f);
    }

    void cpuPlaneRenderShowsStoredValues() {
        // View-independent blocks: a pixel whose bilinear texels lie in one block shows exactly
        // the stored value under a light at a sampled direction (E = 1, no ambient).
        const AngularSampling s = smallSampling();
        auto btf = blockBtf(4, 4, s);
        const auto model = buildBtfShadingModel(*btf);
        const SurfaceMesh plane = makePreviewMesh(MeshKind::Plane);
        ViewportScene scene = topDownScene();
        const int size = 64;
        for (int l : {0, 3, 9}) {
            scene.light = lightFrom(s.directions[size_t(l)], scene.light);
            const Image image =
                renderMeshCpu(plane, scene, size, size, btfShadeFn(model, nullptr, scene.light));
            int checked = 0;
            for (int py = 0; py < size; ++py)
                for (int px = 0; px < size; ++px) {
                    const float ndcX = (px + 0.5f) / size * 2 - 1,
                                ndcY = 1 - (py + 0.5f) / size * 2;
                    const float k = scene.camera.distance * std::tan(2.0f * 3.14159265f / 180.0f);
                    const glm::vec2 uv((ndcX * k + 1) / 2, (-ndcY * k + 1) / 2);
                    const float tx = uv.x * 16 - 0.5f, ty = uv.y * 16 - 0.5f;
                    const int x0 = int(std::floor(tx)), y0 = int(std::floor(ty));
                    if (x0 < 0 || y0 < 0 || x0 + 1 > 15 || y0 + 1 > 15) continue;
                    if (x0 / 4 != (x0 + 1) / 4 || y0 / 4 != (y0 + 1) / 4) continue;
                    const glm::vec3 want = btf->value(x0, y0, l, 0);
                    for (int c = 0; c < 3; ++c)
                        QVERIFY2(std::abs(image.at(px, py, c) - want[c]) < 1e-3f * want[c] + 1e-5f,
                                 qPrintable(QString("light %1 pixel %2,%3 ch %4: %5 vs %6")
                                                .arg(l)
                                                .arg(px)
                                                .arg(py)
                                                .arg(c)
                                                .arg(image.at(px, py, c))
                                                .arg(want[c])));
                    ++checked;
                }
            QVERIFY2(checked > size * size / 4, qPrintable(QString::number(checked)));
        }
    }

    void cpuPlaneRenderMatchesTheInterpolator() {
        // A view-dependent acquired BTF: each pixel against BtfInterpolator::sample (nodes/btf)
        // at the pixel's own light and view directions, blended over the four texels.
        const AngularSampling s = smallSampling();
        auto btf = acquiredBtf(16, s);
        const BtfInterpolator interp(*btf);
        const auto model = buildBtfShadingModel(*btf);
        const SurfaceMesh plane = makePreviewMesh(MeshKind::Plane);
        ViewportScene scene = topDownScene();
        setCameraDirection(scene.camera, 35.0f, 70.0f);
        scene.camera.fovYDegrees = 30.0f;
        scene.camera.distance = 4.0f;
        scene.light.thetaDegrees = 40.0f;
        scene.light.phiDegrees = 200.0f;
        const int w = 48, h = 40;
        const Image image =
            renderMeshCpu(plane, scene, w, h, btfShadeFn(model, nullptr, scene.light));
        const glm::mat4 inv =
            glm::inverse(scene.camera.projection(float(w) / h) * scene.camera.view());
        const glm::vec3 eye = scene.camera.position();
        const glm::vec3 L = lightDirection(scene.light);
        const glm::vec3 wi(L.x, L.z, L.y);
        int compared = 0, close = 0;
        for (int py = 0; py < h; ++py)
            for (int px = 0; px < w; ++px) {
                const glm::vec4 far =
                    inv * glm::vec4((px + 0.5f) / w * 2 - 1, 1 - (py + 0.5f) / h * 2, 1, 1);
                const glm::vec3 dir = glm::normalize(glm::vec3(far) / far.w - eye);
                const float t = -eye.y / dir.y;
                const glm::vec3 p = eye + t * dir;
                if (std::abs(p.x) > 0.97f || std::abs(p.z) > 0.97f) continue;
                const glm::vec3 V = glm::normalize(eye - p);
                const glm::vec3 want = interpolatorReference(
                    interp, 16, 16, {(p.x + 1) / 2, (p.z + 1) / 2}, wi, {V.x, V.z, V.y});
                ++compared;
                bool ok = true;
                for (int c = 0; c < 3; ++c)
                    ok &= std::abs(image.at(px, py, c) - want[c]) <= 0.01f * want[c] + 2e-4f;
                close += ok;
            }
        QVERIFY(compared > w * h / 3);
        QVERIFY2(close >= compared * 98 / 100,
                 qPrintable(QString("%1 of %2").arg(close).arg(compared)));
    }

    void referenceSideIsTheAverageBrdfWithNormalMapping() {
        // With a flat reference heightfield, the reference side shows the texel-average of the
        // BTF: on the plane top-down, the mean of the stored values.
        const AngularSampling s = smallSampling();
        auto btf = blockBtf(4, 4, s);
        const auto model = buildBtfShadingModel(*btf);
        auto reference = std::make_shared<BtfReference>();
        ViewportScene scene = topDownScene();
        scene.comparison = ComparisonMode::SideBySide;
        scene.light = lightFrom(s.directions[5], scene.light);
        const Image image = renderMeshCpu(makePreviewMesh(MeshKind::Plane), scene, 64, 32,
                                          btfShadeFn(model, reference, scene.light));
        glm::dvec3 mean(0.0);
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) mean += glm::dvec3(btf->value(x, y, 5, 0));
        mean /= 256.0;
        const glm::vec3 right(image.at(48, 16, 0), image.at(48, 16, 1), image.at(48, 16, 2));
        for (int c = 0; c < 3; ++c) QVERIFY(std::abs(right[c] - float(mean[c])) < 2e-3f);
        // Split: left of the divider the BTF itself, right of it the reference.
        scene.comparison = ComparisonMode::Split;
        const Image split = renderMeshCpu(makePreviewMesh(MeshKind::Plane), scene, 64, 32,
                                          btfShadeFn(model, reference, scene.light));
        scene.comparison = ComparisonMode::Off;
        const Image plain = renderMeshCpu(makePreviewMesh(MeshKind::Plane), scene, 64, 32,
                                          btfShadeFn(model, reference, scene.light));
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 64; ++x)
                for (int c = 0; c < 3; ++c) {
                    if (x < 32)
                        QCOMPARE(split.at(x, y, c), plain.at(x, y, c));
                    else if (std::abs(x - 40) < 6 && std::abs(y - 16) < 8)
                        QVERIFY(std::abs(split.at(x, y, c) - float(mean[c])) < 2e-3f);
                }
    }

    void referenceMatchesALambertianBtfOfTheSameRelief() {
        // A Lambertian relief without shadows, albedo constant: its BTF is exactly "a BRDF +
        // normal mapping" (up to parallax), so both sides must agree — which checks that the
        // reference's normals turn the same way as the BTF's tangent frame.
        const AngularSampling s = bonn81Sampling();
        const Image height = sineHeight(32, 0.8f);
        AcquireParams p;
        p.brdf.model = BrdfModel::Lambert;
        p.shadows = false;
        p.albedo = glm::vec3(0.6f);
        const auto model = buildBtfShadingModel(acquireBtf(height, nullptr, p, s, s));
        auto reference = std::make_shared<BtfReference>();
        reference->height = makeHeightfieldTexture(&height);
        ViewportScene scene = topDownScene();
        setCameraDirection(scene.camera, 20.0f, 30.0f);
        scene.light.thetaDegrees = 50.0f;
        scene.light.phiDegrees = 60.0f;
        const SurfaceMesh plane = makePreviewMesh(MeshKind::Plane);
        scene.comparison = ComparisonMode::Off;
        const Image btfSide =
            renderMeshCpu(plane, scene, 48, 48, btfShadeFn(model, reference, scene.light));
        scene.comparison = ComparisonMode::SideBySide;
        const Image both =
            renderMeshCpu(plane, scene, 96, 48, btfShadeFn(model, reference, scene.light));
        double diff = 0.0, sum = 0.0, contrast = 0.0;
        for (int y = 8; y < 40; ++y)
            for (int x = 8; x < 40; ++x) {
                const float a = btfSide.at(x, y, 1), b = both.at(48 + x, y, 1);
                diff += std::abs(a - b);
                sum += a;
                contrast += std::abs(a - btfSide.at(x + 1, y, 1));
            }
        qInfo("reference vs Lambertian BTF: mean relative difference %.3f (contrast %.3f)",
              diff / sum, contrast / sum);
        QVERIFY(contrast / sum > 0.02);  // the relief shows
        // (Correct frame: 0.045, from parallax and resampling; a y-flipped normal map: 0.21.)
        QVERIFY2(diff / sum < 0.08, qPrintable(QString::number(diff / sum)));
    }

    void cpuRenderIsDeterministic() {
        const AngularSampling s = smallSampling();
        const auto model = buildBtfShadingModel(*acquiredBtf(8, s));
        const SurfaceMesh sphere = makePreviewMesh(MeshKind::Sphere);
        ViewportScene scene;
        scene.camera.frameSphere({0, 0, 0}, 1.0f, 1.0f);
        setThreadCount(1);
        const Image a =
            renderMeshCpu(sphere, scene, 40, 40, btfShadeFn(model, nullptr, scene.light));
        setThreadCount(2);
        const Image b =
            renderMeshCpu(sphere, scene, 40, 40, btfShadeFn(model, nullptr, scene.light));
        setThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
        QVERIFY(a.pixels() == b.pixels());
    }
};

QTEST_APPLESS_MAIN(TestViewportBtf)
#include "test_viewport_btf.moc"

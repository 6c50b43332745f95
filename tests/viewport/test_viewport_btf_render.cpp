// The GPU BTF material under xvfb-run: a known BTF on the plane at sampled directions shows
// the stored ABRDF values; the GPU agrees with the CPU renderer (raw, PCA, synthesized views,
// every mesh, both comparison layouts); frame time at 720p with a 256² BTF at 81 × 81
// directions; the documentation screenshots (written to $MG_DOCS_IMAGES when set).
#include <QDir>
#include <QtTest>
#include <chrono>
#include <cmath>

#include "btf_test_util.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/perlin.h"
#include "nodes/procedural/sites.h"
#include "nodes/synthesis/synthesized_btf.h"
#include "viewport/btf_material.h"
#include "viewport/offscreen.h"
#include "viewport/subdivision.h"

using namespace mg;
using namespace mg::test;

namespace {

struct Difference {
    double meanAbs = 0.0, meanValue = 0.0;
    int mismatched = 0, pixels = 0;
};

// Per pixel: mismatched when any channel differs by more than 1 % + 1e-3.
Difference compare(const Image& a, const Image& b) {
    Difference d;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            bool bad = false;
            for (int c = 0; c < 3; ++c) {
                const float va = a.at(x, y, c), vb = b.at(x, y, c);
                d.meanAbs += std::abs(va - vb);
                d.meanValue += std::abs(vb);
                bad |= std::abs(va - vb) > 0.01f * std::abs(vb) + 1e-3f;
            }
            d.mismatched += bad;
            ++d.pixels;
        }
    d.meanAbs /= 3.0 * d.pixels;
    d.meanValue /= 3.0 * d.pixels;
    return d;
}

// A leather-like heightfield: Voronoi cracks between short polyline sites plus fBm grain.
Image leatherHeightfield(int size) {
    PolylineSiteParams siteParams;
    siteParams.count = 140;
    siteParams.length = 0.04f;
    const SiteSet sites = generatePolylineSites(siteParams, nullptr, 7);
    CrackParams crack;
    crack.resolution = size;
    crack.crackWidth = 0.16f;
    crack.depth = 2.0f;
    crack.bulge = 1.0f;
    CrackMaps maps = computeVoronoiCracks(sites, crack);
    FractalParams grain;
    grain.octaves = 4;
    const Image noise = fractalNoiseImage(size, size, 24, grain, 11);
    Image height = Image::single(size, size);
    for (size_t i = 0; i < height.pixelCount(); ++i)
        height.pixels()[i] = maps.height.pixels()[i] + 0.3f * noise.pixels()[i];
    return height;
}

}  // namespace

class TestViewportBtfRender : public QObject {
    Q_OBJECT
    std::unique_ptr<OffscreenRenderer> offscreen;

    Image renderGpu(const SurfaceMesh& mesh, std::shared_ptr<const BtfShadingModel> model,
                    std::shared_ptr<const BtfReference> reference, const ViewportScene& scene,
                    int w, int h) {
        auto material = std::make_shared<BtfMaterial>();
        material->setModel(std::move(model));
        material->setReference(std::move(reference));
        offscreen->renderer().setMesh(std::make_shared<const SurfaceMesh>(mesh));
        offscreen->renderer().setMaterial(material);
        offscreen->renderer().setScene(scene);
        return offscreen->renderLinear(w, h);
    }

private slots:
    void initTestCase() {
        offscreen = std::make_unique<OffscreenRenderer>();
        qInfo("GL renderer: %s", offscreen->glRendererName().c_str());
    }
    void cleanupTestCase() { offscreen.reset(); }

    void planeAtSampledDirectionsShowsStoredValues() {
        const AngularSampling s = smallSampling();
        auto btf = blockBtf(4, 4, s);
        const auto model = buildBtfShadingModel(*btf);
        const SurfaceMesh plane = makePreviewMesh(MeshKind::Plane);
        ViewportScene scene = topDownScene();
        const int size = 64;
        for (int l : {0, 2, 7, 12}) {
            scene.light = lightFrom(s.directions[size_t(l)], scene.light);
            const Image image = renderGpu(plane, model, nullptr, scene, size, size);
            const float k = scene.camera.distance * std::tan(2.0f * 3.14159265f / 180.0f);
            int checked = 0;
            for (int py = 0; py < size; ++py)
                for (int px = 0; px < size; ++px) {
                    const float ndcX = (px + 0.5f) / size * 2 - 1,
                                ndcY = 1 - (py + 0.5f) / size * 2;
                    const glm::vec2 uv((ndcX * k + 1) / 2, (-ndcY * k + 1) / 2);
                    const float tx = uv.x * 16 - 0.5f, ty = uv.y * 16 - 0.5f;
                    const int x0 = int(std::floor(tx)), y0 = int(std::floor(ty));
                    if (x0 < 0 || y0 < 0 || x0 + 1 > 15 || y0 + 1 > 15) continue;
                    if (x0 / 4 != (x0 + 1) / 4 || y0 / 4 != (y0 + 1) / 4) continue;
                    const glm::vec3 want = btf->value(x0, y0, l, 0);
                    for (int c = 0; c < 3; ++c)  // RGBA16F target: 11-bit mantissa
                        QVERIFY2(std::abs(image.at(px, py, c) - want[c]) < 2e-3f * want[c] + 1e-5f,
                                 qPrintable(QString("light %1 pixel %2,%3 ch %4: %5 vs %6")
                                                .arg(l)
                                                .arg(px)
                                                .arg(py)
                                                .arg(c)
                                                .arg(image.at(px, py, c))
                                                .arg(want[c])));
                    ++checked;
                }
            QVERIFY(checked > size * size / 4);
        }
    }

    void gpuMatchesCpu_data() {
        QTest::addColumn<QString>("mesh");
        QTest::addColumn<bool>("pca");
        QTest::addColumn<bool>("synthesized");
        QTest::addColumn<int>("comparison");
        QTest::newRow("plane raw") << "plane" << false << false << 0;
        QTest::newRow("sphere raw") << "sphere" << false << false << 0;
        QTest::newRow("sphere pca") << "sphere" << true << false << 0;
        QTest::newRow("rounded cube synthesized view") << "rounded_cube" << false << true << 0;
        QTest::newRow("cylinder pca synthesized") << "cylinder" << true << true << 0;
        QTest::newRow("sphere split") << "sphere" << false << false << 1;
        QTest::newRow("plane side by side") << "plane" << true << false << 2;
    }
    void gpuMatchesCpu() {
        QFETCH(QString, mesh);
        QFETCH(bool, pca);
        QFETCH(bool, synthesized);
        QFETCH(int, comparison);
        const AngularSampling s = smallSampling();
        std::shared_ptr<const Btf> btf = acquiredBtf(16, s);
        if (synthesized) {
            auto coords = std::make_shared<CoordMap>(20, 12, 16, 16);
            for (int y = 0; y < 12; ++y)
                for (int x = 0; x < 20; ++x) {
                    coords->u(x, y) = float((x * 7 + y * 3) % 16);
                    coords->v(x, y) = float((x + y * 5) % 16);
                }
            btf = std::make_shared<SynthesizedBtf>(coords, btf);
        }
        BtfModelOptions options;
        options.forcePca = pca;
        const auto model = buildBtfShadingModel(*btf, options);
        auto reference = std::make_shared<BtfReference>();
        const Image height = sineHeight(16, 1.5f);
        reference->height = makeHeightfieldTexture(&height);
        const SurfaceMesh surface = makePreviewMesh(meshKindFromName(mesh.toStdString()));
        ViewportScene scene;
        scene.samples = 1;
        scene.tiling = 2.0f;
        scene.light.thetaDegrees = 50.0f;
        scene.light.phiDegrees = 120.0f;
        scene.comparison = ComparisonMode(comparison);
        scene.splitPosition = 0.45f;
        const int w = 96, h = 64;
        glm::vec3 centre;
        float radius;
        surface.boundingSphere(centre, radius);
        scene.camera.frameSphere(centre, radius, comparison == 2 ? 0.75f : 1.5f);
        const Image gpu = renderGpu(surface, model, reference, scene, w, h);
        const Image cpu =
            renderMeshCpu(surface, scene, w, h, btfShadeFn(model, reference, scene.light));
        const Difference d = compare(gpu, cpu);
        qInfo("%s: mean |gpu - cpu| %.2e (mean value %.3f), %d of %d pixels differ by > 1 %%",
              qPrintable(mesh), d.meanAbs, d.meanValue, d.mismatched, d.pixels);
        QVERIFY(d.meanValue > 0.02);  // something was drawn
        QVERIFY2(d.meanAbs < 0.004 * d.meanValue + 1e-4, qPrintable(QString::number(d.meanAbs)));
        QVERIFY2(d.mismatched <= d.pixels * 3 / 100, qPrintable(QString::number(d.mismatched)));
    }

    void displayedPicturesAgree() {
        // The whole pipeline to 8-bit: filmic tone map + OCIO sRGB view, with the split divider.
        const AngularSampling s = smallSampling();
        const auto model = buildBtfShadingModel(*acquiredBtf(16, s));
        auto reference = std::make_shared<BtfReference>();
        const SurfaceMesh sphere = makePreviewMesh(MeshKind::Sphere);
        ViewportScene scene;
        scene.samples = 1;
        scene.comparison = ComparisonMode::Split;
        scene.camera.frameSphere({0, 0, 0}, 1.0f, 1.0f);
        auto material = std::make_shared<BtfMaterial>();
        material->setModel(model);
        material->setReference(reference);
        offscreen->renderer().setMesh(std::make_shared<const SurfaceMesh>(sphere));
        offscreen->renderer().setMaterial(material);
        offscreen->renderer().setScene(scene);
        const QImage gpu = offscreen->render(64, 64);
        const Image linear =
            renderMeshCpu(sphere, scene, 64, 64, btfShadeFn(model, reference, scene.light));
        const Image cpu = displayCpu(linear, scene, *offscreen->renderer().ocio());
        double sum = 0.0;
        int large = 0;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const QRgb p = gpu.pixel(x, y);
                const int g[3] = {qRed(p), qGreen(p), qBlue(p)};
                for (int c = 0; c < 3; ++c) {
                    const double diff = std::abs(g[c] - std::lround(cpu.at(x, y, c) * 255.0));
                    sum += diff;
                    large += diff > 3;
                }
            }
        qInfo("displayed: mean difference %.3f / 255, %d channels > 3/255", sum / (64 * 64 * 3),
              large);
        QVERIFY(sum / (64 * 64 * 3) < 0.6);
        QVERIFY(large < 64 * 64 * 3 / 50);
        const QRgb divider = gpu.pixel(32, 10);
        QCOMPARE(qRed(divider), int(std::lround(kDividerValue * 255)));
    }

    void frameTime720p() {
        // 256² texels at 81 × 81 directions, PCA with the default 32 components (made
        // directly: acquiring such a BTF takes minutes), sphere of ~98k triangles.
        const AngularSampling bonn = bonn81Sampling();
        const auto model =
            makeSyntheticPcaModel(256, 256, bonn, bonn, BtfModelOptions{}.components);
        const SurfaceMesh sphere = makePreviewMesh(MeshKind::Sphere);
        for (int samples : {4, 1}) {
            ViewportScene scene;
            scene.samples = samples;
            scene.camera.frameSphere({0, 0, 0}, 1.0f, 1280.0f / 720.0f);
            scene.tiling = 2.0f;
            auto material = std::make_shared<BtfMaterial>();
            material->setModel(model);
            offscreen->renderer().setMesh(std::make_shared<const SurfaceMesh>(sphere));
            offscreen->renderer().setMaterial(material);
            offscreen->renderer().setScene(scene);
            offscreen->render(1280, 720);  // uploads, compiles
            double best = 1e30, total = 0.0;
            const int frames = 3;
            for (int i = 0; i < frames; ++i) {
                offscreen->render(1280, 720);
                const double ms = offscreen->renderer().lastFrameMilliseconds();
                best = std::min(best, ms);
                total += ms;
            }
            qInfo("viewport_btf_frame_720p (%s, %d samples, %s): best %.1f ms, mean %.1f ms",
                  offscreen->glRendererName().c_str(), samples, model->describe().c_str(), best,
                  total / frames);
        }
    }

    void renderDocumentationImages() {
        const QString dir = qEnvironmentVariable("MG_DOCS_IMAGES");
        if (dir.isEmpty()) QSKIP("set MG_DOCS_IMAGES=docs/images to write the screenshots");
        QDir().mkpath(dir);
        const int size = 128;
        const float depth = 1.0f;
        const Image height = leatherHeightfield(size);
        Image albedo(size, size, {"R", "G", "B"});
        float lo = 1e30f, hi = -1e30f;
        for (float v : height.pixels()) lo = std::min(lo, v), hi = std::max(hi, v);
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const float t = (height.at(x, y) - lo) / (hi - lo);
                albedo.at(x, y, 0) = 0.12f + 0.33f * t;
                albedo.at(x, y, 1) = 0.05f + 0.15f * t;
                albedo.at(x, y, 2) = 0.03f + 0.07f * t;
            }
        AcquireParams p;
        p.depth = depth;
        p.brdf.roughness = 0.45f;
        p.brdf.specular = 0.05f;
        const AngularSampling bonn = bonn81Sampling();
        const auto t0 = std::chrono::steady_clock::now();
        const BtfData btf = acquireBtf(height, &albedo, p, bonn, bonn);
        const auto t1 = std::chrono::steady_clock::now();
        const auto model = buildBtfShadingModel(btf);
        const auto t2 = std::chrono::steady_clock::now();
        qInfo("docs BTF: acquired in %.1f s, model %s built in %.1f s",
              std::chrono::duration<double>(t1 - t0).count(), model->describe().c_str(),
              std::chrono::duration<double>(t2 - t1).count());
        auto reference = std::make_shared<BtfReference>();
        reference->height = makeHeightfieldTexture(&height);
        reference->bumpStrength = depth;

        ViewportScene scene;
        scene.light.thetaDegrees = 55.0f;
        scene.light.phiDegrees = 110.0f;
        scene.exposure = 1.0f;
        scene.tiling = 2.0f;
        const std::pair<MeshKind, const char*> meshes[] = {{MeshKind::Plane, "plane"},
                                                           {MeshKind::Sphere, "sphere"},
                                                           {MeshKind::RoundedCube, "rounded_cube"},
                                                           {MeshKind::Cylinder, "cylinder"}};
        for (const auto& [kind, name] : meshes) {
            ViewportScene s = scene;
            if (kind == MeshKind::Plane) {
                s.camera.pitchDegrees = 40.0f;
                s.tiling = 3.0f;
            }
            const QImage image = renderBtfPreview(kind, model, nullptr, s, 640, 480);
            QVERIFY(image.save(dir + "/viewport_btf_" + name + ".png"));
        }
        // The paper's Fig. 6: BTF (left) vs average BRDF + normal mapping (right).
        ViewportScene split = scene;
        split.comparison = ComparisonMode::Split;
        QVERIFY(renderBtfPreview(MeshKind::Sphere, model, reference, split, 800, 500)
                    .save(dir + "/viewport_btf_compare_split.png"));
        ViewportScene side = scene;
        side.comparison = ComparisonMode::SideBySide;
        side.camera.pitchDegrees = 28.0f;
        side.light.thetaDegrees = 70.0f;
        side.light.phiDegrees = 200.0f;
        side.tiling = 3.0f;
        QVERIFY(renderBtfPreview(MeshKind::Plane, model, reference, side, 1000, 420)
                    .save(dir + "/viewport_btf_compare_side_by_side.png"));
    }
};

QTEST_MAIN(TestViewportBtfRender)
#include "test_viewport_btf_render.moc"

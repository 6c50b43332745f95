// The OpenGL renderer, offscreen (QOffscreenSurface + FBO) under xvfb-run: the OCIO display
// pass on the GPU against known values, the heightfield shading against the CPU reference,
// the widget's camera and light interaction, frame time at 720p, and the documentation
// screenshots (written to $MG_DOCS_IMAGES when set).
#include <QDir>
#include <QMouseEvent>
#include <QtTest>
#include <cmath>
#include <memory>

#include "graph/error.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/perlin.h"
#include "nodes/procedural/sites.h"
#include "viewport/offscreen.h"
#include "viewport/subdivision.h"
#include "viewport/viewport_widget.h"

using namespace mg;

namespace {

float srgbOetf(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

// A test card: ramps in r and g, a checker in b, values in [0, 1].
Image testCard(int w, int h) {
    Image image(w, h, {"r", "g", "b"});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            image.at(x, y, 0) = float(x) / float(w - 1);
            image.at(x, y, 1) = float(y) / float(h - 1);
            image.at(x, y, 2) = ((x / 4 + y / 4) % 2) ? 0.8f : 0.05f;
        }
    return image;
}

// Smooth, tileable relief of a few texels (heights in texels).
ImagePtr sineRelief(int size, float amplitude) {
    auto image = std::make_shared<Image>(Image::single(size, size));
    const float k = 2.0f * 3.14159265f / float(size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            image->at(x, y) = amplitude * (std::sin(k * x) * std::cos(2.0f * k * y) +
                                           0.5f * std::sin(3.0f * k * (x + y)));
    return image;
}

// A leather-like heightfield from the procedural nodes: Voronoi cracks between short polyline
// sites, plus a fine fBm grain.
ImagePtr leatherHeightfield(int size) {
    PolylineSiteParams siteParams;
    siteParams.count = 260;
    siteParams.length = 0.035f;
    const SiteSet sites = generatePolylineSites(siteParams, nullptr, 7);
    CrackParams crack;
    crack.resolution = size;
    crack.crackWidth = 0.14f;
    crack.depth = 2.5f;
    crack.bulge = 1.2f;
    CrackMaps maps = computeVoronoiCracks(sites, crack);
    FractalParams grain;
    grain.octaves = 4;
    const Image noise = fractalNoiseImage(size, size, 48, grain, 11);
    auto height = std::make_shared<Image>(Image::single(size, size));
    for (size_t i = 0; i < height->pixelCount(); ++i)
        height->pixels()[i] = maps.height.pixels()[i] + 0.25f * noise.pixels()[i];
    return height;
}

QImage cpuDisplay(const Image& linear, const OcioDisplay& ocio, const ViewportScene& scene) {
    std::vector<float> rgb(linear.pixelCount() * 3);
    for (int y = 0; y < linear.height(); ++y)
        for (int x = 0; x < linear.width(); ++x) {
            const glm::vec3 c =
                applyToneMap({linear.at(x, y, 0), linear.at(x, y, 1), linear.at(x, y, 2)},
                             scene.toneMap, scene.exposure);
            for (int k = 0; k < 3; ++k) rgb[(size_t(y) * linear.width() + x) * 3 + k] = c[k];
        }
    ocio.applyCpu("sRGB", scene.ocioView.empty() ? "sRGB" : scene.ocioView, rgb.data(),
                  linear.pixelCount());
    QImage image(linear.width(), linear.height(), QImage::Format_RGB888);
    for (int y = 0; y < linear.height(); ++y)
        for (int x = 0; x < linear.width(); ++x) {
            const float* p = rgb.data() + (size_t(y) * linear.width() + x) * 3;
            auto q = [](float v) { return int(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
            image.setPixel(x, y, qRgb(q(p[0]), q(p[1]), q(p[2])));
        }
    return image;
}

struct Difference {
    int maxChannel = 0;
    double mean = 0.0;
    double fractionOver(int) const { return over; }
    double over = 0.0;
};

Difference compare(const QImage& a, const QImage& b, int threshold) {
    Difference d;
    size_t count = 0, over = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const QRgb p = a.pixel(x, y), q = b.pixel(x, y);
            for (int c : {qRed(p) - qRed(q), qGreen(p) - qGreen(q), qBlue(p) - qBlue(q)}) {
                d.maxChannel = std::max(d.maxChannel, std::abs(c));
                d.mean += std::abs(c);
                ++count;
                if (std::abs(c) > threshold) ++over;
            }
        }
    d.mean /= double(count);
    d.over = double(over) / double(count);
    return d;
}

QString shotsDir() {
    return qEnvironmentVariable("MG_DOCS_IMAGES");
}

}  // namespace

class TestViewportRender : public QObject {
    Q_OBJECT
    std::unique_ptr<OffscreenRenderer> offscreen;

private slots:
    void initTestCase() {
        offscreen = std::make_unique<OffscreenRenderer>();
        qInfo("GL renderer: %s", offscreen->glRendererName().c_str());
    }
    void cleanupTestCase() { offscreen.reset(); }

    void rawViewIsIdentityOnGpu() {
        ViewportScene scene;
        scene.toneMap = ToneMap::None;
        scene.ocioView = "Raw";
        offscreen->renderer().setScene(scene);
        const Image card = testCard(64, 48);
        const QImage out = offscreen->display(card);
        QCOMPARE(out.size(), QSize(64, 48));
        int worst = 0;
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 64; ++x) {
                const QRgb p = out.pixel(x, y);
                const int got[3] = {qRed(p), qGreen(p), qBlue(p)};
                for (int c = 0; c < 3; ++c)
                    worst =
                        std::max(worst, std::abs(got[c] - int(card.at(x, y, c) * 255.0f + 0.5f)));
            }
        QVERIFY2(worst <= 1, qPrintable(QString("max difference %1/255").arg(worst)));
    }

    void srgbViewMatchesTheOetfOnGpu() {
        ViewportScene scene;
        scene.toneMap = ToneMap::None;
        scene.ocioView = "sRGB";
        offscreen->renderer().setScene(scene);
        const Image card = testCard(64, 48);
        const QImage out = offscreen->display(card);
        int worst = 0;
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 64; ++x) {
                const QRgb p = out.pixel(x, y);
                const int got[3] = {qRed(p), qGreen(p), qBlue(p)};
                for (int c = 0; c < 3; ++c)
                    worst = std::max(
                        worst,
                        std::abs(got[c] - int(std::lround(srgbOetf(card.at(x, y, c)) * 255.0f))));
            }
        QVERIFY2(worst <= 2, qPrintable(QString("max difference %1/255").arg(worst)));
    }

    void exposureAndToneMapMatchTheCpuCurves() {
        const Image card = testCard(32, 32);
        for (ToneMap toneMap : {ToneMap::Reinhard, ToneMap::Filmic}) {
            ViewportScene scene;
            scene.toneMap = toneMap;
            scene.exposure = 1.5f;
            offscreen->renderer().setScene(scene);
            const QImage gpu = offscreen->display(card);
            const QImage cpu = cpuDisplay(card, *OcioDisplay::shipped(), scene);
            const Difference d = compare(gpu, cpu, 1);
            QVERIFY2(d.maxChannel <= 1, toneMapName(toneMap));
        }
    }

    void flatHeightfieldLitFromTheViewIsUniform() {
        // Camera far above the plane with a narrow field (the view direction is +y
        // everywhere), light from +y, no specular: every pixel is albedo·(E/π + ambient·sky).
        ViewportScene scene;
        scene.camera.target = {0, 0, 0};
        scene.camera.pitchDegrees = 90.0f;
        scene.camera.yawDegrees = 0.0f;
        scene.camera.fovYDegrees = 4.0f;
        scene.camera.distance = 25.0f;
        scene.light.thetaDegrees = 0.0f;
        scene.toneMap = ToneMap::None;
        scene.samples = 1;
        HeightfieldLook look;
        look.specular = 0.0f;
        look.cavity = 0.0f;
        auto flat = std::make_shared<Image>(Image::single(32, 32, "height", 3.0f));
        auto material = std::make_shared<HeightfieldMaterial>();
        material->setHeightfield(flat);
        material->setLook(look);
        offscreen->renderer().setMesh(
            std::make_shared<const SurfaceMesh>(makePreviewMesh(MeshKind::Plane)));
        offscreen->renderer().setMaterial(material);
        offscreen->renderer().setScene(scene);
        const QImage out = offscreen->render(32, 32);
        const glm::vec3 expected = look.albedo * (scene.light.intensity / 3.14159265f +
                                                  scene.light.ambient * scene.light.skyColor);
        int lo[3] = {255, 255, 255}, hi[3] = {0, 0, 0};
        for (int y = 0; y < out.height(); ++y)
            for (int x = 0; x < out.width(); ++x) {
                const QRgb p = out.pixel(x, y);
                const int v[3] = {qRed(p), qGreen(p), qBlue(p)};
                for (int c = 0; c < 3; ++c) {
                    lo[c] = std::min(lo[c], v[c]);
                    hi[c] = std::max(hi[c], v[c]);
                }
            }
        for (int c = 0; c < 3; ++c) {
            QVERIFY2(hi[c] - lo[c] <= 1,
                     qPrintable(QString("channel %1 spans %2..%3").arg(c).arg(lo[c]).arg(hi[c])));
            const int want = int(std::lround(srgbOetf(expected[c]) * 255.0f));
            QVERIFY2(
                std::abs(lo[c] - want) <= 2,
                qPrintable(QString("channel %1: %2, expected %3").arg(c).arg(lo[c]).arg(want)));
        }
    }

    void gpuMatchesCpuReferenceOnThePlane_data() {
        QTest::addColumn<bool>("parallax");
        QTest::addColumn<float>("tiling");
        QTest::newRow("normal mapping") << false << 1.0f;
        QTest::newRow("parallax, tiled twice") << true << 2.0f;
    }
    void gpuMatchesCpuReferenceOnThePlane() {
        QFETCH(bool, parallax);
        QFETCH(float, tiling);
        ViewportScene scene;
        scene.camera.pitchDegrees = 55.0f;
        scene.camera.yawDegrees = 20.0f;
        scene.camera.distance = 1.3f;
        scene.light.thetaDegrees = 50.0f;
        scene.light.phiDegrees = 200.0f;
        scene.tiling = tiling;
        scene.samples = 1;
        HeightfieldLook look;
        look.parallax = parallax;
        look.bumpStrength = 1.5f;
        auto material = std::make_shared<HeightfieldMaterial>();
        material->setHeightfield(sineRelief(16, 1.2f));
        material->setLook(look);
        offscreen->renderer().setMesh(
            std::make_shared<const SurfaceMesh>(makePreviewMesh(MeshKind::Plane)));
        offscreen->renderer().setMaterial(material);
        offscreen->renderer().setScene(scene);
        const int w = 64, h = 48;
        const QImage gpu = offscreen->render(w, h);
        const glm::vec3 background(-1.0f);  // impossible colour: marks misses
        const Image linear = renderPlaneHeightfieldCpu(w, h, scene.camera, material->texture(),
                                                       look, scene.light, tiling, background);
        for (float v : linear.pixels()) QVERIFY2(v >= 0.0f, "the plane must fill the view");
        const QImage cpu = cpuDisplay(linear, *OcioDisplay::shipped(), scene);
        // The two images differ in shading (they must not be flat) ...
        int span = 0;
        for (int x = 0; x < w; ++x)
            span =
                std::max(span, std::abs(qGreen(cpu.pixel(x, h / 2)) - qGreen(cpu.pixel(0, h / 2))));
        QVERIFY(span > 20);
        // ... and agree: GPU texture filtering has 8-bit weights, so a few levels off here and
        // there, but not on average.
        const Difference d = compare(gpu, cpu, 3);
        if (!shotsDir().isEmpty() || d.mean > 0.6 || d.over > 0.01) {
            gpu.save(QDir::temp().filePath("viewport_gpu.png"));
            cpu.save(QDir::temp().filePath("viewport_cpu.png"));
        }
        QVERIFY2(d.mean < 0.6 && d.over < 0.01 && d.maxChannel <= 12,
                 qPrintable(QString("mean %1/255, %2% over 3/255, max %3/255")
                                .arg(d.mean)
                                .arg(d.over * 100)
                                .arg(d.maxChannel)));
    }

    void everyMeshCoversTheFramedViewAndFollowsTheLight() {
        ViewportScene scene;
        scene.samples = 4;
        auto material = std::make_shared<HeightfieldMaterial>();
        material->setHeightfield(leatherHeightfield(128));
        offscreen->renderer().setMaterial(material);
        for (MeshKind kind :
             {MeshKind::Plane, MeshKind::Sphere, MeshKind::RoundedCube, MeshKind::Cylinder}) {
            auto mesh = std::make_shared<const SurfaceMesh>(makePreviewMesh(kind));
            glm::vec3 lo, hi;
            mesh->boundingBox(lo, hi);
            scene.camera.frame(lo, hi, 1.0f);
            offscreen->renderer().setMesh(mesh);
            auto coverageAndMean = [&](float phi) {
                scene.light.phiDegrees = phi;
                offscreen->renderer().setScene(scene);
                const QImage image = offscreen->render(96, 96);
                const QRgb background = image.pixel(0, 0);
                int covered = 0;
                double left = 0.0, right = 0.0;
                for (int y = 0; y < 96; ++y)
                    for (int x = 0; x < 96; ++x) {
                        if (image.pixel(x, y) != background) ++covered;
                        (x < 48 ? left : right) += qGray(image.pixel(x, y));
                    }
                return std::tuple{covered / double(96 * 96), left - right};
            };
            const auto [coverage, fromRight] = coverageAndMean(0.0f);    // light towards +x
            const auto [coverage2, fromLeft] = coverageAndMean(180.0f);  // towards -x
            QVERIFY2(coverage > 0.15 && coverage < 0.95,
                     qPrintable(QString("%1: coverage %2").arg(meshKindName(kind)).arg(coverage)));
            QCOMPARE(coverage, coverage2);
            // Camera yaw 30° looks from +z+x: the +x side is on the right of the image.
            QVERIFY2(fromLeft > fromRight, meshKindName(kind));
        }
    }

    void widgetInteractionMovesCameraAndLight() {
        ViewportWidget widget;
        widget.resize(320, 240);
        widget.show();
        QVERIFY(QTest::qWaitForWindowExposed(&widget));
        QSignalSpy lightSpy(&widget, &ViewportWidget::lightChanged);
        const OrbitCamera before = widget.camera();
        auto drag = [&](Qt::MouseButton button, Qt::KeyboardModifiers modifiers, QPoint from,
                        QPoint to) {
            QMouseEvent press(QEvent::MouseButtonPress, from, widget.mapToGlobal(from), button,
                              button, modifiers);
            QCoreApplication::sendEvent(&widget, &press);
            QMouseEvent move(QEvent::MouseMove, to, widget.mapToGlobal(to), Qt::NoButton, button,
                             modifiers);
            QCoreApplication::sendEvent(&widget, &move);
            QMouseEvent release(QEvent::MouseButtonRelease, to, widget.mapToGlobal(to), button,
                                Qt::NoButton, modifiers);
            QCoreApplication::sendEvent(&widget, &release);
        };
        drag(Qt::LeftButton, Qt::NoModifier, {100, 100}, {150, 80});  // orbit
        QCOMPARE(widget.camera().yawDegrees, before.yawDegrees - 0.4f * 50.0f);
        QCOMPARE(widget.camera().pitchDegrees, before.pitchDegrees - 0.4f * 20.0f);
        const float theta = widget.lightSettings().thetaDegrees;
        drag(Qt::RightButton, Qt::NoModifier, {100, 100}, {120, 110});  // light
        QCOMPARE(widget.lightSettings().thetaDegrees, theta + 4.0f);
        QCOMPARE(lightSpy.count(), 1);
        const glm::vec3 target = widget.camera().target;
        drag(Qt::MiddleButton, Qt::NoModifier, {100, 100}, {130, 100});  // pan
        QVERIFY(glm::length(widget.camera().target - target) > 1e-3f);
        const float distance = widget.camera().distance;
        QWheelEvent wheel(QPointF(100, 100), widget.mapToGlobal(QPointF(100, 100)), QPoint(),
                          QPoint(0, 240), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
        QCoreApplication::sendEvent(&widget, &wheel);
        QVERIFY(widget.camera().distance < distance);
        widget.frameAll();
        QVERIFY(glm::length(widget.camera().target) < 1e-3f);

        QCOMPARE(widget.ocioViews(), (QStringList{"sRGB", "Raw"}));
        QVERIFY(widget.setOcioView("Raw"));
        QVERIFY(!widget.setOcioView("Nope"));
        QCOMPARE(widget.ocioView(), QString("Raw"));
        QVERIFY(widget.setMesh(MeshKind::RoundedCube));
        QSignalSpy errorSpy(&widget, &ViewportWidget::errorOccurred);
        QVERIFY(!widget.setMesh(MeshKind::UserObj, "/nonexistent/cage.obj"));
        QCOMPARE(errorSpy.count(), 1);
        QCOMPARE(widget.meshKind(), MeshKind::RoundedCube);
        const QImage image = widget.renderToImage(200, 100);
        QCOMPARE(image.size(), QSize(200, 100));
        QVERIFY(image.pixel(100, 50) != image.pixel(0, 0));  // the cube is in the middle
    }

    void frameTime720p() {
        // Reported, not asserted (timings are for benchmarks): 1280×720, 4× MSAA, sphere with
        // a 256² heightfield.
        ViewportScene scene;
        auto mesh = std::make_shared<const SurfaceMesh>(makePreviewMesh(MeshKind::Sphere));
        glm::vec3 lo, hi;
        mesh->boundingBox(lo, hi);
        scene.camera.frame(lo, hi, 1280.0f / 720.0f);
        auto material = std::make_shared<HeightfieldMaterial>();
        material->setHeightfield(leatherHeightfield(256));
        offscreen->renderer().setMesh(mesh);
        offscreen->renderer().setMaterial(material);
        offscreen->renderer().setScene(scene);
        for (int samples : {4, 1}) {
            scene.samples = samples;
            offscreen->renderer().setScene(scene);
            offscreen->render(1280, 720);  // warm-up: targets, uploads, shader compile
            double total = 0.0;
            const int frames = 5;
            for (int i = 0; i < frames; ++i) {
                scene.camera.orbit(3.0f, 0.0f);
                offscreen->renderer().setScene(scene);
                offscreen->render(1280, 720);
                total += offscreen->renderer().lastFrameMilliseconds();
            }
            qInfo("viewport_frame_720p: %.1f ms per frame, %dx MSAA (%s, %zu triangles)",
                  total / frames, samples, offscreen->glRendererName().c_str(),
                  mesh->triangleCount());
            QVERIFY(total > 0.0);
        }
    }

    void renderDocumentationImages() {
        const QString dir = shotsDir();
        if (dir.isEmpty()) QSKIP("set MG_DOCS_IMAGES to write the documentation screenshots");
        QDir().mkpath(dir);
        ImagePtr leather = leatherHeightfield(256);
        HeightfieldLook look;
        ViewportScene scene;
        scene.tiling = 2.0f;
        scene.light.thetaDegrees = 45.0f;
        scene.light.phiDegrees = 110.0f;
        const std::pair<MeshKind, const char*> shots[] = {{MeshKind::Sphere, "sphere"},
                                                          {MeshKind::RoundedCube, "rounded_cube"},
                                                          {MeshKind::Cylinder, "cylinder"}};
        auto save = [&](const QImage& image, const QString& name) {
            QVERIFY(!image.isNull());
            QVERIFY(image.pixel(image.width() / 2, image.height() / 2) != image.pixel(0, 0));
            QVERIFY(image.save(QDir(dir).filePath(name)));
        };
        for (const auto& [kind, name] : shots)
            save(renderHeightfieldPreview(kind, leather, look, scene, 640, 480),
                 QString("viewport_%1.png").arg(name));
        // The plane close up, normal mapping and parallax, one tile.
        scene.tiling = 1.0f;
        scene.camera.target = {0.0f, 0.0f, 0.15f};
        scene.camera.distance = 2.1f;
        scene.camera.pitchDegrees = 38.0f;
        save(renderHeightfieldPreview(MeshKind::Plane, leather, look, scene, 640, 480, {}, false),
             "viewport_plane.png");
        look.parallax = true;
        save(renderHeightfieldPreview(MeshKind::Plane, leather, look, scene, 640, 480, {}, false),
             "viewport_plane_parallax.png");
        look.parallax = false;
        scene.tiling = 2.0f;
        scene.camera = OrbitCamera{};
        scene.ocioView = "Raw";
        save(renderHeightfieldPreview(MeshKind::Sphere, leather, look, scene, 640, 480),
             "viewport_sphere_raw.png");
    }
};

QTEST_MAIN(TestViewportRender)
#include "test_viewport_render.moc"

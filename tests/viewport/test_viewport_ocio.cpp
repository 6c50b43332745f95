// The OCIO display configuration: the shipped config, $OCIO, and the CPU form of the views
// (the GPU form is checked against the same numbers in test_viewport_render).
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "viewport/ocio_display.h"

using namespace mg;

namespace {
float srgbOetf(float x) {
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}
}  // namespace

class TestViewportOcio : public QObject {
    Q_OBJECT
private slots:
    void shippedConfigHasSrgbDisplayWithSrgbAndRawViews() {
        auto ocio = OcioDisplay::shipped();
        QCOMPARE(ocio->source(), std::string("shipped"));
        QCOMPARE(ocio->defaultDisplay(), std::string("sRGB"));
        QCOMPARE(ocio->views("sRGB"), (std::vector<std::string>{"sRGB", "Raw"}));
        QCOMPARE(ocio->defaultView("sRGB"), std::string("sRGB"));
    }

    void rawViewIsIdentityOnCpuAndGpuShader() {
        auto ocio = OcioDisplay::shipped();
        std::vector<float> rgb = {0.0f, 0.5f, 1.0f, -0.25f, 2.0f, 0.001f};
        const std::vector<float> original = rgb;
        ocio->applyCpu("sRGB", "Raw", rgb.data(), 2);
        QCOMPARE(rgb, original);
        const OcioShader shader = ocio->gpuShader("sRGB", "Raw");
        QVERIFY(shader.identity);
        QVERIFY(shader.luts.empty());
        QVERIFY(QString::fromStdString(shader.glsl).contains("vec4 ocioDisplay(vec4"));
    }

    void srgbViewIsTheSrgbOetf() {
        auto ocio = OcioDisplay::shipped();
        std::vector<float> rgb;
        for (int i = 0; i <= 300; ++i) rgb.push_back(float(i) / 300.0f);
        while (rgb.size() % 3) rgb.push_back(1.0f);
        const std::vector<float> linear = rgb;
        ocio->applyCpu("sRGB", "sRGB", rgb.data(), rgb.size() / 3);
        float worst = 0.0f;
        for (size_t i = 0; i < rgb.size(); ++i)
            worst = std::max(worst, std::abs(rgb[i] - srgbOetf(linear[i])));
        QVERIFY2(worst < 0.5f / 255.0f, qPrintable(QString::number(worst * 255.0f)));
        const OcioShader shader = ocio->gpuShader("sRGB", "sRGB", "toDisplay");
        QVERIFY(!shader.identity);
        QVERIFY(QString::fromStdString(shader.glsl).contains("vec4 toDisplay(vec4"));
    }

    void unknownDisplayOrViewIsAnErrorListingTheChoices() {
        auto ocio = OcioDisplay::shipped();
        try {
            ocio->gpuShader("sRGB", "Filmic");
            QFAIL("no error");
        } catch (const Error& e) {
            QCOMPARE(QString(e.what()),
                     QString("OCIO: display 'sRGB' has no view 'Filmic' (views: sRGB, Raw)"));
        }
        try {
            ocio->gpuShader("P3", "sRGB");
            QFAIL("no error");
        } catch (const Error& e) {
            QCOMPARE(QString(e.what()), QString("OCIO: no display 'P3' (displays: sRGB)"));
        }
    }

    void environmentVariableSelectsTheConfig() {
        QTemporaryDir dir;
        const QString path = dir.filePath("other.ocio");
        // A config with a single "Gamma" view (pure 2.2 gamma) on a display named "Monitor".
        writeFileAtomic(path.toStdString(), std::string(R"(ocio_profile_version: 2
roles:
  default: linear
  scene_linear: linear
file_rules:
  - !<Rule> {name: Default, colorspace: default}
displays:
  Monitor:
    - !<View> {name: Gamma, colorspace: gamma22}
colorspaces:
  - !<ColorSpace>
    name: linear
  - !<ColorSpace>
    name: gamma22
    to_scene_reference: !<ExponentTransform> {value: 2.2}
)"));
        qputenv("OCIO", path.toLocal8Bit());
        auto ocio = OcioDisplay::fromEnvironment();
        QCOMPARE(ocio->source(), path.toStdString());
        QVERIFY(ocio->warning().empty());
        QCOMPARE(ocio->defaultDisplay(), std::string("Monitor"));
        float rgb[3] = {0.25f, 0.5f, 1.0f};
        ocio->applyCpu("Monitor", "Gamma", rgb, 1);
        QVERIFY(std::abs(rgb[0] - std::pow(0.25f, 1.0f / 2.2f)) < 1e-4f);

        qputenv("OCIO", dir.filePath("missing.ocio").toLocal8Bit());
        auto fallback = OcioDisplay::fromEnvironment();
        QCOMPARE(fallback->source(), std::string("shipped"));
        QVERIFY2(QString::fromStdString(fallback->warning()).contains("missing.ocio"),
                 fallback->warning().c_str());
        qunsetenv("OCIO");
        QCOMPARE(OcioDisplay::fromEnvironment()->source(), std::string("shipped"));
    }
};

QTEST_GUILESS_MAIN(TestViewportOcio)
#include "test_viewport_ocio.moc"

// Blend: every mode against hand-computed values, mask and opacity, channel broadcasting,
// size checks and resampling.
#include <QtTest>

#include "edit_test_util.h"
#include "nodes/edit/blend.h"

using namespace mg;
using namespace edittest;

namespace {

void compareValues(const Image& img, const std::vector<float>& expected, float tol = 1e-6f) {
    QCOMPARE(img.pixels().size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i)
        QVERIFY2(std::fabs(img.pixels()[i] - expected[i]) <= tol,
                 qPrintable(QString("value %1: got %2, expected %3")
                                .arg(i)
                                .arg(img.pixels()[i])
                                .arg(expected[i])));
}

BlendOptions with(BlendMode mode, float opacity = 1.0f) {
    BlendOptions o;
    o.mode = mode;
    o.opacity = opacity;
    return o;
}

}  // namespace

class TestEditBlend : public QObject {
    Q_OBJECT

    const Image a = fromValues(2, 2, {0.2f, 0.6f, 0.5f, 1.0f}, "height");
    const Image b = fromValues(2, 2, {0.5f, 0.3f, 0.8f, 0.0f}, "other");

private slots:
    void modesMatchHandComputedValues_data() {
        QTest::addColumn<QString>("mode");
        QTest::addColumn<std::vector<float>>("expected");
        QTest::newRow("add") << "add" << std::vector<float>{0.7f, 0.9f, 1.3f, 1.0f};
        QTest::newRow("subtract") << "subtract" << std::vector<float>{-0.3f, 0.3f, -0.3f, 1.0f};
        QTest::newRow("multiply") << "multiply" << std::vector<float>{0.1f, 0.18f, 0.4f, 0.0f};
        QTest::newRow("max") << "max" << std::vector<float>{0.5f, 0.6f, 0.8f, 1.0f};
        QTest::newRow("min") << "min" << std::vector<float>{0.2f, 0.3f, 0.5f, 0.0f};
        QTest::newRow("lerp") << "lerp" << std::vector<float>{0.5f, 0.3f, 0.8f, 0.0f};
        QTest::newRow("screen") << "screen" << std::vector<float>{0.6f, 0.72f, 0.9f, 1.0f};
        // a < 0.5: 2ab; else 1 − 2(1−a)(1−b)
        QTest::newRow("overlay") << "overlay" << std::vector<float>{0.2f, 0.44f, 0.8f, 1.0f};
    }
    void modesMatchHandComputedValues() {
        QFETCH(QString, mode);
        QFETCH(std::vector<float>, expected);
        const Image out = blend(a, b, nullptr, with(blendModeFromName(mode.toStdString())));
        QCOMPARE(out.channelName(0), std::string("height"));  // a's names
        compareValues(out, expected);
    }

    void opacityWeighsTheResult() {
        // lerp at opacity 0.5 is the average; add at 0.5 adds half of b.
        compareValues(blend(a, b, nullptr, with(BlendMode::Lerp, 0.5f)), {0.35f, 0.45f, 0.65f, 0.5f});
        compareValues(blend(a, b, nullptr, with(BlendMode::Add, 0.5f)), {0.45f, 0.75f, 0.9f, 1.0f});
        QVERIFY(blend(a, b, nullptr, with(BlendMode::Multiply, 0.0f)) == a);
    }

    void maskTimesOpacityIsTheWeight() {
        const Image mask = fromValues(2, 2, {0.0f, 0.5f, 1.0f, 0.25f}, "mask");
        // m = 0.8·mask = 0, 0.4, 0.8, 0.2; add: a + b·m
        compareValues(blend(a, b, &mask, with(BlendMode::Add, 0.8f)), {0.2f, 0.72f, 1.14f, 1.0f});
        // lerp: a + (b − a)·m
        compareValues(blend(a, b, &mask, with(BlendMode::Lerp, 1.0f)), {0.2f, 0.45f, 0.8f, 0.75f});
    }

    void singleChannelBAppliesToEveryChannel() {
        Image rgb(2, 1, {"r", "g", "b"});
        for (int c = 0; c < 3; ++c) {
            rgb.at(0, 0, c) = 0.1f * float(c + 1);
            rgb.at(1, 0, c) = 0.5f;
        }
        const Image k = fromValues(2, 1, {2.0f, 4.0f});
        const Image out = blend(rgb, k, nullptr, with(BlendMode::Multiply));
        QVERIFY(out.channelNames() == rgb.channelNames());
        for (int c = 0; c < 3; ++c) {
            QVERIFY(std::fabs(out.at(0, 0, c) - 0.2f * float(c + 1)) < 1e-6f);
            QCOMPARE(out.at(1, 0, c), 2.0f);
        }
        Image two(2, 1, {"x", "y"});
        QVERIFY_THROWS_EXCEPTION(Error, blend(rgb, two, nullptr, with(BlendMode::Add)));
    }

    void sizeMismatchNamesBothSizes() {
        const Image wide = Image::single(3, 2, "height", 1.0f);
        try {
            blend(a, wide, nullptr, with(BlendMode::Add));
            QFAIL("expected an error");
        } catch (const Error& e) {
            const QString msg = e.what();
            QVERIFY2(msg.contains("3x2") && msg.contains("2x2") && msg.contains("'b'"),
                     qPrintable(msg));
        }
        try {
            blend(a, b, &wide, with(BlendMode::Add));
            QFAIL("expected an error");
        } catch (const Error& e) {
            QVERIFY2(QString(e.what()).contains("'mask'"), e.what());
        }
        const Image twoChannelMask(2, 2, {"m1", "m2"});
        QVERIFY_THROWS_EXCEPTION(Error, blend(a, b, &twoChannelMask, with(BlendMode::Add)));
    }

    void resampleFitsOtherSizes() {
        // b is 4x2; resampled to 2x2 each output texel averages two neighbouring texels.
        const Image b4 = fromValues(4, 2, {0, 1, 2, 3, 4, 5, 6, 7});
        BlendOptions o = with(BlendMode::Lerp);
        o.resample = true;
        const Image out = blend(a, b4, nullptr, o);
        compareValues(out, {0.5f, 2.5f, 4.5f, 6.5f});
        // A tileable b stays tileable when upsampled.
        const Image small = tileablePattern(12, 10, 1, 3);
        const Image base = tileablePattern(48, 40, 1, 8);
        QVERIFY(seamless(blend(base, small, nullptr, o)));
        const Image same = resampleWrapped(small, 12, 10);
        QVERIFY(same == small);
    }

    void staysSeamlessAndThreadIndependent() {
        const Image pa = tileablePattern(48, 40, 2, 1), pb = tileablePattern(48, 40, 2, 2);
        const Image mask = tileablePattern(48, 40, 1, 3);
        for (const auto& name : blendModeNames()) {
            const Image out = blend(pa, pb, &mask, with(blendModeFromName(name), 0.9f));
            QVERIFY2(seamless(out), name.c_str());
        }
        const Image ba = tileablePattern(64, 72, 2, 4), bb = tileablePattern(64, 72, 1, 5);
        checkThreadIndependent([&] { return blend(ba, bb, nullptr, with(BlendMode::Overlay, 0.7f)); });
    }

    void unknownModeIsAnError() {
        QVERIFY_THROWS_EXCEPTION(Error, blendModeFromName("dodge"));
    }
};

QTEST_GUILESS_MAIN(TestEditBlend)
#include "test_edit_blend.moc"

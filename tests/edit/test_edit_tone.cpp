// Per-texel edits: levels, invert, normalise (and the constant generator), against
// hand-computed values.
#include <QtTest>

#include "edit_test_util.h"
#include "nodes/edit/constant.h"
#include "nodes/edit/invert.h"
#include "nodes/edit/levels.h"
#include "nodes/edit/normalize.h"

using namespace mg;
using namespace edittest;

namespace {

void compareValues(const Image& img, const std::vector<float>& expected, float tol = 2e-6f) {
    QCOMPARE(img.pixels().size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i)
        QVERIFY2(std::fabs(img.pixels()[i] - expected[i]) <= tol,
                 qPrintable(QString("value %1: got %2, expected %3")
                                .arg(i)
                                .arg(img.pixels()[i])
                                .arg(expected[i])));
}

}  // namespace

class TestEditTone : public QObject {
    Q_OBJECT

    const Image quad = fromValues(2, 2, {0.0f, 0.25f, 0.5f, 1.0f});

private slots:
    void levelsRemapsAndClamps() {
        LevelsParams p;
        p.inLow = 0.25f;
        p.inHigh = 0.75f;
        p.outLow = 0.1f;
        p.outHigh = 0.9f;
        // t = -0.5, 0, 0.5, 1.5 → clamped 0, 0, 0.5, 1
        compareValues(levels(quad, p), {0.1f, 0.1f, 0.5f, 0.9f});
        p.gamma = 2.0f;  // t' = sqrt(t)
        compareValues(levels(quad, p), {0.1f, 0.1f, 0.1f + 0.8f * 0.70710678f, 0.9f});
    }

    void levelsWithoutClampExtrapolates() {
        LevelsParams p;
        p.inLow = 0.25f;
        p.inHigh = 0.75f;
        p.outLow = 0.1f;
        p.outHigh = 0.9f;
        p.clamp = false;
        compareValues(levels(quad, p), {-0.3f, 0.1f, 0.5f, 1.3f});
        p.gamma = 2.0f;  // odd extension below in_low: -sqrt(0.5)
        compareValues(levels(quad, p), {0.1f - 0.8f * 0.70710678f, 0.1f, 0.1f + 0.8f * 0.70710678f,
                                        0.1f + 0.8f * 1.22474487f});
    }

    void levelsDefaultsAreIdentityOnUnitRange() {
        QVERIFY(levels(quad, LevelsParams{}) == quad);
    }

    void levelsEqualInputBoundsThreshold() {
        LevelsParams p;
        p.inLow = p.inHigh = 0.5f;
        p.outLow = -1.0f;
        p.outHigh = 2.0f;
        compareValues(levels(quad, p), {-1.0f, -1.0f, 2.0f, 2.0f});
    }

    void levelsKeepsChannelsAndRejectsBadGamma() {
        const Image in = tileablePattern(5, 4, 3, 2);
        const Image out = levels(in, LevelsParams{0.2f, 0.8f, 0.0f, 1.0f, 1.5f, true});
        QVERIFY(out.channelNames() == in.channelNames());
        QCOMPARE(out.at(3, 2, 2), levelsValue(in.at(3, 2, 2), {0.2f, 0.8f, 0.0f, 1.0f, 1.5f, true}));
        LevelsParams bad;
        bad.gamma = 0.0f;
        QVERIFY_THROWS_EXCEPTION(Error, levels(in, bad));
    }

    void invertMirrorsAboutPivot() {
        const Image in = fromValues(2, 2, {0.0f, 0.25f, 1.0f, -2.0f});
        compareValues(invert(in), {1.0f, 0.75f, 0.0f, 3.0f});
        compareValues(invert(in, 0.0f), {0.0f, -0.25f, -1.0f, 2.0f});
        compareValues(invert(in, 2.0f), {4.0f, 3.75f, 3.0f, 6.0f});
        QVERIFY(invert(invert(in, 0.375f), 0.375f) == in);  // exact for these dyadic values
    }

    void normalizeMapsEachChannelToRange() {
        Image in(3, 3, {"a", "b"});
        const float a[9] = {2, 4, 6, 8, 10, 3, 5, 7, 9};
        for (int i = 0; i < 9; ++i) {
            in.channel(0)[i] = a[i];
            in.channel(1)[i] = 0.5f;  // constant channel
        }
        const Image out = normalizeRange(in, -1.0f, 3.0f);
        QVERIFY(out.channelNames() == in.channelNames());
        for (int i = 0; i < 9; ++i) {
            QCOMPARE(out.channel(0)[i], -1.0f + (a[i] - 2.0f) * 4.0f / 8.0f);
            QCOMPARE(out.channel(1)[i], -1.0f);  // constant → low
        }
        const Image unit = normalizeRange(in);
        QCOMPARE(unit.channel(0)[0], 0.0f);  // min → low exactly
        QCOMPARE(unit.channel(0)[4], 1.0f);  // max → high exactly
        QCOMPARE(unit.channel(0)[5], 0.125f);
    }

    void normalizePassesNonFiniteValues() {
        const Image in = fromValues(2, 2, {1.0f, NAN, 3.0f, INFINITY});
        const Image out = normalizeRange(in);
        QCOMPARE(out.pixels()[0], 0.0f);
        QVERIFY(std::isnan(out.pixels()[1]));
        QCOMPARE(out.pixels()[2], 1.0f);
        QVERIFY(std::isinf(out.pixels()[3]));
    }

    void constantImageFillsValue() {
        const Image c = constantImage(7, 0.25f);
        QCOMPARE(c.width(), 7);
        QCOMPARE(c.height(), 7);
        QCOMPARE(c.channelName(0), std::string("height"));
        for (float v : c.pixels()) QCOMPARE(v, 0.25f);
    }

    void pointwiseEditsStaySeamlessAndThreadIndependent() {
        const Image in = tileablePattern(48, 40, 2, 4);
        LevelsParams p{0.3f, 0.7f, 0.0f, 1.0f, 0.6f, true};
        QVERIFY(seamless(levels(in, p)));
        QVERIFY(seamless(invert(in)));
        QVERIFY(seamless(normalizeRange(in)));
        const Image big = tileablePattern(64, 80, 2, 6);
        checkThreadIndependent([&] { return levels(big, p); });
        checkThreadIndependent([&] { return invert(big, 0.2f); });
        checkThreadIndependent([&] { return normalizeRange(big, 0.1f, 0.9f); });
    }
};

QTEST_GUILESS_MAIN(TestEditTone)
#include "test_edit_tone.moc"

// loadHalfLanes (graph/half_lanes.h): every finite IEEE half converts exactly, eight at a time,
// from unaligned addresses too. The reference decodes the fields by hand.
#include <QtTest>

#include <cmath>
#include <cstdint>
#include <vector>

#include "graph/half_lanes.h"

namespace {

// sign · 1.m · 2^(e − 15), or sign · 0.m · 2^−14 for e = 0.
double decodeHalf(uint16_t h) {
    const int sign = h >> 15, exponent = (h >> 10) & 31, mantissa = h & 1023;
    const double magnitude = exponent == 0 ? std::ldexp(double(mantissa), -24)
                                           : std::ldexp(double(1024 + mantissa), exponent - 25);
    return sign ? -magnitude : magnitude;
}

}  // namespace

class TestHalfLanes : public QObject {
    Q_OBJECT
private slots:
    void everyFiniteHalfConvertsExactly() {
        std::vector<uint16_t> finite;
        for (uint32_t h = 0; h < 65536; ++h)
            if (((h >> 10) & 31) != 31) finite.push_back(uint16_t(h));
        QCOMPARE(finite.size(), size_t(63488));
        while (finite.size() % 8) finite.push_back(0);
        // Offset by one element: the lanes are read from unaligned addresses as well.
        std::vector<uint16_t> shifted(finite.size() + 1);
        std::copy(finite.begin(), finite.end(), shifted.begin() + 1);
        for (const uint16_t* data : {finite.data(), shifted.data() + 1})
            for (size_t i = 0; i < finite.size(); i += 8) {
                mg::Floats8 lanes;
                mg::loadHalfLanes(lanes, data + i);
                for (int j = 0; j < 8; ++j) {
                    const double expected = decodeHalf(data[i + j]);
                    if (double(lanes[j]) != expected || std::signbit(lanes[j]) != std::signbit(expected))
                        QFAIL(qPrintable(QString("half 0x%1: %2, expected %3")
                                             .arg(data[i + j], 4, 16, QChar('0'))
                                             .arg(double(lanes[j]), 0, 'g', 17)
                                             .arg(expected, 0, 'g', 17)));
                }
            }
    }

    void knownValues() {
        const uint16_t h[8] = {0x3C00, 0xC000, 0x7BFF, 0x0001, 0x8000, 0x3555, 0x0400, 0x0000};
        mg::Floats8 lanes;
        mg::loadHalfLanes(lanes, h);
        QCOMPARE(lanes[0], 1.0f);
        QCOMPARE(lanes[1], -2.0f);
        QCOMPARE(lanes[2], 65504.0f);
        QCOMPARE(lanes[3], std::ldexp(1.0f, -24));
        QVERIFY(lanes[4] == 0.0f && std::signbit(lanes[4]));
        QCOMPARE(lanes[5], 0.333251953125f);
        QCOMPARE(lanes[6], std::ldexp(1.0f, -14));
        QVERIFY(lanes[7] == 0.0f && !std::signbit(lanes[7]));
    }
};

QTEST_APPLESS_MAIN(TestHalfLanes)
#include "test_half_lanes.moc"

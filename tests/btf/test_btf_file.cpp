// The native .mgbtf format: round trips, memory-mapped reading, validation of every field
// against the file length, atomic writing.
#include <QTemporaryDir>
#include <QtTest>
#include <cstring>
#include <filesystem>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "nodes/btf/btf_data.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/btf_loader.h"

using namespace mg;

namespace {

BtfData makeBtf(int w, int h) {
    BtfData btf(w, h, smallSampling(), bonn81Sampling());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int v = 0; v < 81; ++v)
                for (int l = 0; l < 13; ++l)
                    btf.set(x, y, l, v, {0.001f * (x + 7 * y) + 0.01f * l, 0.5f * v / 81.0f, float(l + v) * 0.125f});
    return btf;
}

void expectOpenError(const std::string& path, const std::string& needle) {
    try {
        openMgbtf(path);
        QFAIL(("no error for " + needle).c_str());
    } catch (const Error& e) {
        std::string m = e.what();
        QVERIFY2(m.find(path) != std::string::npos, m.c_str());
        QVERIFY2(m.find(needle) != std::string::npos, m.c_str());
    }
}

template <typename T>
void patch(std::string& bytes, size_t offset, T value) {
    std::memcpy(bytes.data() + offset, &value, sizeof value);
}

}  // namespace

class TestBtfFile : public QObject {
    Q_OBJECT
private slots:
    // blend() (what renderers call per row) is the weighted sum of value() in pair order, bit
    // for bit, at any list of texels; the base class's default gives the same.
    void blendIsTheWeightedSumOfValues() {
        const BtfData btf = makeBtf(6, 5);
        const int light[] = {3, 12, 0, 3}, view[] = {80, 0, 41, 7};
        const float weight[] = {0.3f, 0.25f, 0.45f, -0.125f};
        const DirectionBlend blend{4, light, view, weight};
        std::vector<int> xs, ys;
        for (int i = 0; i < 30; ++i) xs.push_back((i * 7) % 6), ys.push_back((i * 3 + 1) % 5);
        std::vector<glm::vec3> out(xs.size()), byDefault(xs.size());
        btf.blend(xs.data(), ys.data(), int(xs.size()), blend, out.data());
        btf.Btf::blend(xs.data(), ys.data(), int(xs.size()), blend, byDefault.data());
        for (size_t i = 0; i < xs.size(); ++i) {
            glm::vec3 sum(0.0f);
            for (int k = 0; k < 4; ++k) sum += weight[k] * btf.value(xs[i], ys[i], light[k], view[k]);
            QVERIFY(std::memcmp(&out[i], &sum, sizeof sum) == 0);
            QVERIFY(std::memcmp(&byDefault[i], &sum, sizeof sum) == 0);
        }
    }

    void roundTripIsBitExact() {
        QTemporaryDir dir;
        std::string path = dir.filePath("a.mgbtf").toStdString();
        BtfData btf = makeBtf(5, 3);
        writeMgbtf(path, btf);
        auto read = loadBtf(path);
        QCOMPARE(read->width(), 5);
        QCOMPARE(read->height(), 3);
        QCOMPARE(read->lights(), btf.lights());
        QCOMPARE(read->views(), btf.views());
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 5; ++x)
                for (int v = 0; v < 81; v += 4)
                    for (int l = 0; l < 13; ++l) QCOMPARE(read->value(x, y, l, v), btf.value(x, y, l, v));
        QCOMPARE(summarizeBtf(path).format, std::string("mgbtf"));
        QCOMPARE(hashBtfContent(*read), hashBtfContent(btf));

        // Writing the mapped BTF (generic path, value by value) reproduces the file byte for byte.
        std::string again = dir.filePath("b.mgbtf").toStdString();
        writeMgbtf(again, *read);
        QVERIFY(readFile(path) == readFile(again));
        // The payload starts 64-byte aligned after the header and direction lists.
        std::string bytes = readFile(path);
        uint64_t payloadOffset;
        std::memcpy(&payloadOffset, bytes.data() + 40, 8);
        QCOMPARE(payloadOffset % 64, uint64_t(0));
        QVERIFY(payloadOffset >= kMgbtfFixedHeaderBytes + (13 + 81) * 12);
        QCOMPARE(bytes.size(), size_t(payloadOffset + 5 * 3 * 13 * 81 * 3 * 2));
        // No temporary files left beside it.
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files).size(), qsizetype(2));
    }

    void truncatedFilesGiveErrorsNamingTheField() {
        QTemporaryDir dir;
        std::string path = dir.filePath("t.mgbtf").toStdString();
        writeMgbtf(path, makeBtf(2, 2));
        const std::string full = readFile(path);
        uint64_t payloadOffset;
        std::memcpy(&payloadOffset, full.data() + 40, 8);
        const std::string cut = dir.filePath("cut.mgbtf").toStdString();
        struct Case { size_t length; const char* needle; };
        for (Case c : {Case{0, "magic"}, Case{5, "magic"}, Case{20, "truncated header"},
                       Case{kMgbtfFixedHeaderBytes - 1, "truncated header"},
                       Case{kMgbtfFixedHeaderBytes + 10, "truncated direction lists"},
                       Case{size_t(payloadOffset) - 1, "payload"},
                       Case{full.size() - 1, "truncated payload"}}) {
            writeFileAtomic(cut, full.substr(0, c.length));
            expectOpenError(cut, c.needle);
        }
    }

    void inconsistentHeadersAreRefused() {
        QTemporaryDir dir;
        std::string path = dir.filePath("h.mgbtf").toStdString();
        writeMgbtf(path, makeBtf(2, 2));
        const std::string full = readFile(path);
        const std::string bad = dir.filePath("bad.mgbtf").toStdString();
        auto check = [&](size_t offset, auto value, const char* needle) {
            std::string b = full;
            patch(b, offset, value);
            writeFileAtomic(bad, b);
            expectOpenError(bad, needle);
        };
        check(8, uint32_t(2), "unsupported version 2");
        check(12, uint32_t(0), "'width'");
        check(16, uint32_t(1 << 20), "'height'");
        check(12, uint32_t(3), "'payloadBytes'");  // width 3 no longer matches the payload size
        check(20, uint32_t(0), "'lightCount'");
        check(24, uint32_t(80), "'payloadBytes'");
        check(28, uint32_t(7), "unsupported layout 7");
        check(32, uint32_t(4), "'channels'");
        check(36, uint32_t(2), "unsupported scalar type 2");
        check(40, uint64_t(8), "'payloadOffset'");
        check(40, uint64_t(~0ull - 16), "payload");  // offset far beyond the end (no overflow)
        check(48, uint64_t(~0ull), "'payloadBytes'");
        check(kMgbtfFixedHeaderBytes, 3.0f, "not a unit vector");      // light 0's x
        check(kMgbtfFixedHeaderBytes + 8, -1.0f, "below the horizon");  // light 0's z
        std::string wrongMagic = full;
        wrongMagic[0] = 'X';
        writeFileAtomic(bad, wrongMagic);
        expectOpenError(bad, "wrong magic");
        try {
            loadBtf(bad);
            QFAIL("loadBtf accepted a non-BTF file");
        } catch (const Error& e) {
            QVERIFY(std::string(e.what()).find("not a BTF file") != std::string::npos);
        }
        expectOpenError(dir.filePath("missing.mgbtf").toStdString(), "cannot open");
    }

    void failedWriteLeavesNoFile() {
        QTemporaryDir dir;
        std::string path = dir.filePath("no/such/dir/x.mgbtf").toStdString();
        QVERIFY_THROWS_EXCEPTION(Error, writeMgbtf(path, makeBtf(1, 1)));
        QVERIFY(!std::filesystem::exists(path));
    }
};

QTEST_MAIN(TestBtfFile)
#include "test_btf_file.moc"

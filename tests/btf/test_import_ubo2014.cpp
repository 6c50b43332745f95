// Bonn UBO2014 DFMF import: tiny files written here byte by byte in the published layout, with
// known factors; reconstructed values against U·SxV products (after the colour model and the
// cosine), header variants, truncation at every header offset and many payload offsets,
// inconsistent fields, the loader's dispatch.
#include <Imath/half.h>

#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "expect_error.h"
#include "graph/atomic_file.h"
#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/btf/btf_data.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/btf_loader.h"
#include "nodes/btf/import_ubo2014.h"

using namespace mg;

namespace {

struct DfmfSpec {
    uint32_t metaVersion = 4;
    bool rotations = true;
    uint32_t rotationCount = 2;
    bool cosine = false;
    int colorModel = 0;
    std::array<int, 3> scalarBytes{4, 4, 4};
    std::array<int, 3> components{3, 2, 1};
    int width = 3, height = 2;
    // (θ, φ) in radians.
    std::vector<std::pair<float, float>> lights{
        {0.0f, 0.0f}, {0.5f, 0.0f}, {0.5f, 2.0f}, {1.1f, 4.0f}};
    std::vector<std::pair<float, float>> views{{0.0f, 0.0f}, {0.7f, 1.0f}, {1.2f, 3.0f}};
    std::string xml = "<measurement name=\"test\"/>";
};

int rowCount(const DfmfSpec& s) {
    return int(s.lights.size() * s.views.size());
}
int texelCount(const DfmfSpec& s) {
    return s.width * s.height;
}

// Deterministic factor values, exact in half precision (multiples of 1/64 in [-1, 1]).
float uValue(int c, int r, int k) {
    return float(((r * 7 + k * 13 + c * 5) % 97) - 48) / 64.0f;
}
float sxvValue(int c, int t, int k, int model) {
    float v = float(((t * 11 + k * 3 + c * 17) % 89) - 30) / 64.0f;
    // log models: keep the log channel small so exp() stays in range
    return (model >= 9 && c == 0) ? v / 4.0f : v;
}

template <typename T>
void put(std::string& out, T v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

void putScalar(std::string& out, int bytes, float v) {
    if (bytes == 2)
        put(out, Imath::half(v).bits());
    else if (bytes == 4)
        put(out, v);
    else
        put(out, double(v));
}

std::string fixed80(const std::string& s) {
    std::string f(80, '\0');
    std::memcpy(f.data(), s.data(), std::min<size_t>(s.size(), 80));
    return f;
}

struct Offsets {
    size_t metaEnd = 0, samplingEnd = 0, colorEnd = 0;
    std::array<size_t, 3> channelStart{};
};

std::string buildDfmf(const DfmfSpec& s, Offsets* offsets = nullptr) {
    std::string out = "!DFMF08FC";
    if (s.rotations) out += 'R';
    std::string meta;
    put(meta, s.metaVersion);
    meta += fixed80("test gonioreflectometer") + fixed80("test sensor") + fixed80("test lamp");
    put(meta, 12.5f);
    put(meta, 1.0f);
    put(meta, 0.9f);
    put(meta, 1.1f);
    if (s.metaVersion > 1) put(meta, uint32_t(s.cosine));
    if (s.metaVersion > 2) {
        put(meta, uint32_t(s.xml.size()));
        meta += s.xml;
    }
    if (s.metaVersion > 3) {
        put(meta, uint32_t(3));
        for (std::string n : {"Y", "U", "V"}) {
            put(meta, uint32_t(n.size()));
            meta += n;
        }
    }
    put(out, uint32_t(meta.size() + 4));
    out += meta;
    if (offsets) offsets->metaEnd = out.size();
    put(out, uint32_t(s.views.size()));
    for (auto [t, p] : s.views) {
        put(out, t);
        put(out, p);
        put(out, uint32_t(s.lights.size()));
        for (auto [lt, lp] : s.lights) {
            put(out, lt);
            put(out, lp);
        }
    }
    put(out, uint32_t(s.width));
    put(out, uint32_t(s.height));
    if (s.rotations) {
        put(out, s.rotationCount);
        for (uint32_t i = 0; i < s.rotationCount * 9; ++i) put(out, float(i % 4 == 0));
    }
    if (offsets) offsets->samplingEnd = out.size();
    put(out, uint32_t(*std::max_element(s.components.begin(), s.components.end())));
    put(out, int32_t(s.colorModel));
    for (int i = 0; i < 3; ++i) put(out, 0.0f);
    for (int i = 0; i < 9; ++i) put(out, float(i % 4 == 0));
    if (offsets) offsets->colorEnd = out.size();
    for (int c = 0; c < 3; ++c) {
        if (offsets) offsets->channelStart[c] = out.size();
        const int sb = s.scalarBytes[c], C = s.components[c];
        out += char(sb);
        put(out, uint32_t(C));
        put(out, uint32_t(rowCount(s)));
        put(out, uint32_t(texelCount(s)));
        for (int k = 0; k < C; ++k) putScalar(out, sb, float(C - k));  // singular values
        for (int r = 0; r < rowCount(s); ++r)
            for (int k = 0; k < C; ++k) putScalar(out, sb, uValue(c, r, k));
        for (int t = 0; t < texelCount(s); ++t)
            for (int k = 0; k < C; ++k) putScalar(out, sb, sxvValue(c, t, k, s.colorModel));
    }
    return out;
}

// Reference reconstruction in double straight from the formula in DESIGN.md §6 / btflib, before
// any cosine handling.
glm::dvec3 expected(const DfmfSpec& s, int x, int y, int l, int v) {
    double ch[3];
    for (int c = 0; c < 3; ++c) {
        double sum = 0;
        for (int k = 0; k < s.components[c]; ++k)
            sum += double(uValue(c, v * int(s.lights.size()) + l, k)) *
                   double(sxvValue(c, y * s.width + x, k, s.colorModel));
        ch[c] = sum;
    }
    const double eps = 1e-5;
    auto yuv = [](double Y, double U, double V) {
        return glm::dvec3(Y + 1.13983 * V, Y - 0.39465 * U - 0.5806 * V, Y + 2.03211 * U);
    };
    glm::dvec3 rgb;
    switch (s.colorModel) {
        case 0:
            rgb = {ch[0], ch[1], ch[2]};
            break;
        case 1:
            rgb = yuv(ch[0], ch[1], ch[2]);
            break;
        case 9:
            rgb = yuv(std::exp(ch[0]) - eps, ch[1], ch[2]);
            break;
        case 10: {
            auto sl = [&](double t) {
                return (t < 0 ? -1 : 1) * std::exp(std::abs(t) + std::log(eps));
            };
            rgb = yuv(std::exp(ch[0]) - eps, sl(ch[1]), sl(ch[2]));
            break;
        }
        case 11: {
            double Y = std::exp(ch[0]) - eps;
            rgb = yuv(Y, ch[1] * (Y + eps), ch[2] * (Y + eps));
            break;
        }
        case 12:
            rgb = {std::exp(ch[0]) - eps, std::exp(ch[1]) - eps, std::exp(ch[2]) - eps};
            break;
        default:
            qFatal("model");
    }
    (void)l;
    return rgb;  // as stored (the cosine handling is applied by the caller)
}

}  // namespace

class TestImportUbo2014 : public QObject {
    Q_OBJECT
    QTemporaryDir tmp_;
    std::string path(const char* name) const { return (tmp_.path() + "/" + name).toStdString(); }

private slots:
    void values_data() {
        QTest::addColumn<int>("version");
        QTest::addColumn<bool>("rotations");
        QTest::addColumn<int>("rotationCount");
        QTest::addColumn<bool>("cosine");
        QTest::addColumn<int>("model");
        QTest::addColumn<int>("s0");
        QTest::addColumn<int>("s1");
        QTest::addColumn<int>("s2");
        QTest::newRow("v4 R float rgb") << 4 << true << 2 << false << 0 << 4 << 4 << 4;
        QTest::newRow("v4 R half/float/double logYUV")
            << 4 << true << 2 << false << 11 << 2 << 4 << 8;
        QTest::newRow("v4 R no rotations in block") << 4 << true << 0 << false << 11 << 4 << 4 << 4;
        QTest::newRow("v3 no R double cosine") << 3 << false << 0 << true << 0 << 8 << 8 << 8;
        QTest::newRow("v2 R half cosine logYUV") << 2 << true << 3 << true << 11 << 2 << 2 << 2;
        QTest::newRow("v1 no R float") << 1 << false << 0 << false << 0 << 4 << 4 << 4;
        QTest::newRow("v4 yuv") << 4 << true << 1 << false << 1 << 4 << 4 << 4;
        QTest::newRow("v4 logY uv") << 4 << true << 1 << false << 9 << 4 << 4 << 4;
        QTest::newRow("v4 log yuv") << 4 << false << 0 << true << 10 << 8 << 8 << 8;
        QTest::newRow("v4 log rgb") << 4 << true << 1 << false << 12 << 4 << 2 << 4;
    }
    void values() {
        QFETCH(int, version);
        QFETCH(bool, rotations);
        QFETCH(int, rotationCount);
        QFETCH(bool, cosine);
        QFETCH(int, model);
        QFETCH(int, s0);
        QFETCH(int, s1);
        QFETCH(int, s2);
        DfmfSpec s;
        s.metaVersion = uint32_t(version);
        s.rotations = rotations;
        s.rotationCount = uint32_t(rotationCount);
        s.cosine = cosine;
        s.colorModel = model;
        s.scalarBytes = {s0, s1, s2};
        const std::string file = path("values.btf");
        writeFileAtomic(file, buildDfmf(s));

        Ubo2014Header h = readUbo2014Header(file);
        QCOMPARE(h.metaVersion, uint32_t(version));
        QCOMPARE(h.rotationsStored, rotations);
        QCOMPARE(h.rotationCount, rotations ? uint32_t(rotationCount) : 0u);
        QCOMPARE(h.cosineInData, cosine && version > 1);
        QCOMPARE(h.colorModel, model);
        QCOMPARE(h.width, 3);
        QCOMPARE(h.height, 2);
        QCOMPARE(h.measurementSetup, std::string("test gonioreflectometer"));
        QCOMPARE(h.xml, version > 2 ? s.xml : std::string());
        const std::vector<std::string> yuvNames{"Y", "U", "V"}, rgbNames{"R", "G", "B"};
        QVERIFY(h.channelNames == (version > 3 ? yuvNames : rgbNames));
        QCOMPARE(int(h.channels.size()), 3);
        QCOMPARE(h.channels[0].scalarBytes, s0);
        QCOMPARE(h.channels[2].scalarBytes, s2);
        QCOMPARE(h.channels[1].components, 2u);
        QCOMPARE(h.pixelsPerMm, 12.5f);

        auto btf = loadUbo2014(file);
        QCOMPARE(btf->width(), 3);
        QCOMPARE(btf->height(), 2);
        QCOMPARE(int(btf->lights().directions.size()), 4);
        QCOMPARE(int(btf->views().directions.size()), 3);
        // Directions: (sinθ cosφ, sinθ sinφ, cosθ) from the radians in the file.
        glm::vec3 d = btf->lights().directions[3];
        QVERIFY(std::abs(d.x - std::sin(1.1f) * std::cos(4.0f)) < 1e-6f);
        QVERIFY(std::abs(d.y - std::sin(1.1f) * std::sin(4.0f)) < 1e-6f);
        QVERIFY(std::abs(d.z - std::cos(1.1f)) < 1e-6f);
        QCOMPARE(btf->views().directions[0], glm::vec3(0, 0, 1));

        const double tol = 2e-5;
        const bool flagged = cosine && version > 1;
        // Default (IncludeCosine): values carry the light cosine, like .mgbtf and photographs.
        auto check = [&](const Ubo2014Btf& b, DfmfCosine mode) {
            std::vector<float> row(b.abrdfFloatCount() * 3);
            int checked = 0;
            for (int y = 0; y < 2; ++y) {
                b.abrdfRow(y, 0, 3, row.data());
                for (int x = 0; x < 3; ++x)
                    for (int v = 0; v < 3; ++v)
                        for (int l = 0; l < 4; ++l) {
                            double cosL = std::cos(double(s.lights[l].first));
                            double scale = 1.0;
                            if (mode == DfmfCosine::IncludeCosine && !flagged) scale = cosL;
                            if (mode == DfmfCosine::DivideWhenFlagged && flagged)
                                scale = 1.0 / cosL;
                            glm::dvec3 e = expected(s, x, y, l, v) * scale;
                            glm::vec3 got = b.value(x, y, l, v);
                            const float* a = row.data() + (size_t(x) * 12 + v * 4 + l) * 3;
                            for (int c = 0; c < 3; ++c) {
                                double bound = tol * std::max(1.0, std::abs(e[c]));
                                QVERIFY2(std::abs(got[c] - e[c]) <= bound,
                                         qPrintable(QString("value(%1,%2,%3,%4)[%5] = %6, want %7")
                                                        .arg(x)
                                                        .arg(y)
                                                        .arg(l)
                                                        .arg(v)
                                                        .arg(c)
                                                        .arg(got[c])
                                                        .arg(e[c])));
                                QVERIFY2(
                                    std::abs(a[c] - e[c]) <= bound,
                                    qPrintable(QString("abrdfRow %1 want %2").arg(a[c]).arg(e[c])));
                                ++checked;
                            }
                        }
            }
            QCOMPARE(checked, 2 * 3 * 3 * 4 * 3);
        };
        check(*btf, DfmfCosine::IncludeCosine);
        for (DfmfCosine mode : {DfmfCosine::DivideWhenFlagged, DfmfCosine::AsStored}) {
            Ubo2014Options o;
            o.cosine = mode;
            check(*loadUbo2014(file, o), mode);
        }
        // The loader picks the importer by content.
        const BtfSummary summary = summarizeBtf(file);
        QCOMPARE(summary.format, std::string("ubo2014"));
        const std::string info = summary.description;
        QVERIFY2(info.find("colour model " + std::to_string(model)) != std::string::npos,
                 info.c_str());
        auto any = loadBtf(file);
        QVERIFY(dynamic_cast<const Ubo2014Btf*>(any.get()) != nullptr);
        QCOMPARE(any->value(2, 1, 1, 2), btf->value(2, 1, 1, 2));
        // `btf info` reads the header only and reports what the full load gives.
        QCOMPARE(summary.description, describeUbo2014(readUbo2014Header(file)));
        QCOMPARE(summary.width, any->width());
        QCOMPARE(summary.height, any->height());
        QCOMPARE(summary.lights.directions, any->lights().directions);
        QCOMPARE(summary.views.directions, any->views().directions);
        QCOMPARE(summary.bytes, uint64_t(std::filesystem::file_size(file)));
    }

    // Cut the file at every header offset and at many payload offsets: always an mg::Error
    // naming the file and saying "truncated", never a crash or a silently short BTF.
    void truncatedEverywhere() {
        DfmfSpec s;
        s.colorModel = 11;
        s.scalarBytes = {2, 4, 8};
        Offsets off;
        const std::string full = buildDfmf(s, &off);
        const std::string file = path("cut.btf");
        std::vector<size_t> cuts;
        for (size_t i = 0; i < off.colorEnd + 40; ++i) cuts.push_back(i);
        for (size_t i = off.colorEnd + 40; i < full.size(); i += 7) cuts.push_back(i);
        cuts.push_back(full.size() - 1);
        for (size_t cut : cuts) {
            writeFileAtomic(file, full.substr(0, cut));
            for (int pass = 0; pass < 2; ++pass) {
                try {
                    if (pass == 0)
                        loadUbo2014(file);
                    else
                        readUbo2014Header(file);
                    QFAIL(qPrintable(QString("no error at cut %1").arg(cut)));
                } catch (const Error& e) {
                    std::string m = e.what();
                    QVERIFY2(m.find(file) != std::string::npos, m.c_str());
                    QVERIFY2(m.find("truncated") != std::string::npos ||
                                 (cut < 9 && m.find("signature") != std::string::npos),
                             qPrintable(QString("cut %1: %2").arg(cut).arg(m.c_str())));
                }
            }
        }
        writeFileAtomic(file, full);
        QVERIFY(loadUbo2014(file) != nullptr);
    }

    void inconsistentFields() {
        DfmfSpec s;
        Offsets off;
        const std::string full = buildDfmf(s, &off);
        const std::string file = path("bad.btf");
        auto patched = [&](size_t at, auto value) {
            std::string b = full;
            std::memcpy(b.data() + at, &value, sizeof value);
            writeFileAtomic(file, b);
        };
        auto load = [&] { loadUbo2014(file); };
        // rows of channel 0 (after u8 scalar size and u32 C)
        patched(off.channelStart[0] + 5, uint32_t(13));
        expectError(load, {file, "channel 0", "rows", "views × lights = 12"});
        patched(off.channelStart[1] + 9, uint32_t(5));
        expectError(load, {file, "channel 1", "columns", "width × height = 6"});
        patched(off.channelStart[2], uint8_t(3));
        expectError(load, {file, "channel 2 scalar size is 3"});
        // an absurd component count must not allocate: it is checked against the length
        patched(off.channelStart[0] + 1, uint32_t(0xFFFFFFF0u));
        expectError(load, {file, "channel 0"});
        patched(10, uint32_t(999));  // meta size
        expectError(load, {file, "meta block size"});
        patched(14, uint32_t(7));  // meta version
        expectError(load, {file, "unsupported meta block version 7"});
        patched(off.samplingEnd + 4, int32_t(3));  // colour model PCA
        expectError(load, {file, "unsupported colour model 3"});
        patched(off.samplingEnd + 4, int32_t(-2));
        expectError(load, {file, "unsupported colour model -2"});
        // view 1's light count (view 0: θ, φ, n, 4 × (θ, φ) = 44 bytes; then view 1's θ, φ)
        patched(off.metaEnd + 4 + 44 + 8, uint32_t(3));
        expectError(load, {file, "view 1 has 3 lights", "per-view light sets"});
        patched(off.metaEnd + 4 + 44 + 12, 0.25f);  // view 1's first light θ
        expectError(load, {file, "view 1 light 0 differs"});
        patched(off.metaEnd, uint32_t(0));
        expectError(load, {file, "view count is 0"});
        patched(off.metaEnd + 4, 2.0f);  // view 0 below the horizon (θ = 2 rad)
        expectError(load, {file, "view directions"});
        std::string other = full;
        std::memcpy(other.data(), "!FMF12FCE", 9);
        writeFileAtomic(file, other);
        expectError(load, {file, "only DFMF"});
        writeFileAtomic(file, "hello world, not a BTF at all");
        expectError(load, {file, "not a UBO2014 DFMF file"});
        expectError([&] { loadBtf(file); }, {file, "not a UBO2014 DFMF file"});  // by extension
        const std::string text = path("notes.txt");
        writeFileAtomic(text, "hello world, not a BTF at all");
        expectError([&] { loadBtf(text); }, {text, "not a BTF file this build can read"});
        std::string nan = full;
        float bad = std::nanf("");
        std::memcpy(nan.data() + full.size() - 4, &bad, 4);
        writeFileAtomic(file, nan);
        expectError(load, {file, "non-finite"});
        // trailing bytes are tolerated (the MATLAB reader ignores them too)
        writeFileAtomic(file, full + "trailer");
        QVERIFY(loadUbo2014(file) != nullptr);
    }

    void unsupportedModelMessage() {
        QVERIFY(!isSupportedDfmfColorModel(2));
        expectError([] { dfmfToRgb(4, glm::vec3(1)); }, {"unsupported colour model 4"});
        DfmfModel m;
        m.width = m.height = 1;
        m.lights.directions = {{0, 0, 1}};
        m.views.directions = {{0, 0, 1}};
        m.colorModel = 5;
        expectError([&] { Ubo2014Btf b(std::move(m)); }, {"unsupported colour model 5"});
    }

    void sameForAnyThreadCount() {
        DfmfSpec s;
        s.colorModel = 11;
        s.width = 40;
        s.height = 30;
        const std::string file = path("threads.btf");
        writeFileAtomic(file, buildDfmf(s));
        setThreadCount(1);
        auto a = loadUbo2014(file);
        setThreadCount(2);
        auto b = loadUbo2014(file);
        QCOMPARE(a->contentHash(), b->contentHash());
        QCOMPARE(hashBtfContent(*a), hashBtfContent(*b));
        // whole-row reconstruction: bit-identical for 1 and 2 threads, and equal to value()
        std::vector<float> one(a->abrdfFloatCount() * 40), two(one.size());
        setThreadCount(1);
        a->abrdfRow(7, 0, 40, one.data());
        setThreadCount(2);
        a->abrdfRow(7, 0, 40, two.data());
        QVERIFY(std::memcmp(one.data(), two.data(), one.size() * sizeof(float)) == 0);
        for (int x : {0, 9, 39}) {
            glm::vec3 v = a->value(x, 7, 3, 2);
            const float* p = one.data() + (size_t(x) * 12 + 2 * 4 + 3) * 3;
            for (int c = 0; c < 3; ++c)
                QVERIFY(std::abs(p[c] - v[c]) <= 1e-5f * std::max(1.0f, std::abs(v[c])));
        }
    }

    void loaderDispatch() {
        // .mgbtf by its magic (whatever the extension), a folder as an image set.
        BtfData d(2, 1, smallSampling(), smallSampling());
        d.set(1, 0, 3, 4, {0.25f, 0.5f, 0.75f});
        const std::string native = path("native.data");
        writeMgbtf(native, d);
        auto n = loadBtf(native);
        QCOMPARE(n->value(1, 0, 3, 4), glm::vec3(0.25f, 0.5f, 0.75f));
        const BtfSummary summary = summarizeBtf(native);
        QCOMPARE(summary.format, std::string("mgbtf"));
        QVERIFY(summary.description.find("mgbtf") == 0);
        QCOMPARE(summary.width, 2);
        QCOMPARE(summary.height, 1);
        QCOMPARE(summary.lights.directions, smallSampling().directions);
        QCOMPARE(summary.bytes, uint64_t(std::filesystem::file_size(native)));
        expectError([&] { loadBtf(path("missing.btf")); }, {"missing.btf", "does not exist"});
        const std::string empty = path("emptydir");
        std::filesystem::create_directories(empty);
        expectError([&] { loadBtf(empty); }, {empty, "no image named like"});
    }
};

QTEST_GUILESS_MAIN(TestImportUbo2014)
#include "test_import_ubo2014.moc"

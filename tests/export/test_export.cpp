// Exports: baked maps (roughness and albedo estimators against BTFs acquired with known GGX
// parameters), the MaterialX document (well-formed XML, every reference resolves, files
// exist), the Bonn image set (file names and values re-parse with the importer), the
// export.bake_maps node, and `mesograph-cli export` / `render` end to end.
#include <QProcess>
#include <QTemporaryDir>
#include <QXmlStreamReader>
#include <QtTest>
#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>
#include <map>
#include <set>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "nodes/btf/acquire.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/import_image_set.h"
#include "nodes/export/bake_maps.h"
#include "nodes/export/bonn_export.h"
#include "nodes/export/export_value.h"
#include "nodes/export/materialx.h"
#include "nodes/io/image_file.h"
#include "nodes/register_all.h"

using namespace mg;
namespace fs = std::filesystem;

namespace {

BtfData flatGgx(float roughness, float albedo, BrdfModel model = BrdfModel::Ggx) {
    const Image height = Image::single(4, 4);
    AcquireParams p;
    p.brdf.model = model;
    p.brdf.roughness = roughness;
    p.brdf.specular = 0.08f;
    p.albedo = glm::vec3(albedo);
    p.shadows = false;
    const AngularSampling s = bonn81Sampling();
    return acquireBtf(height, nullptr, p, s, s);
}

Image sine(int size, float amplitude) {
    Image image = Image::single(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            image.at(x, y) =
                amplitude * std::sin(6.2831853f * x / size) * std::cos(6.2831853f * y / size);
    return image;
}

// Elements by name, and every (attribute, value) that points at another element.
struct MtlxScan {
    QString rootVersion;
    std::set<QString> names, nodegraphOutputs;           // outputs as "graph/output"
    std::vector<std::pair<QString, QString>> nodeRefs;   // (referrer, nodename)
    std::vector<std::pair<QString, QString>> graphRefs;  // (nodegraph, output)
    std::vector<QString> files;
    std::map<QString, QString> fileColorspace;
    std::set<QString> elementTypes;
};

MtlxScan scanMtlx(const QString& path, QString& error) {
    MtlxScan scan;
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly)) {
        error = "cannot open";
        return scan;
    }
    QXmlStreamReader xml(&file);
    std::vector<QString> stack;
    while (!xml.atEnd()) {
        xml.readNext();
        if (xml.isStartElement()) {
            const auto a = xml.attributes();
            const QString tag = xml.name().toString();
            scan.elementTypes.insert(tag);
            if (stack.empty()) scan.rootVersion = a.value("version").toString();
            if (a.hasAttribute("name") && tag != "input") {
                scan.names.insert(a.value("name").toString());
                if (tag == "output" && stack.size() >= 2)
                    scan.nodegraphOutputs.insert(stack.back() + "/" + a.value("name").toString());
            }
            if (a.hasAttribute("nodename"))
                scan.nodeRefs.push_back({tag, a.value("nodename").toString()});
            if (a.hasAttribute("nodegraph"))
                scan.graphRefs.push_back(
                    {a.value("nodegraph").toString(), a.value("output").toString()});
            if (tag == "input" && a.value("type") == QLatin1String("filename")) {
                scan.files.push_back(a.value("value").toString());
                scan.fileColorspace[a.value("value").toString()] = a.value("colorspace").toString();
            }
            stack.push_back(a.value("name").toString());
        } else if (xml.isEndElement()) {
            stack.pop_back();
        }
    }
    if (xml.hasError()) error = xml.errorString() + " at line " + QString::number(xml.lineNumber());
    return scan;
}

QString cli() {
    return QString(MG_BIN_DIR) + "/mesograph-cli";
}

}  // namespace

class TestExport : public QObject {
    Q_OBJECT

private slots:
    void roughnessEstimateRecoversGgx_data() {
        QTest::addColumn<float>("roughness");
        QTest::newRow("0.25") << 0.25f;
        QTest::newRow("0.4") << 0.4f;
        QTest::newRow("0.6") << 0.6f;
    }
    void roughnessEstimateRecoversGgx() {
        QFETCH(float, roughness);
        const BtfData btf = flatGgx(roughness, 0.5f);
        Image r, a;
        estimateRoughnessAndAlbedo(btf, 65.0f, r, a);
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) {
                QVERIFY2(std::abs(r.at(x, y) - roughness) <= 0.08f,
                         qPrintable(QString("estimated %1").arg(r.at(x, y))));
                for (int c = 0; c < 3; ++c)
                    QVERIFY2(std::abs(a.at(x, y, c) - 0.5f) < 0.05f,
                             qPrintable(QString("albedo %1").arg(a.at(x, y, c))));
            }
    }

    void lambertIsMatte() {
        const BtfData btf = flatGgx(0.3f, 0.7f, BrdfModel::Lambert);
        Image r, a;
        estimateRoughnessAndAlbedo(btf, 65.0f, r, a);
        QCOMPARE(r.at(1, 2), 1.0f);
        QVERIFY(std::abs(a.at(1, 2, 1) - 0.7f) < 0.01f);
    }

    void bakedMapsOfARelief() {
        // Photometric-stereo normals of an acquired relief follow the analytic slope.
        const Image height = sine(32, 2.0f);
        AcquireParams p;
        p.brdf.model = BrdfModel::Lambert;
        p.shadows = false;
        const AngularSampling s = bonn81Sampling();
        const BtfData btf = acquireBtf(height, nullptr, p, s, s);
        BakeParams bake;
        bake.size = 16;
        const BakedMaps maps = bakeBtfMaps(btf, bake);
        QCOMPARE(maps.normal.width(), 16);
        QCOMPARE(maps.roughness.height(), 16);
        // At x = 0 the slope dh/dx = 2 · 2π/32 cos(2πy/32) is largest (y = 0): n.x < 0.
        QVERIFY(maps.normal.at(0, 0, 0) < -0.2f);
        QVERIFY(maps.normal.at(8, 0, 0) > 0.2f);
        const BakedMaps plain = bakeHeightfieldMaps(height, 1.0f);
        const float dx = 0.5f * (height.at(1, 0) - height.at(31, 0));
        QVERIFY(std::abs(plain.normal.at(0, 0, 0) + dx / std::sqrt(1 + dx * dx)) < 1e-5f);
    }

    void materialxIsWellFormedWithValidReferences() {
        QTemporaryDir tmp;
        const BakedMaps maps = bakeHeightfieldMaps(sine(16, 1.0f), 1.0f);
        BakedMaps full = maps;
        full.albedo = Image(16, 16, {"R", "G", "B"}, 0.4f);
        full.roughness = Image(16, 16, {"roughness"}, 0.5f);
        MaterialxExportOptions options;
        options.name = "Leather 02";
        const fs::path dir = fs::path(tmp.path().toStdString()) / "mtlx";
        const MaterialxExport result = writeMaterialx(full, dir, options);
        QCOMPARE(result.document.filename().string(), std::string("Leather_02.mtlx"));
        QCOMPARE(int(result.files.size()), 5);
        QString error;
        const MtlxScan scan = scanMtlx(QString::fromStdString(result.document.string()), error);
        QVERIFY2(error.isEmpty(), qPrintable(error));
        QCOMPARE(scan.rootVersion, QString("1.38"));
        for (const char* t : {"nodegraph", "image", "normalmap", "standard_surface", "displacement",
                              "surfacematerial"})
            QVERIFY2(scan.elementTypes.count(t), t);
        for (const auto& [from, to] : scan.nodeRefs)
            QVERIFY2(scan.names.count(to), qPrintable(from + " -> " + to));
        for (const auto& [graph, output] : scan.graphRefs)
            QVERIFY2(scan.nodegraphOutputs.count(graph + "/" + output),
                     qPrintable(graph + "/" + output));
        QCOMPARE(int(scan.files.size()), 4);
        for (const QString& f : scan.files) {
            QVERIFY2(!fs::path(f.toStdString()).is_absolute(), qPrintable(f));
            QVERIFY2(fs::exists(dir / f.toStdString()), qPrintable(f));
            const Image decoded = readImageFile((dir / f.toStdString()).string());
            QCOMPARE(decoded.width(), 16);
        }
        QCOMPARE(scan.fileColorspace.at("Leather_02_albedo.png"), QString("srgb_texture"));
        QCOMPARE(scan.fileColorspace.at("Leather_02_normal.png"), QString());
        // The normal map stores (n + 1) / 2 with green flipped to +y up.
        const Image normal = readImageFile((dir / "Leather_02_normal.png").string());
        QVERIFY(std::abs(normal.at(3, 5, 1) - (0.5f - 0.5f * full.normal.at(3, 5, 1))) <
                1.0f / 255);
        // The height map spans [0, 1] over the height range.
        const Image h = readImageFile((dir / "Leather_02_height.png").string());
        float lo = 1, hi = 0;
        for (float v : h.pixels()) lo = std::min(lo, v), hi = std::max(hi, v);
        QVERIFY(lo == 0.0f && hi == 1.0f);
    }

    void heightfieldOnlyDocumentUsesConstants() {
        const std::string doc =
            materialxDocument("m", "", "", "m_normal.png", "", 0.0f, MaterialxExportOptions{});
        QVERIFY(doc.find("base_color\" type=\"color3\" value=\"0.3, 0.14, 0.07\"") !=
                std::string::npos);
        QVERIFY(doc.find("displacement") == std::string::npos);
        QXmlStreamReader xml(QByteArray::fromStdString(doc));
        while (!xml.atEnd()) xml.readNext();
        QVERIFY(!xml.hasError());
    }

    void bonnExportReparses_data() {
        QTest::addColumn<QString>("encoding");
        QTest::addColumn<float>("tolerance");
        QTest::newRow("srgb16") << "srgb16" << 1e-4f;
        QTest::newRow("exr") << "exr" << 2e-3f;
        QTest::newRow("srgb8") << "srgb8" << 0.01f;
    }
    void bonnExportReparses() {
        QFETCH(QString, encoding);
        QFETCH(float, tolerance);
        const AngularSampling s = smallSampling();
        BtfData btf(5, 3, s, bonn81Sampling());
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 5; ++x)
                for (int l = 0; l < 13; ++l)
                    for (int v = 0; v < 81; ++v)
                        btf.set(x, y, l, v,
                                glm::vec3(0.05f + 0.01f * l, 0.1f + 0.01f * (v % 50),
                                          0.02f * float(x + y)));
        QTemporaryDir tmp;
        const fs::path dir = fs::path(tmp.path().toStdString()) / "set";
        const BonnExportResult r =
            exportBonnImageSet(btf, dir, bonnEncodingFromName(encoding.toStdString()));
        QCOMPARE(r.images, 13 * 81);
        QCOMPARE(r.clippedValues, size_t(0));
        // Names: one folder per view, "tl pl tv pv" file names with integer degrees.
        QVERIFY(fs::is_directory(dir / "tv000_pv000"));
        QVERIFY(fs::is_directory(dir / "tv075_pv345"));
        const std::string ext = encoding == "exr" ? ".exr" : ".png";
        QVERIFY(fs::exists(dir / "tv030_pv060" / ("tl060 pl300 tv030 pv060" + ext)));
        QVERIFY(!fs::exists(fs::path(tmp.path().toStdString()) / ".set.partial"));
        const ImageSetLayout layout = scanImageSet(dir);
        QCOMPARE(int(layout.lights.directions.size()), 13);
        QCOMPARE(int(layout.views.directions.size()), 81);
        const auto back = importImageSet(layout);
        QCOMPARE(back->width(), 5);
        QCOMPARE(back->height(), 3);
        for (int l = 0; l < 13; ++l)
            for (int v = 0; v < 81; v += 7) {
                const int lb = nearestDirection(back->lights(), s.directions[size_t(l)]);
                const int vb = nearestDirection(back->views(), btf.views().directions[size_t(v)]);
                QVERIFY(glm::length(back->lights().directions[size_t(lb)] -
                                    s.directions[size_t(l)]) < 1e-5f);
                for (int y = 0; y < 3; ++y)
                    for (int x = 0; x < 5; ++x) {
                        const glm::vec3 a = btf.value(x, y, l, v), b = back->value(x, y, lb, vb);
                        for (int c = 0; c < 3; ++c)
                            QVERIFY2(std::abs(a[c] - b[c]) <= tolerance * std::max(a[c], 0.1f),
                                     qPrintable(QString("%1 vs %2").arg(a[c]).arg(b[c])));
                    }
            }
    }

    void bonnExportRefusesBadTargets() {
        QTemporaryDir tmp;
        const BtfData btf(2, 2, smallSampling(), smallSampling());
        const fs::path dir = fs::path(tmp.path().toStdString()) / "full";
        fs::create_directories(dir);
        writeFileAtomic(dir / "keep.txt", "x");
        QVERIFY_THROWS_EXCEPTION(Error, exportBonnImageSet(btf, dir, BonnEncoding::Srgb8));
        QVERIFY(fs::exists(dir / "keep.txt"));
        AngularSampling close;
        close.directions = {directionFromDegrees(30.0, 10.2), directionFromDegrees(30.0, 9.9)};
        const BtfData collide(1, 1, close, smallSampling());
        try {
            exportBonnImageSet(collide, fs::path(tmp.path().toStdString()) / "c",
                               BonnEncoding::Srgb8);
            QFAIL("expected an error");
        } catch (const Error& e) {
            QVERIFY2(QString(e.what()).contains("round to"), e.what());
        }
    }

    void exportGraphValueWritesEveryTargetAndRefusesMismatches() {
        QTemporaryDir tmp;
        const fs::path root = tmp.path().toStdString();
        BtfData btf(4, 4, smallSampling(), smallSampling());
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x)
                for (int l = 0; l < 13; ++l)
                    for (int v = 0; v < 13; ++v) btf.set(x, y, l, v, glm::vec3(0.1f + 0.01f * x));
        ExportRequest all;
        all.materialxDir = root / "mx";
        all.bonnDir = root / "bonn";
        all.mgbtfFile = root / "out.mgbtf";
        all.name = "leather";
        const ExportSummary summary = exportGraphValue(btf, PortType::Btf, "node 'b'", all);
        QCOMPARE(int(summary.written.size()), 3);
        QVERIFY(fs::exists(root / "mx" / "leather.mtlx"));
        QCOMPARE(int(scanImageSet(root / "bonn").files.size()), 13 * 13);
        QCOMPARE(hashBtfContent(*openMgbtf(root / "out.mgbtf")), hashBtfContent(btf));
        QVERIFY(summary.warnings.empty());

        // A heightfield bakes to MaterialX only; the BTF targets and other types are refused
        // with the output named, and nothing is written for them.
        Image height = Image::single(8, 8, "height");
        ExportRequest heightOnly;
        heightOnly.materialxDir = root / "mx_height";
        QCOMPARE(int(exportGraphValue(height, PortType::Image, "h", heightOnly).written.size()),
                 1);
        ExportRequest bonn;
        bonn.bonnDir = root / "refused";
        try {
            exportGraphValue(height, PortType::Image, "node 'crack'", bonn);
            QFAIL("expected an error");
        } catch (const Error& e) {
            QVERIFY2(QString(e.what()).contains("node 'crack'") &&
                         QString(e.what()).contains("need a Btf"),
                     e.what());
        }
        QVERIFY(!fs::exists(root / "refused"));
        QVERIFY_THROWS_EXCEPTION(Error, exportGraphValue(height, PortType::SiteSet, "s", all));
        QVERIFY_THROWS_EXCEPTION(Error, exportGraphValue(btf, PortType::Btf, "b", {}));
    }

    void bakeMapsNodeIsRegistered() {
        const NodeDef* def = builtinRegistry().find("export.bake_maps");
        QVERIFY(def);
        QCOMPARE(int(def->outputs.size()), 4);
    }

    void cliExportAndRender() {
        if (!fs::exists(cli().toStdString())) QSKIP("mesograph-cli is not built");
        QTemporaryDir tmp;
        const QString root = tmp.path();
        // A graph: constant-free relief from a file → btf.acquire (small sampling).
        writeImageFile(sine(16, 1.5f), (root + "/h.exr").toStdString());
        const std::string graph =
            "{\"format\":\"mesograph-graph\",\"version\":1,\"nodes\":["
            "{\"id\":\"h\",\"type\":\"io.image_read\",\"params\":{\"file\":\"" +
            (root + "/h.exr").toStdString() +
            "\"}},{\"id\":\"acq\",\"type\":\"btf.acquire\",\"params\":"
            "{\"sampling\":\"small\"}}],"
            "\"connections\":[{\"from\":\"h.image\",\"to\":\"acq.height\"}]}";
        writeFileAtomic((root + "/g.mgraph").toStdString(), graph);
        QProcess p;
        p.start(cli(),
                {"export", root + "/g.mgraph", "--output", "acq.btf", "--materialx", root + "/mx",
                 "--bonn", root + "/bonn", "--mgbtf", root + "/out.mgbtf", "--size", "8"});
        QVERIFY(p.waitForFinished(120000));
        QVERIFY2(p.exitCode() == 0, p.readAllStandardError().constData());
        QVERIFY(fs::exists((root + "/mx/acq.mtlx").toStdString()));
        QCOMPARE(readImageFile((root + "/mx/acq_albedo.png").toStdString()).width(), 8);
        QCOMPARE(int(scanImageSet((root + "/bonn").toStdString()).files.size()), 169);
        QCOMPARE(openMgbtf((root + "/out.mgbtf").toStdString())->width(), 16);

        p.start(cli(), {"render", root + "/g.mgraph", "--output", "acq.btf", "--mesh", "sphere",
                        "--light", "40,120", "--view", "60,45", "--size", "64,48", "--compare",
                        "split", "-o", root + "/r.png"});
        QVERIFY(p.waitForFinished(120000));
        QVERIFY2(p.exitCode() == 0, p.readAllStandardError().constData());
        const Image picture = readImageFile((root + "/r.png").toStdString());
        QCOMPARE(picture.width(), 64);
        QCOMPARE(picture.height(), 48);
        QVERIFY(std::abs(picture.at(32, 5, 0) - 0.85f) < 1.0f / 255);  // the split divider
        p.start(cli(), {"render", root + "/g.mgraph", "--output", "h.image", "--mesh", "cube", "-o",
                        root + "/h.png", "--size", "32,32"});
        QVERIFY(p.waitForFinished(120000));
        QVERIFY2(p.exitCode() == 0, p.readAllStandardError().constData());
        p.start(cli(),
                {"render", root + "/g.mgraph", "--output", "acq.nope", "-o", root + "/x.png"});
        QVERIFY(p.waitForFinished(120000));
        QCOMPARE(p.exitCode(), 2);
        QVERIFY(p.readAllStandardError().contains("has no output 'nope'"));
    }
};

QTEST_APPLESS_MAIN(TestExport)
#include "test_export.moc"

// `mesograph-cli btf ...` end to end: acquire, info, sample, slice, convert, and errors.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

#include "graph/atomic_file.h"
#include "nodes/btf/btf_data.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/btf_loader.h"
#include "nodes/io/image_file.h"

using namespace mg;

namespace {

struct Run {
    int code;
    QString out, err;
};

Run cli(const QStringList& args) {
    QProcess p;
    p.start(QString(MG_BIN_DIR) + "/mesograph-cli", args);
    if (!p.waitForFinished(120000)) return {-1, {}, "timeout"};
    return {p.exitCode(), QString::fromUtf8(p.readAllStandardOutput()),
            QString::fromUtf8(p.readAllStandardError())};
}

}  // namespace

class TestBtfCli : public QObject {
    Q_OBJECT
    QTemporaryDir dir_;
    QString path(const char* name) { return dir_.filePath(name); }

private slots:
    void initTestCase() {
        QVERIFY(QFile::exists(QString(MG_BIN_DIR) + "/mesograph-cli"));
        Image h = Image::single(8, 6);
        for (int y = 0; y < 6; ++y) h.at(3, y) = h.at(4, y) = -1.0f;
        writeImageFile(h, path("h.exr").toStdString(), {ImageWriteOptions::Depth::Float});
        Image a(8, 6, {"R", "G", "B"}, 0.5f);
        for (int y = 0; y < 6; ++y) a.at(1, y, 0) = 1.0f;
        writeImageFile(a, path("a.exr").toStdString(), {ImageWriteOptions::Depth::Float});
    }

    void acquireInfoSampleSliceConvert() {
        Run r = cli({"btf", "acquire", "--height", path("h.exr"), "--albedo", path("a.exr"), "--brdf",
                     "ggx", "--roughness", "0.3", "--depth", "4", "--sampling", "small", "-o", path("o.mgbtf")});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains("acquired 8 x 6 texels at 13 lights x 13 views in"), qPrintable(r.err));
        auto btf = loadBtf(path("o.mgbtf").toStdString());
        QCOMPARE(btf->width(), 8);

        r = cli({"btf", "info", path("o.mgbtf"), "--json"});
        QCOMPARE(r.code, 0);
        QJsonObject info = QJsonDocument::fromJson(r.out.toUtf8()).object();
        QCOMPARE(info["format"].toString(), QString("mgbtf"));
        QCOMPARE(info["width"].toInt(), 8);
        QCOMPARE(info["height"].toInt(), 6);
        QCOMPARE(info["light_count"].toInt(), 13);
        QCOMPARE(info["views"].toArray()[7].toArray()[0].toDouble(), 60.0);
        QCOMPARE(info["views"].toArray()[8].toArray()[1].toDouble(), 60.0);
        r = cli({"btf", "info", path("o.mgbtf")});
        QVERIFY(r.code == 0 && r.out.contains("theta 0 (1), 30 (6), 60 (6)"));

        // At sampled directions: the stored value; between them: the interpolated one.
        r = cli({"btf", "sample", path("o.mgbtf"), "--texel", "9,1", "--light", "30,60", "--view", "60,0"});
        QCOMPARE(r.code, 0);
        QStringList rgb = r.out.split(' ', Qt::SkipEmptyParts);
        QCOMPARE(rgb.size(), 3);
        glm::vec3 stored = btf->value(1, 1, 2, 7);
        QCOMPARE(rgb[0].toFloat(), stored.x);
        QCOMPARE(rgb[2].toFloat(), stored.z);
        r = cli({"btf", "sample", path("o.mgbtf"), "--texel", "2,3", "--light", "41,17", "--view", "12,200"});
        BtfInterpolator interp(*btf);
        glm::vec3 want = interp.sample(2, 3, directionFromDegrees(41, 17), directionFromDegrees(12, 200));
        QVERIFY(std::abs(r.out.split(' ')[1].toFloat() - want.y) < 1e-6f);

        r = cli({"btf", "slice", path("o.mgbtf"), "--light", "41,17", "--view", "12,200", "-o", path("s.exr")});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        Image slice = readImageFile(path("s.exr").toStdString());
        Image ref = btfSlice(*btf, directionFromDegrees(41, 17), directionFromDegrees(12, 200));
        QCOMPARE(slice.width(), 8);
        for (int c = 0; c < 3; ++c)
            QVERIFY(std::abs(slice.at(2, 3, c) - ref.at(2, 3, c)) <= 1e-3f * ref.at(2, 3, c) + 1e-6f);

        r = cli({"btf", "convert", path("o.mgbtf"), path("c.mgbtf")});
        QCOMPARE(r.code, 0);
        QVERIFY(readFile(path("o.mgbtf").toStdString()) == readFile(path("c.mgbtf").toStdString()));
    }

    void errorsAreUsageErrorsNamingTheFile() {
        Run r = cli({"btf", "info", path("missing.mgbtf")});
        QCOMPARE(r.code, 2);
        QVERIFY(r.err.contains("missing.mgbtf"));
        std::string bytes = readFile(path("o.mgbtf").toStdString());
        writeFileAtomic(path("cut.mgbtf").toStdString(), bytes.substr(0, bytes.size() / 2));
        r = cli({"btf", "sample", path("cut.mgbtf"), "--texel", "0,0", "--light", "0,0", "--view", "0,0"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("cut.mgbtf") && r.err.contains("truncated payload"), qPrintable(r.err));
        QCOMPARE(cli({"btf"}).code, 2);
        QCOMPARE(cli({"btf", "frobnicate"}).code, 2);
        QCOMPARE(cli({"btf", "sample", path("o.mgbtf"), "--texel", "0,0", "--light", "95,0", "--view", "0,0"}).code, 2);
        QCOMPARE(cli({"btf", "acquire", "--height", path("h.exr"), "--brdf", "phong", "-o", path("x.mgbtf")}).code, 2);
        QCOMPARE(cli({"btf", "acquire", "--height", path("nope.exr"), "-o", path("x.mgbtf")}).code, 2);
        QVERIFY(!QFile::exists(path("x.mgbtf")));
        r = cli({"btf", "--help"});
        QVERIFY(r.code == 0 && r.out.contains("btf acquire --height"));
    }
};

QTEST_MAIN(TestBtfCli)
#include "test_btf_cli.moc"

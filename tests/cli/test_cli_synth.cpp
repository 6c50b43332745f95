// `mesograph-cli synth` end to end: a small BTF acquired by `btf acquire` is synthesized onto its
// own heightfield and onto another one; the output is a native BTF that `btf info` / `btf sample`
// read and whose every value is the source's at the texel the coordinate map names; the Bonn
// image set; the node's coordinates for the same seed; errors name the bad file or option and
// leave no output behind.
#include <QDir>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>

#include "cli_test_util.h"
#include "graph/coord_map.h"
#include "graph/evaluator.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/btf/btf_data.h"
#include "nodes/btf/btf_loader.h"
#include "nodes/io/image_file.h"
#include "nodes/register_all.h"

using namespace mg;
using namespace mg::clitest;

namespace {

constexpr int kSize = 32;

// A tileable heightfield in [0, 1] with grooves (something for the features to see).
Image grooves(int w, int h, double phase) {
    Image img = Image::single(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double a = std::sin(2 * M_PI * (x / double(w) * 2 + phase));
            const double b = std::cos(2 * M_PI * (y / double(h) * 3 + 0.5 * phase));
            img.at(x, y) = float(0.5 + 0.3 * a * b + 0.2 * std::abs(a));
        }
    return img;
}

QStringList sampleArgs(const QString& file, int x, int y, const char* light, const char* view) {
    return {"btf",     "sample", file,     "--texel", QString("%1,%2").arg(x).arg(y),
            "--light", light,    "--view", view};
}

}  // namespace

class TestCliSynth : public QObject {
    Q_OBJECT
    QTemporaryDir dir_;
    QString path(const QString& name) const { return dir_.filePath(name); }

private slots:
    void initTestCase() {
        QVERIFY(dir_.isValid());
        // Keep the synthesis disk cache inside the test folder.
        qputenv("XDG_CACHE_HOME", path("cache").toUtf8());
        writeImageFile(grooves(kSize, kSize, 0.0), path("h.exr").toStdString(),
                       {ImageWriteOptions::Depth::Float});
        writeImageFile(grooves(40, 24, 0.37), path("target.exr").toStdString(),
                       {ImageWriteOptions::Depth::Float});
        const CliRun r = runCli({"btf", "acquire", "--height", path("h.exr"), "--depth", "3",
                                 "--sampling", "small", "-o", path("src.mgbtf")});
        QVERIFY2(r.exitCode == 0, describe(r));
    }

    void ownHeightfieldGivesSourceValuesAtTheCoordinates() {
        const CliRun r = runCli({"synth", path("src.mgbtf"), path("h.exr"), "-o", path("own.mgbtf"),
                                 "--source-height", path("h.exr"), "--coords",
                                 path("own_coords.exr"), "--feature-scale", "3", "--seed", "5",
                                 "--k", "4", "--passes", "2", "--window", "3"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY2(r.out.contains("own.mgbtf") && r.out.contains("own_coords.exr"), describe(r));
        QVERIFY2(r.err.contains("synth: 32x32 target from a 32x32 source"), describe(r));

        // `btf info` reads it: the target's size, the source's sampling.
        CliRun info = runCli({"btf", "info", path("own.mgbtf"), "--json"});
        QVERIFY2(info.exitCode == 0, describe(info));
        QString jsonError;
        const QJsonObject o = parseJson(info.out, &jsonError).object();
        QVERIFY2(jsonError.isEmpty(), qPrintable(jsonError));
        QCOMPARE(o["format"].toString(), QString("mgbtf"));
        QCOMPARE(o["width"].toInt(), kSize);
        QCOMPARE(o["light_count"].toInt(), 13);

        const Image coords = readImageFile(path("own_coords.exr").toStdString());
        QCOMPARE(coords.channelNames(), (std::vector<std::string>{"u", "v"}));
        QCOMPARE(coords.width(), kSize);
        for (size_t i = 0; i < coords.pixelCount(); ++i)
            for (int c = 0; c < 2; ++c) {
                const float t = coords.channel(c)[i];
                QVERIFY(t >= 0 && t < kSize && t == std::floor(t));
            }

        // `btf sample` at sampled directions: the output at (x, y) is the source at (u, v).
        const int texels[][2] = {{0, 0}, {5, 17}, {31, 9}, {12, 30}};
        const char* pairs[][2] = {{"30,60", "0,0"}, {"60,120", "30,300"}};
        for (const auto& t : texels)
            for (const auto& p : pairs) {
                const int u = int(coords.at(t[0], t[1], 0)), v = int(coords.at(t[0], t[1], 1));
                const CliRun a = runCli(sampleArgs(path("own.mgbtf"), t[0], t[1], p[0], p[1]));
                const CliRun b = runCli(sampleArgs(path("src.mgbtf"), u, v, p[0], p[1]));
                QVERIFY2(a.exitCode == 0 && b.exitCode == 0, describe(a) + describe(b));
                QCOMPARE(a.out, b.out);
            }

        // Every value, in-process.
        const BtfPtr out = loadBtf(path("own.mgbtf").toStdString());
        const BtfPtr src = loadBtf(path("src.mgbtf").toStdString());
        const int n = int(src->lights().directions.size());
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const int u = int(coords.at(x, y, 0)), v = int(coords.at(x, y, 1));
                for (int view = 0; view < n; view += 3)
                    for (int light = 0; light < n; ++light)
                        QCOMPARE(out->value(x, y, light, view), src->value(u, v, light, view));
            }

        // Synthesizing a heightfield from itself reproduces it closely: the height read
        // through the coordinates stays near the target (range of the field: ~0.9).
        const Image h = readImageFile(path("h.exr").toStdString());
        double meanAbs = 0;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x)
                meanAbs +=
                    std::abs(h.at(int(coords.at(x, y, 0)), int(coords.at(x, y, 1))) - h.at(x, y));
        meanAbs /= kSize * kSize;
        QVERIFY2(meanAbs < 0.05, qPrintable(QString::number(meanAbs)));
    }

    void reconstructedSourceOtherTargetAndBonnSet() {
        // No --source-height: reconstructed from the BTF. Target of another size.
        const CliRun r = runCli({"synth", path("src.mgbtf"), path("target.exr"), "-o",
                                 path("other.mgbtf"), "--bonn", path("bonn"), "--bonn-encoding",
                                 "exr", "--coords", path("other_coords.exr"), "--threads", "1"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY2(r.err.contains("reconstructing the source heightfield"), describe(r));
        const BtfPtr out = loadBtf(path("other.mgbtf").toStdString());
        QCOMPARE(out->width(), 40);
        QCOMPARE(out->height(), 24);
        const Image coords = readImageFile(path("other_coords.exr").toStdString());
        const BtfPtr src = loadBtf(path("src.mgbtf").toStdString());
        for (int y = 0; y < 24; y += 5)
            for (int x = 0; x < 40; x += 3)
                QCOMPARE(out->value(x, y, 4, 8),
                         src->value(int(coords.at(x, y, 0)), int(coords.at(x, y, 1)), 4, 8));

        // The Bonn set: one folder per view, one image per light, readable as a BTF again.
        QDir bonn(path("bonn"));
        QCOMPARE(int(bonn.entryList(QDir::Dirs | QDir::NoDotAndDotDot).size()), 13);
        const BtfPtr set = loadBtf(path("bonn").toStdString());
        QCOMPARE(set->width(), 40);
        QCOMPARE(int(set->lights().directions.size()), 13);
        // Directions by angle (the importer orders them its own way): linear half EXR.
        const glm::vec3 wi = directionFromDegrees(60, 240), wo = directionFromDegrees(30, 60);
        const glm::vec3 a = set->value(7, 11, nearestDirection(set->lights(), wi),
                                       nearestDirection(set->views(), wo));
        const glm::vec3 b = out->value(7, 11, nearestDirection(out->lights(), wi),
                                       nearestDirection(out->views(), wo));
        QVERIFY2(std::abs(a.x - b.x) < 1e-3f && std::abs(a.z - b.z) < 1e-3f,
                 qPrintable(QString("%1 %2 vs %3 %4").arg(a.x).arg(a.z).arg(b.x).arg(b.z)));
    }

    void sameSeedSameResult() {
        const QStringList common = {"--source-height", path("h.exr"), "--seed", "9"};
        CliRun a = runCli(QStringList{"synth", path("src.mgbtf"), path("target.exr"), "-o",
                                      path("s1.mgbtf"), "--coords", path("s1.exr")} +
                          common);
        CliRun b =
            runCli(QStringList{"synth", path("src.mgbtf"), path("target.exr"), "-o",
                               path("s2.mgbtf"), "--coords", path("s2.exr"), "--threads", "1"} +
                   common);
        QVERIFY2(a.exitCode == 0 && b.exitCode == 0, describe(a) + describe(b));
        QVERIFY(readImageFile(path("s1.exr").toStdString()) ==
                readImageFile(path("s2.exr").toStdString()));
        QVERIFY2(b.err.contains("source side disk cache"), describe(b));  // a built it

        // The same coordinates as a synthesis.constraint node with seed 9 (graph seed 0).
        Graph g(builtinRegistry());
        g.addNode("io.image_read", "src");
        g.setParam("src", "file", path("h.exr").toStdString());
        g.addNode("io.image_read", "tgt");
        g.setParam("tgt", "file", path("target.exr").toStdString());
        g.addNode("synthesis.constraint", "synth");
        g.setParam("synth", "seed", 9ll);
        g.connect({"src", "image"}, {"synth", "source_height"});
        g.connect({"tgt", "image"}, {"synth", "target_height"});
        ValueCache cache;
        auto coords = dataAs<CoordMap>(Evaluator(g, cache).evaluate(PortRef{"synth", "coords"}));
        QVERIFY(coords);
        const Image cli = readImageFile(path("s1.exr").toStdString());
        QCOMPARE(coords->width(), cli.width());
        QCOMPARE(coords->height(), cli.height());
        for (size_t i = 0; i < cli.pixelCount(); ++i) {
            QCOMPARE(cli.channel(0)[i], coords->uPlane()[i]);
            QCOMPARE(cli.channel(1)[i], coords->vPlane()[i]);
        }
    }

    void errorsNameTheCulprit_data() {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("mentions");
        const QString src = path("src.mgbtf"), tgt = path("target.exr"), o = path("bad.mgbtf");
        QTest::newRow("missing source")
            << QStringList{"synth", path("nope.mgbtf"), tgt, "-o", o} << "nope.mgbtf";
        QTest::newRow("missing target")
            << QStringList{"synth", src, path("nope.exr"), "-o", o} << "nope.exr";
        QTest::newRow("wrong source height size")
            << QStringList{"synth", src, tgt, "-o", o, "--source-height", tgt} << "--source-height";
        QTest::newRow("no output") << QStringList{"synth", src, tgt} << "-o";
        QTest::newRow("output extension")
            << QStringList{"synth", src, tgt, "-o", path("x.exr")} << "x.exr";
        QTest::newRow("window") << QStringList{"synth", src, tgt, "-o", o, "--window", "4"}
                                << "--window";
        QTest::newRow("k") << QStringList{"synth", src, tgt, "-o", o, "--k", "0"} << "--k";
        QTest::newRow("passes") << QStringList{"synth", src, tgt, "-o", o, "--passes", "x"}
                                << "--passes";
        QTest::newRow("unknown option")
            << QStringList{"synth", src, tgt, "-o", o, "--fast"} << "--fast";
        QTest::newRow("coords extension")
            << QStringList{"synth", src, tgt, "-o", o, "--coords", path("c.png")} << "--coords";
        QTest::newRow("one positional") << QStringList{"synth", src, "-o", o} << "TARGET_HEIGHT";
        QTest::newRow("source not a BTF")
            << QStringList{"synth", tgt, tgt, "-o", o} << "target.exr";
    }

    void errorsNameTheCulprit() {
        QFETCH(QStringList, args);
        QFETCH(QString, mentions);
        const CliRun r = runCli(args);
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains(mentions), describe(r));
        QVERIFY(!QFile::exists(path("bad.mgbtf")));
    }

    void nonEmptyBonnFolderIsRefused() {
        QDir().mkpath(path("full"));
        writeText(path("full/keep.txt"), "x");
        const CliRun r = runCli({"synth", path("src.mgbtf"), path("target.exr"), "-o",
                                 path("bad.mgbtf"), "--bonn", path("full")});
        QVERIFY2(r.exitCode == 2 && r.err.contains("--bonn"), describe(r));
        QVERIFY(!QFile::exists(path("bad.mgbtf")));
        QVERIFY(QFile::exists(path("full/keep.txt")));
    }
};

QTEST_GUILESS_MAIN(TestCliSynth)
#include "test_cli_synth.moc"

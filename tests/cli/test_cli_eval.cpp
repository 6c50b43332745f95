// mesograph-cli eval, run as a real process: files written with the right values, --set,
// --write, --size, --seed, --threads, the JSON report, progress, and the exit codes of failures.
#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonObject>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>

#include "cli_test_util.h"
#include "nodes/io/image_file.h"

using namespace mg;
using namespace mg::clitest;

namespace {

// io.image_read → height.invert (pivot exposed as "pivot") → io.image_write, at float depth so
// values read back exactly.
const char* const kInvertGraph = R"({
  "format": "mesograph-graph", "version": 1,
  "settings": {"size": 16, "seed": 0},
  "nodes": [
    {"id": "read", "type": "io.image_read", "params": {"file": "input.exr"}},
    {"id": "inv", "type": "height.invert", "params": {"pivot": 0.5}},
    {"id": "out", "type": "io.image_write",
     "params": {"filename": "{graph}_{node}.exr", "depth": "float"}}
  ],
  "connections": [
    {"from": "read.image", "to": "inv.in"},
    {"from": "inv.out", "to": "out.image"}
  ],
  "exposed": [{"node": "inv", "param": "pivot", "name": "pivot"}]
})";

// Two identical constants (the second is a cache hit: same recipe hash) written by two output
// nodes; the constants follow the working size.
const char* const kTwinGraph = R"({
  "format": "mesograph-graph", "version": 1,
  "settings": {"size": 8, "seed": 0},
  "nodes": [
    {"id": "c1", "type": "height.constant", "params": {"value": 0.25}},
    {"id": "c2", "type": "height.constant", "params": {"value": 0.25}},
    {"id": "out1", "type": "io.image_write", "params": {"filename": "one.exr", "depth": "float"}},
    {"id": "out2", "type": "io.image_write", "params": {"filename": "two.exr", "depth": "float"}}
  ],
  "connections": [
    {"from": "c1.out", "to": "out1.image"},
    {"from": "c2.out", "to": "out2.image"}
  ]
})";

// Seeded noise through a multi-threaded blur: the output must not depend on the thread count.
const char* const kNoiseGraph = R"({
  "format": "mesograph-graph", "version": 1,
  "settings": {"size": 96, "seed": 7},
  "nodes": [
    {"id": "noise", "type": "density.perlin", "params": {"scale": 4, "octaves": 4}},
    {"id": "blur", "type": "height.blur", "params": {"radius": 2.5}},
    {"id": "out", "type": "io.image_write", "params": {"filename": "noise.exr", "depth": "float"}}
  ],
  "connections": [
    {"from": "noise.density", "to": "blur.in"},
    {"from": "blur.out", "to": "out.image"}
  ]
})";

// A 4×3 single-channel ramp with distinct values in [0,1].
Image rampImage() {
    Image img = Image::single(4, 3, "height");
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 4; ++x) img.at(x, y) = float(y * 4 + x) / 16.0f + 0.03125f;
    return img;
}

QJsonObject readJsonFile(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) return {};
    return QJsonDocument::fromJson(f.readAll()).object();
}

QJsonObject nodeEntry(const QJsonObject& report, const QString& id) {
    for (const auto& v : report["nodes"].toArray())
        if (v.toObject()["id"].toString() == id) return v.toObject();
    return {};
}

}  // namespace

class TestCliEval : public QObject {
    Q_OBJECT

    QTemporaryDir tmp_;
    QString dir(const QString& name) const { return tmp_.filePath(name); }

    // Writes the invert graph and its input into a fresh folder; returns the graph path.
    QString setUpInvert(const QString& folder) {
        QDir().mkpath(dir(folder));
        writeImageFile(rampImage(), dir(folder + "/input.exr").toStdString(),
                       {ImageWriteOptions::Depth::Float});
        const QString graph = dir(folder + "/inv.mgraph");
        writeText(graph, kInvertGraph);
        return graph;
    }

    // Checks that `file` holds 2·pivot − ramp.
    void checkInverted(const QString& file, float pivot) {
        const Image in = rampImage();
        const Image out = readImageFile(file.toStdString());
        QCOMPARE(out.width(), in.width());
        QCOMPARE(out.height(), in.height());
        QCOMPARE(out.channelCount(), 1);
        for (int y = 0; y < in.height(); ++y)
            for (int x = 0; x < in.width(); ++x) {
                const float expected = 2.0f * pivot - in.at(x, y);
                QVERIFY2(std::abs(out.at(x, y) - expected) < 1e-6f,
                         qPrintable(QString("texel (%1,%2): %3, expected %4")
                                        .arg(x).arg(y).arg(out.at(x, y)).arg(expected)));
            }
    }

private slots:
    void initTestCase() { QVERIFY(tmp_.isValid()); }

    void writesOutputNodesAndListsThem() {
        const QString graph = setUpInvert("basic");
        const QString out = dir("basic/out");
        const CliRun r = runCli({"eval", graph, "-o", out});
        QVERIFY2(r.exitCode == 0, describe(r));
        const QString file = out + "/inv_out.exr";
        QCOMPARE(r.out.trimmed(), file);  // stdout: exactly the written files
        checkInverted(file, 0.5f);
        // Progress on stderr names the nodes as they start and finish.
        QVERIFY2(r.err.contains("start  inv (height.invert)"), describe(r));
        QVERIFY2(r.err.contains("done   inv"), describe(r));
    }

    void quietPrintsNothingOnStderr() {
        const QString graph = setUpInvert("quiet");
        const CliRun r = runCli({"eval", graph, "-o", dir("quiet/out"), "--quiet"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY2(r.err.isEmpty(), describe(r));
        QCOMPARE(r.out.trimmed(), dir("quiet/out") + "/inv_out.exr");
    }

    void setChangesTheOutput() {
        const QString graph = setUpInvert("set");
        // By public (exposed) name.
        CliRun r = runCli({"eval", graph, "-o", dir("set/a"), "--set", "pivot=0.25", "-q"});
        QVERIFY2(r.exitCode == 0, describe(r));
        checkInverted(dir("set/a/inv_out.exr"), 0.25f);
        // By node.param, with the --opt=value spelling.
        r = runCli({"eval", graph, "-o", dir("set/b"), "--set=inv.pivot=1", "-q"});
        QVERIFY2(r.exitCode == 0, describe(r));
        checkInverted(dir("set/b/inv_out.exr"), 1.0f);
        // The graph file itself is not changed by --set.
        QVERIFY(QString::fromStdString(readFile(graph.toStdString())).contains("\"pivot\": 0.5"));
    }

    void setUnknownNameIsUsageError() {
        const QString graph = setUpInvert("unknown");
        const CliRun r =
            runCli({"eval", graph, "-o", dir("unknown/out"), "--set", "roughness=2"});
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains("mesograph-cli: error:"), describe(r));
        QVERIFY2(r.err.contains("'roughness'"), describe(r));
        QVERIFY2(r.err.contains("exposed: pivot"), describe(r));
        QVERIFY2(!QFile::exists(dir("unknown/out/inv_out.exr")), "nothing may be written");
    }

    void setBadValueIsUsageError() {
        const QString graph = setUpInvert("badvalue");
        CliRun r = runCli({"eval", graph, "-o", dir("badvalue/out"), "--set", "pivot=abc"});
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains("pivot") && r.err.contains("'abc'"), describe(r));
        // Not one of the enum's choices.
        r = runCli({"eval", graph, "-o", dir("badvalue/out"), "--set", "out.depth=12"});
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains("--set out.depth"), describe(r));
        // A parameter the node does not have.
        r = runCli({"eval", graph, "-o", dir("badvalue/out"), "--set", "inv.nonsense=1"});
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains("'inv.nonsense'"), describe(r));
        QVERIFY(!QFile::exists(dir("badvalue/out/inv_out.exr")));
    }

    void writeSavesAPortDirectly() {
        const QString graph = setUpInvert("write");
        const QString target = dir("write/direct.exr");
        // No -o: only the --write target is evaluated and written.
        const CliRun r = runCli({"eval", graph, "--write", "inv.out=" + target, "-q"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QCOMPARE(r.out.trimmed(), target);
        checkInverted(target, 0.5f);  // EXR half by default: ramp values are exact in half
        QVERIFY(!QFile::exists(dir("write/inv_out.exr")));
    }

    void writeOfUnknownPortIsUsageError() {
        const QString graph = setUpInvert("writebad");
        const CliRun r = runCli({"eval", graph, "--write", "inv.nope=" + dir("x.exr")});
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains("no output 'nope'") && r.err.contains("outputs: out"),
                 describe(r));
        // An image port cannot go to a file of another format; refused before computing.
        const CliRun tiff = runCli({"eval", graph, "--write", "inv.out=" + dir("x.tiff")});
        QVERIFY2(tiff.exitCode == 2, describe(tiff));
        QVERIFY2(tiff.err.contains("--write inv.out: ") && tiff.err.contains("x.tiff"),
                 describe(tiff));
        QVERIFY2(!tiff.err.contains("start  read"), "nothing may be computed");
    }

    void sizeOverridesTheWorkingSize() {
        QDir().mkpath(dir("size"));
        const QString graph = dir("size/twin.mgraph");
        writeText(graph, kTwinGraph);
        const CliRun r = runCli({"eval", graph, "-o", dir("size/out"), "--size", "5", "-q"});
        QVERIFY2(r.exitCode == 0, describe(r));
        const Image img = readImageFile(dir("size/out/two.exr").toStdString());
        QCOMPARE(img.width(), 5);
        QCOMPARE(img.height(), 5);
        for (float v : img.pixels()) QCOMPARE(v, 0.25f);
    }

    void reportHasContractFields() {
        QDir().mkpath(dir("report"));
        const QString graph = dir("report/twin.mgraph");
        writeText(graph, kTwinGraph);
        const QString report = dir("report/report.json");
        const CliRun r =
            runCli({"eval", graph, "-o", dir("report/out"), "--report", report, "--threads", "2"});
        QVERIFY2(r.exitCode == 0, describe(r));
        const QJsonObject j = readJsonFile(report);
        QVERIFY2(!j.isEmpty(), "the report must be a JSON object");
        QCOMPARE(j["graph"].toString(), graph);
        QCOMPARE(j["ok"].toBool(), true);
        QCOMPARE(j["threads"].toInt(), 2);
        QVERIFY(j["total_ms"].isDouble() && j["total_ms"].toDouble() >= 0.0);
        QCOMPARE(j["settings"].toObject()["size"].toInt(), 8);

        const QJsonArray outputs = j["outputs"].toArray();
        QCOMPARE(outputs.size(), 2);
        QCOMPARE(outputs[0].toObject()["node"].toString(), QString("out1"));
        QCOMPARE(outputs[0].toObject()["port"].toString(), QString("image"));
        QCOMPARE(outputs[0].toObject()["file"].toString(), dir("report/out") + "/one.exr");
        QCOMPARE(outputs[1].toObject()["file"].toString(), dir("report/out") + "/two.exr");
        QVERIFY(QFile::exists(dir("report/out/one.exr")));

        // Every node once, with its type, time and cache flag; c2 has c1's recipe → cache hit.
        QCOMPARE(j["nodes"].toArray().size(), 4);
        for (const auto& v : j["nodes"].toArray()) {
            const QJsonObject n = v.toObject();
            QVERIFY(n["id"].isString() && n["type"].isString());
            QVERIFY(n["ms"].isDouble() && n["ms"].toDouble() >= 0.0);
            QVERIFY(n["cached"].isBool());
            QVERIFY(!n.contains("error"));
        }
        const QJsonObject c1 = nodeEntry(j, "c1"), c2 = nodeEntry(j, "c2");
        QCOMPARE(c1["type"].toString(), QString("height.constant"));
        QCOMPARE(c1["cached"].toBool(), false);
        QCOMPARE(c2["cached"].toBool(), true);
        QCOMPARE(c2["ms"].toDouble(), 0.0);
        QCOMPARE(nodeEntry(j, "out2")["cached"].toBool(), false);
        const QJsonObject cache = j["cache"].toObject();
        QCOMPARE(cache["hits"].toInt(), 1);
        QCOMPARE(cache["misses"].toInt(), 3);
        // The cached node is reported as such on stderr.
        QVERIFY2(r.err.contains("cached c2"), describe(r));
    }

    void failingNodeExitsOneAndReportsTheError() {
        const QString graph = setUpInvert("fail");
        QFile::remove(dir("fail/input.exr"));
        const QString report = dir("fail/report.json");
        const CliRun r = runCli({"eval", graph, "-o", dir("fail/out"), "--report", report});
        QVERIFY2(r.exitCode == 1, describe(r));
        QVERIFY2(r.err.contains("mesograph-cli: error:"), describe(r));
        QVERIFY2(r.err.contains("node 'read' (io.image_read)"), describe(r));
        QVERIFY2(r.err.contains("input.exr"), describe(r));
        // The root cause is printed once; the nodes it starved are named after it.
        QVERIFY2(r.err.contains("not computed because of the failure above: inv, out"),
                 describe(r));
        QVERIFY2(r.out.isEmpty(), describe(r));
        QVERIFY2(!QFile::exists(dir("fail/out/inv_out.exr")), "a failed run writes no output");

        const QJsonObject j = readJsonFile(report);
        QCOMPARE(j["ok"].toBool(), false);
        QCOMPARE(j["outputs"].toArray().size(), 0);
        QVERIFY(j["errors"].toArray().size() == 1);
        QVERIFY(j["errors"].toArray()[0].toString().startsWith("node 'read' (io.image_read): "));
        const QJsonObject read = nodeEntry(j, "read");
        QVERIFY2(read["error"].toString().contains("input.exr"), "the node lists its error");
        QVERIFY(nodeEntry(j, "inv")["error"].toString().contains("input 'in' failed"));
    }

    void threadCountDoesNotChangeResults() {
        QDir().mkpath(dir("threads"));
        const QString graph = dir("threads/noise.mgraph");
        writeText(graph, kNoiseGraph);
        const CliRun one = runCli({"eval", graph, "-o", dir("threads/t1"), "--threads", "1", "-q"});
        QVERIFY2(one.exitCode == 0, describe(one));
        const CliRun two = runCli({"eval", graph, "-o", dir("threads/t2"), "--threads", "2", "-q"});
        QVERIFY2(two.exitCode == 0, describe(two));
        const Image a = readImageFile(dir("threads/t1/noise.exr").toStdString());
        const Image b = readImageFile(dir("threads/t2/noise.exr").toStdString());
        QCOMPARE(a.width(), 96);
        QVERIFY2(a == b, "outputs with 1 and 2 threads must be bit-identical");
        // And the noise is not trivially constant (the comparison above could not fail then).
        float lo = a.pixels()[0], hi = lo;
        for (float v : a.pixels()) lo = std::min(lo, v), hi = std::max(hi, v);
        QVERIFY(hi - lo > 0.05f);
    }

    void seedChangesSeededNodes() {
        QDir().mkpath(dir("seed"));
        const QString graph = dir("seed/noise.mgraph");
        writeText(graph, kNoiseGraph);
        CliRun r = runCli({"eval", graph, "-o", dir("seed/a"), "--seed", "7", "-q"});
        QVERIFY2(r.exitCode == 0, describe(r));
        r = runCli({"eval", graph, "-o", dir("seed/b"), "--seed", "8", "-q"});
        QVERIFY2(r.exitCode == 0, describe(r));
        r = runCli({"eval", graph, "-o", dir("seed/c"), "-q"});  // the graph's seed is 7
        QVERIFY2(r.exitCode == 0, describe(r));
        const Image a = readImageFile(dir("seed/a/noise.exr").toStdString());
        const Image b = readImageFile(dir("seed/b/noise.exr").toStdString());
        const Image c = readImageFile(dir("seed/c/noise.exr").toStdString());
        QVERIFY2(!(a == b), "another seed must give other noise");
        QVERIFY2(a == c, "--seed 7 equals the graph's own seed 7");
    }

    void malformedGraphIsBadInput() {
        QDir().mkpath(dir("bad"));
        const QString graph = dir("bad/broken.mgraph");
        writeText(graph, "{\n  \"format\": \"mesograph-graph\",\n  \"version\": 1,\n"
                         "  \"nodes\": [ oops ]\n}\n");
        const CliRun r = runCli({"eval", graph, "-o", dir("bad/out")});
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains(graph + ":4:"), describe(r));  // file:line:col
        QVERIFY2(QRegularExpression(":4:\\d+: malformed JSON").match(r.err).hasMatch(),
                 describe(r));
    }

    void unknownNodeTypeIsBadInput() {
        QDir().mkpath(dir("badtype"));
        const QString graph = dir("badtype/g.mgraph");
        writeText(graph, R"({"format": "mesograph-graph", "version": 1,
                             "nodes": [{"id": "x", "type": "height.nonexistent"}]})");
        const CliRun r = runCli({"eval", graph, "-o", dir("badtype/out")});
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains("nodes[0].type") && r.err.contains("height.nonexistent"),
                 describe(r));
    }

    void missingGraphFileIsBadInput() {
        const CliRun r = runCli({"eval", dir("nowhere.mgraph"), "-o", dir("nowhere")});
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains("nowhere.mgraph"), describe(r));
    }

    void badFilenamePatternIsBadInput() {
        const QString graph = setUpInvert("pattern");
        const CliRun r = runCli(
            {"eval", graph, "-o", dir("pattern/out"), "--set", "out.filename=../escape.exr"});
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains("node 'out'") && r.err.contains(".."), describe(r));
    }
};

QTEST_GUILESS_MAIN(TestCliEval)
#include "test_cli_eval.moc"

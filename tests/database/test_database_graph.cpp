// database.blend inside a graph: the shipped preset presets/leather-database.mgraph evaluates
// (lazily building a demo database where its file is missing, or naming the command that
// creates it), `mesograph-cli db strip` tiles renders along a trait axis, and through the Evaluator a trait-slider change recomputes only the blend and
// what consumes it — no upstream node, no per-material synthesis, no source precomputation.
#include <QtTest>

#include <cmath>
#include <filesystem>
#include <map>

#include "graph/evaluator.h"
#include "graph/graph.h"
#include "graph/graph_file.h"
#include "nodes/database/btf_database.h"
#include "nodes/database/database_blend.h"
#include "nodes/database/database_builder.h"
#include "nodes/database/leather_demo.h"
#include "nodes/io/image_file.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

const char* const kPreset = MG_SOURCE_DIR "/presets/leather-database.mgraph";

// The preset at a small working size, reading `dbFile`.
Graph presetGraph(const std::string& dbFile, bool buildDemo) {
    Graph g = loadGraph(kPreset, builtinRegistry());
    g.settings().workingSize = 32;
    g.setParam("sites", "count", 10LL);
    g.setParam("db", "file", dbFile);
    g.setParam("db", "build_demo", buildDemo);
    g.setParam("db", "demo_size", 16LL);
    g.setParam("db", "demo_sampling", std::string("small"));
    return g;
}

// Evaluates `node`; returns the nodes that computed (not served from the cache).
std::vector<std::string> evaluateCounting(const Graph& g, ValueCache& cache,
                                          const std::string& node, NodeResult* result) {
    std::vector<std::string> computed;
    EvalCallbacks cb;
    cb.nodeFinished = [&](const NodeRun& run) {
        if (!run.cached) computed.push_back(run.node);
    };
    Evaluator ev(g, cache, {}, cb);
    *result = ev.evaluate(node);
    std::sort(computed.begin(), computed.end());
    return computed;
}

const Image& imageOf(const NodeResult& r, const char* port) {
    return static_cast<const Image&>(*r.outputs->ports.at(port));
}

}  // namespace

class TestDatabaseGraph : public QObject {
    Q_OBJECT

    QTemporaryDir dir_;
    std::string dbFile_;

private slots:
    void initTestCase() {
        QVERIFY(dir_.isValid());
        // A small real demo database (16², 13 × 13 directions) written where the preset reads.
        dbFile_ = dir_.filePath("demo16.mgdb").toStdString();
        bool built = false;
        openOrBuildLeatherDemo(dbFile_, 16, "small", nullptr, {}, &built);
        QVERIFY(built);
        QVERIFY(std::filesystem::exists(dbFile_));
    }

    void presetExposesTheTraitSliders() {
        const Graph g = loadGraph(kPreset, builtinRegistry());
        std::map<std::string, std::string> exposed;
        for (const auto& e : g.exposed()) exposed[e.name] = e.node + "." + e.param;
        for (const char* t : {"roughness", "glossiness", "grain_depth", "colour"})
            QCOMPARE(exposed[t], std::string("blend.") + t);
        QCOMPARE(g.node("blend").type, std::string("database.blend"));
        QCOMPARE(g.sourceOf({"blend", "target"})->node, std::string("crack"));
        QCOMPARE(g.sourceOf({"blend", "database"})->node, std::string("db"));
        QVERIFY(std::get<bool>(g.param("db", "build_demo")));
    }

    void presetRendersTheBlend() {
        ValueCache cache;
        NodeResult r;
        evaluateCounting(presetGraph(dbFile_, false), cache, "render", &r);
        QVERIFY2(r.ok(), r.error.c_str());
        const Image& img = imageOf(r, "image");
        QCOMPARE(img.width(), 32);
        QCOMPARE(img.height(), 32);
        double sum = 0;
        float lo = 1e9f, hi = -1e9f;
        for (int c = 0; c < 3; ++c)
            for (size_t i = 0; i < img.pixelCount(); ++i) {
                const float v = img.channel(c)[i];
                QVERIFY(std::isfinite(v));
                sum += v;
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
        QVERIFY(sum > 0);
        QVERIFY(hi - lo > 0.01f);  // the crack pattern shows, not a flat colour
    }

    void missingDatabaseNamesTheCommand() {
        const std::string missing = dir_.filePath("nope/none.mgdb").toStdString();
        ValueCache cache;
        NodeResult r;
        evaluateCounting(presetGraph(missing, false), cache, "render", &r);
        QVERIFY(!r.ok());
        QVERIFY2(r.error.find("mesograph-cli db demo -o " + missing) != std::string::npos,
                 r.error.c_str());
        QVERIFY(!std::filesystem::exists(missing));
    }

    void missingDatabaseIsBuiltWhenAsked() {
        const std::string lazy = dir_.filePath("lazy/demo.mgdb").toStdString();
        ValueCache cache;
        NodeResult r;
        evaluateCounting(presetGraph(lazy, true), cache, "render", &r);
        QVERIFY2(r.ok(), r.error.c_str());
        QVERIFY(std::filesystem::exists(lazy));
        auto db = BtfDatabase::open(lazy);
        QCOMPARE(db->materialCount(), int(leatherRecipes().size()));
        QCOMPARE(db->material(0).width, 16);
        QCOMPARE(db->buildInfo().inputsHash,
                 leatherDemoInputsHash(16, "small", leatherDemoBuildOptions()));
        // An existing file is only opened, never rebuilt or overwritten.
        const auto stamp = std::filesystem::last_write_time(lazy);
        bool built = true;
        openOrBuildLeatherDemo(lazy, 24, "small", nullptr, {}, &built);
        QVERIFY(!built);
        QCOMPARE(std::filesystem::last_write_time(lazy), stamp);
    }

    // The trait strip of docs/database.md: 5 cells + 4 white 2-pixel separators, the weights
    // table on stdout, and a strip that gets lighter along the colour (lightness) axis.
    void stripTilesRendersAlongATrait() {
        const QString out = dir_.filePath("strip.png");
        QProcess p;
        p.start(MG_BIN_DIR "/mesograph-cli",
                {"db", "strip", QString::fromStdString(dbFile_), "--trait", "colour", "--size",
                 "32", "--kernel-width", "0.2", "-o", out});
        QVERIFY(p.waitForFinished(120000));
        const QString stdoutText = QString::fromUtf8(p.readAllStandardOutput());
        QVERIFY2(p.exitCode() == 0, qPrintable(QString::fromUtf8(p.readAllStandardError())));
        const Image strip = readImageFile(out.toStdString());
        QCOMPARE(strip.width(), 5 * 32 + 4 * 2);
        QCOMPARE(strip.height(), 32);
        auto cellMean = [&](int cell) {
            double sum = 0;
            for (int c = 0; c < 3; ++c)
                for (int y = 0; y < 32; ++y)
                    for (int x = 0; x < 32; ++x) sum += strip.at(cell * 34 + x, y, c);
            return sum / (3 * 32 * 32);
        };
        for (int y = 0; y < 32; ++y)
            for (int c = 0; c < 3; ++c) QCOMPARE(strip.at(32, y, c), 1.0f);  // separator
        QVERIFY2(cellMean(4) > cellMean(0) + 0.05,
                 qPrintable(QString("%1 vs %2").arg(cellMean(4)).arg(cellMean(0))));
        // Weights: a header, a rule and 5 rows, each summing to 1.
        const QStringList lines = stdoutText.trimmed().split('\n');
        QCOMPARE(lines.size(), 7);
        for (int i = 2; i < 7; ++i) {
            const QStringList cells = lines[i].split('|', Qt::SkipEmptyParts);
            QCOMPARE(cells.size(), 1 + int(leatherRecipes().size()));
            QCOMPARE(cells[0].trimmed().toDouble(), 0.25 * (i - 2));
            double sum = 0;
            for (int c = 1; c < cells.size(); ++c) sum += cells[c].trimmed().toDouble();
            QVERIFY(std::abs(sum - 1.0) < 0.004);  // printed with 3 decimals
        }
    }

    // The evaluator-level compute counters: node computes from EvalCallbacks::nodeFinished,
    // syntheses and precomputations from the per-material synthesis cache's counters.
    void traitSliderRecomputesOnlyTheBlend() {
        clearDatabaseSynthesisCache();
        Graph g = presetGraph(dbFile_, false);
        g.setParam("blend", "kernel_width", 0.5);
        ValueCache cache;
        NodeResult first;
        const uint64_t s0 = databaseSynthesisComputeCount(), p0 = databasePrecomputeCount();
        const auto all = evaluateCounting(g, cache, "render", &first);
        QVERIFY2(first.ok(), first.error.c_str());
        QCOMPARE(all, (std::vector<std::string>{"blend", "crack", "db", "density", "render",
                                                "sites"}));
        const Image firstRender = imageOf(first, "image");
        const uint64_t s1 = databaseSynthesisComputeCount(), p1 = databasePrecomputeCount();
        Evaluator probe(g, cache);
        const DataPtr weights = probe.evaluate(PortRef{"blend", "weights"});
        const auto& w1 = static_cast<const Image&>(*weights);
        int active = 0;
        for (int i = 0; i < w1.width(); ++i) active += w1.at(i, 0) > 0 ? 1 : 0;
        QVERIFY(active >= 2);  // a real blend, so the slider moves the weights
        QCOMPARE(s1 - s0, uint64_t(active));
        QCOMPARE(p1 - p0, uint64_t(active));

        // Move one slider: only the blend and the render downstream of it compute.
        g.setParam("blend", "roughness", 0.55);
        NodeResult second;
        const auto moved = evaluateCounting(g, cache, "render", &second);
        QVERIFY2(second.ok(), second.error.c_str());
        QCOMPARE(moved, (std::vector<std::string>{"blend", "render"}));
        QCOMPARE(databaseSynthesisComputeCount(), s1);
        QCOMPARE(databasePrecomputeCount(), p1);
        const Image& a = firstRender;
        const Image& b = imageOf(second, "image");
        double diff = 0;
        for (int c = 0; c < 3; ++c)
            for (size_t i = 0; i < a.pixelCount(); ++i)
                diff += std::abs(a.channel(c)[i] - b.channel(c)[i]);
        QVERIFY(diff > 0);  // the render did change

        // Nothing changed: nothing computes.
        NodeResult third;
        QCOMPARE(evaluateCounting(g, cache, "render", &third), std::vector<std::string>{});

        // A target change does synthesize again (one per active material).
        g.setParam("crack", "depth", 3.0);
        NodeResult fourth;
        const auto retarget = evaluateCounting(g, cache, "render", &fourth);
        QVERIFY2(fourth.ok(), fourth.error.c_str());
        QCOMPARE(retarget, (std::vector<std::string>{"blend", "crack", "render"}));
        QVERIFY(databaseSynthesisComputeCount() > s1);
        QCOMPARE(databasePrecomputeCount(), p1);  // the source side stays cached
    }
};

QTEST_GUILESS_MAIN(TestDatabaseGraph)
#include "test_database_graph.moc"

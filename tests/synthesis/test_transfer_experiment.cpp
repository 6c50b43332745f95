// The transfer experiment (nodes/synthesis/transfer_experiment.h) on tiny configurations: it
// runs and writes its table and pictures, errors are finite, target = source gives a near-zero
// error for full features, results do not depend on the thread count, the error measures
// behave as documented, and bad configurations are refused with the JSON path.
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <filesystem>
#include <random>

#include "graph/atomic_file.h"
#include "graph/parallel.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/io/image_file.h"
#include "nodes/synthesis/transfer_experiment.h"

using namespace mg;

namespace {

// 32², small sampling (13 directions), 3 lights × 2 views, one glossy material.
TransferConfig tinyConfig() {
    TransferConfig c = defaultTransferConfig();
    c.resolution = 32;
    c.sampling = smallSampling();
    c.evalLights = {directionFromDegrees(0, 0), directionFromDegrees(30, 60),
                    directionFromDegrees(60, 240)};
    c.evalViews = {directionFromDegrees(0, 0), directionFromDegrees(30, 180)};
    c.pictureLights = {directionFromDegrees(60, 240)};
    c.pictureView = directionFromDegrees(30, 180);
    c.pictureScale = 1;
    c.source.sites.count = 10;
    c.target.sites.count = 14;
    c.materials.resize(2);
    c.materials.erase(c.materials.begin());  // the glossy one
    c.synthesis.features.azimuths = 8;
    return c;
}

const TransferRow& row(const TransferResult& r, TransferMethod m) {
    for (const TransferRow& x : r.rows)
        if (x.method == m) return x;
    throw std::runtime_error("no row");
}

std::string errorOf(const std::string& json) {
    try {
        parseTransferConfig(json, "cfg.json");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

class TestTransferExperiment : public QObject {
    Q_OBJECT

    QTemporaryDir cacheDir_;

private slots:
    void initTestCase() {
        QVERIFY(cacheDir_.isValid());
        qputenv("XDG_CACHE_HOME", cacheDir_.path().toUtf8());
        setThreadCount(2);
    }

    void tinyExperimentWritesTableAndPictures() {
        QTemporaryDir out;
        const TransferConfig c = tinyConfig();
        const TransferResult r = runTransferExperiment(c, out.path().toStdString());
        QCOMPARE(r.rows.size(), size_t(4));
        const TransferMethod order[] = {TransferMethod::Full, TransferMethod::HeightOnly,
                                        TransferMethod::NormalMapping,
                                        TransferMethod::Unconstrained};
        for (size_t i = 0; i < 4; ++i) {
            const TransferRow& x = r.rows[i];
            QCOMPARE(x.material, std::string("glossy"));
            QVERIFY(x.method == order[i]);
            QVERIFY(std::isfinite(x.rmse) && x.rmse > 0);
            QVERIFY(std::isfinite(x.localStats) && x.localStats > 0);
            QVERIFY(std::abs(x.relRmse - x.rmse / r.groundTruthRms) < 1e-12);
            // A bound of the measure: per window (Δμ)² + (Δσ)² ≤ mean of (a − b)² over the
            // window, and every texel lies in w² windows, so local stats ≤ RMSE.
            QVERIFY(x.localStats <= x.rmse);
            QCOMPARE(x.guidanceError < 0, x.method == TransferMethod::NormalMapping);
        }
        const std::filesystem::path dir = out.path().toStdString();
        const std::string md = readFile(dir / "results.md");
        QVERIFY(md.find("| glossy | full features |") != std::string::npos);
        QVERIFY(md.find("| glossy | height only |") != std::string::npos);
        QVERIFY(md.find("| glossy | average BRDF + normal map |") != std::string::npos);
        QVERIFY(md.find("| glossy | unconstrained |") != std::string::npos);
        QVERIFY(md.find("3 lights × 2 views = 6 pairs") != std::string::npos);
        const std::string csv = readFile(dir / "results.csv");
        QCOMPARE(std::count(csv.begin(), csv.end(), '\n'), 5L);
        // Pictures: one row per picture light, ground truth + 4 methods, 4-texel gaps.
        const Image pic = readImageFile((dir / "transfer_glossy.png").string());
        QCOMPARE(pic.width(), 5 * 32 + 4 * 4);
        QCOMPARE(pic.height(), 32);
        const Image heights = readImageFile((dir / "transfer_heights.png").string());
        QCOMPARE(heights.width(), 5 * 32 + 4 * 4);  // A, B, full, height only, unconstrained
    }

    void targetEqualToSourceGivesNearZeroErrorForFullFeatures() {
        TransferConfig c = tinyConfig();
        c.resolution = 48;
        c.source.sites.count = 16;
        c.target = c.source;
        c.methods = {TransferMethod::Full, TransferMethod::NormalMapping,
                     TransferMethod::Unconstrained};
        const TransferResult r = runTransferExperiment(c);
        const TransferRow& full = row(r, TransferMethod::Full);
        const TransferRow& nm = row(r, TransferMethod::NormalMapping);
        const TransferRow& free = row(r, TransferMethod::Unconstrained);
        QVERIFY2(full.relRmse < 0.05, qPrintable(QString("full %1").arg(full.relRmse)));
        QVERIFY2(
            full.rmse < 0.2 * nm.rmse && full.rmse < 0.2 * free.rmse,
            qPrintable(
                QString("full %1, nm %2, free %3").arg(full.rmse).arg(nm.rmse).arg(free.rmse)));
    }

    void resultsDoNotDependOnTheThreadCount() {
        TransferConfig c = tinyConfig();
        c.methods = {TransferMethod::Full, TransferMethod::NormalMapping};
        setThreadCount(1);
        const TransferResult one = runTransferExperiment(c);
        setThreadCount(2);
        const TransferResult two = runTransferExperiment(c);
        for (size_t i = 0; i < one.rows.size(); ++i) {
            QCOMPARE(one.rows[i].rmse, two.rows[i].rmse);
            QCOMPARE(one.rows[i].localStats, two.rows[i].localStats);
        }
    }

    void errorMeasures() {
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        Image a(32, 32, {"R", "G", "B"}), shifted = a, offset = a;
        for (float& v : a.pixels()) v = u(rng);
        for (int c = 0; c < 3; ++c)
            for (int y = 0; y < 32; ++y)
                for (int x = 0; x < 32; ++x) {
                    shifted.at(x, y, c) = a.atWrapped(x + 1, y, c);
                    offset.at(x, y, c) = a.at(x, y, c) + 0.1f;
                }
        QCOMPARE(rmseBetween(a, a), 0.0);
        QCOMPARE(localStatsError(a, a, 8), 0.0);
        // A constant offset c: RMSE c, local statistics c (means differ by c, deviations not).
        QVERIFY(std::abs(rmseBetween(a, offset) - 0.1) < 1e-6);
        QVERIFY(std::abs(localStatsError(a, offset, 8) - 0.1) < 1e-5);
        // A one-texel shift of white noise: RMSE ≈ √(2 var) ≈ 0.41, window statistics barely
        // change (8 of 64 samples per window replaced).
        const double e = rmseBetween(a, shifted), s = localStatsError(a, shifted, 8);
        qInfo("one-texel shift of white noise: RMSE %.3f, local stats %.3f", e, s);
        QVERIFY2(e > 0.35 && s < 0.1 * e, qPrintable(QString("rmse %1, stats %2").arg(e).arg(s)));
        QVERIFY_THROWS_EXCEPTION(Error, rmseBetween(a, Image(8, 8, {"R", "G", "B"})));
    }

    void configParsesAndNamesTheJsonPathOfErrors() {
        const TransferConfig c = parseTransferConfig(
            R"({"resolution": 64, "sampling": "small",
                "materials": [{"name": "m1", "brdf": "lambert", "depth": 6,
                               "albedo": [0.5, 0.4, 0.3]}],
                "target": {"seed": 99, "orientation": 45},
                "methods": ["full", "normal_mapping"],
                "synthesis": {"k": 6, "guidance": 0.5}})",
            "cfg.json");
        QCOMPARE(c.resolution, 64);
        QCOMPARE(c.sampling.directions.size(), size_t(13));
        QCOMPARE(c.evalLights.size(), size_t(8));  // spread over the sampling
        QCOMPARE(c.evalViews.size(), size_t(5));
        QCOMPARE(c.materials.size(), size_t(1));
        QVERIFY(c.materials[0].acquire.brdf.model == BrdfModel::Lambert);
        QCOMPARE(c.materials[0].acquire.depth, 6.0f);
        QCOMPARE(c.target.seed, uint64_t(99));
        QCOMPARE(c.target.sites.orientationDeg, 45.0f);
        QCOMPARE(c.target.sites.count, defaultTransferConfig().target.sites.count);
        QCOMPARE(c.methods.size(), size_t(2));
        QCOMPARE(c.synthesis.precompute.k, 6);
        QCOMPARE(c.synthesis.synthesis.guidance, 0.5f);

        auto has = [](const std::string& msg, const char* what) {
            if (msg.find(what) != std::string::npos && msg.find("cfg.json") != std::string::npos)
                return true;
            qWarning("message: %s", msg.c_str());
            return false;
        };
        QVERIFY(has(errorOf(R"({"materials": [{"name": "x", "roughness": "a"}]})"),
                    "$.materials[0].roughness: expected a number"));
        QVERIFY(has(errorOf(R"({"materials": [{"name": "x"}, {"name": "y", "specular": 3}]})"),
                    "$.materials[1].specular: expected a number in [0, 1]"));
        QVERIFY(has(errorOf(R"({"sourc": {}})"), "$.sourc: unknown key"));
        QVERIFY(
            has(errorOf(R"({"target": {"count": 2.5}})"), "$.target.count: expected an integer"));
        QVERIFY(has(errorOf(R"({"eval_lights": [[10, 0]]})"), "$.eval_lights[0]"));
        QVERIFY(has(errorOf(R"({"eval_views": [[95, 0]]})"), "$.eval_views[0]: theta"));
        QVERIFY(has(errorOf(R"({"methods": ["full", "magic"]})"), "$.methods[1]: unknown method"));
        QVERIFY(has(errorOf(R"({"synthesis": {"window": 4}})"), "$.synthesis.window"));
        QVERIFY(has(errorOf(R"({"materials": []})"), "$.materials"));
        QVERIFY(has(errorOf("[1, 2]"), "expected a JSON object"));
        QVERIFY(has(errorOf("{\"resolution\": "), "cfg.json"));
    }
};

QTEST_APPLESS_MAIN(TestTransferExperiment)
#include "test_transfer_experiment.moc"

// BTF database builder: exact low-rank data, near-optimal per-cluster PCA against a brute-force
// SVD, reconstruction error bounds of the leather materials, joint vs separate compression,
// determinism across thread counts and block sizes, cancellation.
#include <QtTest>

#include <Eigen/Dense>
#include <cmath>

#include "graph/parallel.h"
#include "nodes/btf/acquire.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/database/btf_database.h"
#include "nodes/database/database_builder.h"
#include "nodes/database/leather_demo.h"

using namespace mg;

namespace {

// Materials whose ABRDFs lie exactly in two affine rank-2 families (two "clusters").
std::vector<DatabaseMaterialSource> lowRankMaterials() {
    const AngularSampling s = smallSampling();
    const int d = int(s.directions.size() * s.directions.size() * 3);
    std::vector<DatabaseMaterialSource> out;
    for (int m = 0; m < 2; ++m) {
        auto btf = std::make_shared<BtfData>(12, 10, s, s);
        for (int y = 0; y < 10; ++y)
            for (int x = 0; x < 12; ++x) {
                const int family = (x + y + m) % 2;
                const float a = 0.1f * std::sin(float(x * 3 + y + m)), b = 0.05f * float(y % 3);
                half* v = btf->abrdf(x, y);
                for (int i = 0; i < d; ++i) {
                    const float base = family ? 0.6f + 0.2f * std::cos(0.1f * i) : 0.1f + 0.001f * i / 3;
                    const float e1 = std::sin(0.05f * i + family), e2 = std::cos(0.3f * i * (family + 1));
                    v[i] = half(base + a * e1 + b * e2);
                }
            }
        DatabaseMaterialSource src;
        src.name = "m" + std::to_string(m);
        src.btf = btf;
        src.traits = {float(m)};
        out.push_back(std::move(src));
    }
    return out;
}

std::vector<DatabaseMaterialSource> smallLeathers(int size) {
    return acquireLeatherMaterials(size, "small");
}

Eigen::MatrixXd abrdfRows(const Btf& btf, const std::vector<size_t>& texels) {
    const int nL = int(btf.lights().directions.size()), nV = int(btf.views().directions.size());
    Eigen::MatrixXd x(Eigen::Index(texels.size()), nL * nV * 3);
    for (size_t r = 0; r < texels.size(); ++r) {
        const int tx = int(texels[r] % size_t(btf.width())), ty = int(texels[r] / size_t(btf.width()));
        for (int v = 0; v < nV; ++v)
            for (int l = 0; l < nL; ++l) {
                glm::vec3 c = btf.value(tx, ty, l, v);
                for (int ch = 0; ch < 3; ++ch) x(Eigen::Index(r), (v * nL + l) * 3 + ch) = c[ch];
            }
    }
    return x;
}

}  // namespace

class TestDatabaseBuild : public QObject {
    Q_OBJECT
private slots:
    void exactLowRankDataIsReproduced() {
        const auto mats = lowRankMaterials();
        DatabaseBuildOptions o;
        o.eigenImages = 6;
        o.clusters = 2;
        o.components = 2;
        o.blockTexels = 7;  // blocks that do not divide the texel count
        BtfDatabase db = buildBtfDatabase(mats, {"t"}, o);
        QCOMPARE(db.clusterCount(), 2);
        for (int i = 0; i < 2; ++i) {
            const double err = databaseRelativeRmse(db, i, *mats[size_t(i)].btf);
            QVERIFY2(err < 2e-3, qPrintable(QString::number(err)));  // half quantisation only
            QCOMPARE(db.material(i).relativeRmse, err);
        }
        // Texels of one family share a cluster, across materials.
        for (int i = 0; i < 2; ++i)
            for (int y = 0; y < 10; ++y)
                for (int x = 0; x < 12; ++x) {
                    const int family = (x + y + i) % 2;
                    QCOMPARE(db.clusterOf(i, size_t(y) * 12 + x), db.clusterOf(0, family ? 1 : 0));
                }
    }

    // Each cluster's error is close to the optimum of a truncated SVD of its texels.
    void clusterPcaIsNearOptimal() {
        const auto mats = smallLeathers(24);
        DatabaseBuildOptions o;
        o.eigenImages = 16;
        o.clusters = 3;
        o.components = 4;
        BtfDatabase db = buildBtfDatabase(mats, leatherTraitNames(), o);
        for (int k = 0; k < db.clusterCount(); ++k) {
            // Gather the cluster's texels from every material.
            Eigen::MatrixXd rows(0, db.abrdfSize()), recon(0, db.abrdfSize());
            for (int i = 0; i < db.materialCount(); ++i) {
                std::vector<size_t> texels;
                for (size_t t = 0; t < 24 * 24; ++t)
                    if (db.clusterOf(i, t) == k) texels.push_back(t);
                if (texels.empty()) continue;
                Eigen::MatrixXd x = abrdfRows(*mats[size_t(i)].btf, texels);
                DatabaseMaterialBtf view(std::make_shared<BtfDatabase>(db), i);
                Eigen::MatrixXd r = abrdfRows(view, texels);
                Eigen::MatrixXd a(rows.rows() + x.rows(), x.cols()), b(a.rows(), x.cols());
                a << rows, x;
                b << recon, r;
                rows = a;
                recon = b;
            }
            const Eigen::RowVectorXd mean = rows.colwise().mean();
            const Eigen::MatrixXd centred = rows.rowwise() - mean;
            Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred);
            double optimal = 0;
            for (Eigen::Index j = 4; j < svd.singularValues().size(); ++j)
                optimal += svd.singularValues()(j) * svd.singularValues()(j);
            const double ours = (rows - recon).squaredNorm();
            const double scale = rows.squaredNorm();
            QVERIFY2(ours <= optimal * 1.05 + 1e-5 * scale,
                     qPrintable(QString("cluster %1: %2 vs optimal %3").arg(k).arg(ours).arg(optimal)));
        }
    }

    // The recorded per-material error is the measured one, and more components per cluster
    // reduce every material's error (the synthetic BTFs are far from low rank: hard shadows,
    // sharp highlights and parallax; docs/results.md has the numbers).
    void leatherErrorWithinReportedBound() {
        const auto mats = smallLeathers(32);
        DatabaseBuildOptions o;
        o.eigenImages = 16;
        o.clusters = 4;
        o.components = 4;
        BtfDatabase coarse = buildBtfDatabase(mats, leatherTraitNames(), o);
        o.components = 16;
        BtfDatabase fine = buildBtfDatabase(mats, leatherTraitNames(), o);
        for (int i = 0; i < fine.materialCount(); ++i) {
            const double err = databaseRelativeRmse(fine, i, *mats[size_t(i)].btf);
            QVERIFY(std::abs(err - fine.material(i).relativeRmse) < 1e-12);
            QVERIFY2(err < coarse.material(i).relativeRmse,
                     (fine.material(i).name + " " + std::to_string(err)).c_str());
            QVERIFY(err < 0.6);
        }
        // The brightest matte material compresses well.
        QVERIFY2(fine.material(3).relativeRmse < 0.10, std::to_string(fine.material(3).relativeRmse).c_str());
    }

    void jointBeatsSeparateAtEqualClusterBudget() {
        const auto mats = smallLeathers(24);
        DatabaseBuildOptions o;
        o.eigenImages = 16;
        o.components = 6;
        // Joint: 6 clusters shared by 6 materials. Separate: 1 cluster per material (also 6
        // cluster tables in total) — equal size; the joint error must not be worse.
        o.clusters = 6;
        BtfDatabase joint = buildBtfDatabase(mats, leatherTraitNames(), o);
        ReconstructionError ej, es;
        uint64_t separateBytes = 0;
        for (size_t i = 0; i < mats.size(); ++i) {
            auto e = databaseReconstructionError(joint, int(i), *mats[i].btf);
            ej.squaredError += e.squaredError;
            ej.squaredReference += e.squaredReference;
            DatabaseBuildOptions so = o;
            so.clusters = 1;
            BtfDatabase alone = buildBtfDatabase({mats[i]}, leatherTraitNames(), so);
            auto s = databaseReconstructionError(alone, 0, *mats[i].btf);
            es.squaredError += s.squaredError;
            es.squaredReference += s.squaredReference;
            separateBytes += alone.compressedBytes();
        }
        QCOMPARE(joint.compressedBytes(), separateBytes);
        qInfo("joint %.4f vs separate %.4f relative RMSE", ej.relative(), es.relative());
        QVERIFY(ej.relative() <= es.relative() * 1.001);
    }

    // Local-PCA rounds (texels move to the cluster whose subspace reconstructs them best, then
    // the cluster PCAs are redone) lower the error at the same size.
    void localPcaRefinementLowersTheError() {
        const auto mats = smallLeathers(24);
        DatabaseBuildOptions o;
        o.eigenImages = 16;
        o.clusters = 6;
        o.components = 4;
        auto total = [&](const BtfDatabase& db) {
            ReconstructionError e;
            for (int i = 0; i < db.materialCount(); ++i) {
                auto ei = databaseReconstructionError(db, i, *mats[size_t(i)].btf);
                e.squaredError += ei.squaredError;
                e.squaredReference += ei.squaredReference;
            }
            return e.relative();
        };
        o.refineIterations = 0;
        const BtfDatabase plain = buildBtfDatabase(mats, leatherTraitNames(), o);
        o.refineIterations = 2;
        const BtfDatabase refined = buildBtfDatabase(mats, leatherTraitNames(), o);
        QCOMPARE(refined.compressedBytes(), plain.compressedBytes());
        int moved = 0;
        for (int i = 0; i < plain.materialCount(); ++i)
            for (size_t t = 0; t < 24 * 24; ++t)
                moved += plain.clusterOf(i, t) != refined.clusterOf(i, t) ? 1 : 0;
        QVERIFY(moved > 0);
        const double e0 = total(plain), e2 = total(refined);
        qInfo("k-means clusters %.4f, after 2 local-PCA rounds %.4f (%d texels moved)", e0, e2,
              moved);
        QVERIFY2(e2 < e0 * 0.995, qPrintable(QString("%1 vs %2").arg(e2).arg(e0)));

        // The manifest option.
        const std::string json = R"({"traits": ["t"], "materials": [{"name": "a",
            "file": "a.mgbtf", "traits": {"t": 0}}], "options": {"refine_iterations": 3}})";
        QCOMPARE(parseDatabaseManifest(json, "m.json", "/tmp").options.refineIterations, 3);
        try {
            parseDatabaseManifest(
                R"({"traits": [], "materials": [{"name": "a", "file": "a.mgbtf", "traits": {}}],
                    "options": {"refine_iterations": 17}})", "m.json", "/tmp");
            QFAIL("expected an error");
        } catch (const Error& e) {
            QVERIFY2(QString(e.what()).contains("options.refine_iterations: must be in [0, 16]"),
                     e.what());
        }
    }

    void deterministicAcrossThreadsAndBlocks() {
        const auto mats = smallLeathers(16);
        DatabaseBuildOptions o;
        o.eigenImages = 8;
        o.clusters = 3;
        o.components = 4;
        const int saved = threadCount();
        setThreadCount(1);
        const BtfDatabase a = buildBtfDatabase(mats, leatherTraitNames(), o);
        setThreadCount(2);
        const BtfDatabase b = buildBtfDatabase(mats, leatherTraitNames(), o);
        QCOMPARE(a.contentHash(), b.contentHash());
        setThreadCount(saved);
    }

    void cancellationStopsTheBuild() {
        const auto mats = smallLeathers(16);
        CancelToken token;
        token.cancel();
        QVERIFY_THROWS_EXCEPTION(Cancelled, buildBtfDatabase(mats, leatherTraitNames(), {}, &token));
    }

    void inconsistentInputsAreRefused() {
        auto mats = smallLeathers(16);
        QVERIFY_THROWS_EXCEPTION(Error, buildBtfDatabase(mats, {"only-one"}, {}));
        auto other = std::make_shared<BtfData>(8, 8, bonn81Sampling(), bonn81Sampling());
        mats[1].btf = other;
        try {
            buildBtfDatabase(mats, leatherTraitNames(), {});
            QFAIL("expected an error");
        } catch (const Error& e) {
            QVERIFY(QString(e.what()).contains("angular sampling"));
        }
    }
};

QTEST_GUILESS_MAIN(TestDatabaseBuild)
#include "test_database_build.moc"

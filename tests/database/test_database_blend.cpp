// database.blend: the weight rule (hand-computed values, sum 1, threshold), a material with
// weight 1 reproduces the single-material synthesis, the blend is the weighted sum of the
// reconstructions, and a slider change recomputes no synthesis (compute counters).
#include <QtTest>

#include <cmath>

#include "graph/evaluator.h"
#include "graph/graph.h"
#include "nodes/database/btf_database.h"
#include "nodes/database/database_blend.h"
#include "nodes/database/database_builder.h"
#include "nodes/database/leather_demo.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

std::shared_ptr<const BtfDatabase> testDatabase() {
    static std::shared_ptr<const BtfDatabase> db = [] {
        auto sources = acquireLeatherMaterials(32, "small");
        DatabaseBuildOptions o;
        o.eigenImages = 8;
        o.clusters = 4;
        o.components = 4;
        return std::make_shared<const BtfDatabase>(
            buildBtfDatabase(sources, leatherTraitNames(), o));
    }();
    return db;
}

Image targetHeight(int size) {
    LeatherRecipe r = leatherRecipes()[0];
    r.seed = 99;
    r.sites = 30;
    return leatherHeightfield(r, size);
}

}  // namespace

class TestDatabaseBlend : public QObject {
    Q_OBJECT
private slots:
    void weightsFollowTheGaussianRule() {
        const std::vector<std::vector<float>> scores = {{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 2.0f}};
        const std::vector<float> w = traitBlendWeights(scores, {0.25f, 0.0f}, 0.5f, 0.0f);
        // k = exp(−d²/(2·0.25)): d² = 0.0625, 0.5625, 4.0625.
        const double k0 = std::exp(-0.125), k1 = std::exp(-1.125), k2 = std::exp(-8.125);
        const double s = k0 + k1 + k2;
        QVERIFY(std::abs(w[0] - k0 / s) < 1e-6);
        QVERIFY(std::abs(w[1] - k1 / s) < 1e-6);
        QVERIFY(std::abs(w[2] - k2 / s) < 1e-6);
        // Threshold: the third (≈ 0.0008) is dropped and the others renormalised.
        const std::vector<float> t = traitBlendWeights(scores, {0.25f, 0.0f}, 0.5f, 0.01f);
        QCOMPARE(t[2], 0.0f);
        QVERIFY(std::abs(t[0] - k0 / (k0 + k1)) < 1e-6);
        QVERIFY(std::abs(t[0] + t[1] - 1.0f) < 1e-6f);
        // A threshold above every weight keeps the best material alone.
        const std::vector<float> one = traitBlendWeights(scores, {0.9f, 0.0f}, 0.5f, 0.99f);
        QCOMPARE(one, (std::vector<float>{0.0f, 1.0f, 0.0f}));
        // Far from every material with a narrow kernel: still finite and normalised.
        const std::vector<float> far = traitBlendWeights(scores, {50.0f, 50.0f}, 0.01f, 0.0f);
        QCOMPARE(far[0] + far[1] + far[2], 1.0f);
        QVERIFY_THROWS_EXCEPTION(Error, traitBlendWeights(scores, {0.0f, 0.0f}, 0.0f, 0.0f));
    }

    void weightsOfTheDatabaseSumToOne() {
        auto db = testDatabase();
        std::vector<std::vector<float>> scores;
        for (int i = 0; i < db->materialCount(); ++i) scores.push_back(db->material(i).traits);
        for (float threshold : {0.0f, 0.05f, 0.2f}) {
            const auto w = traitBlendWeights(scores, {0.4f, 0.3f, 0.5f, 0.6f}, 0.3f, threshold);
            float sum = 0;
            for (float x : w) {
                sum += x;
                QVERIFY(x == 0.0f || x >= threshold);
            }
            QVERIFY(std::abs(sum - 1.0f) < 1e-5f);
        }
    }

    void singleMaterialReproducesItsSynthesis() {
        auto db = testDatabase();
        const Image target = targetHeight(32);
        DatabaseSynthesisParams sp;
        // Sliders at material 3's scores with a narrow kernel: weight 1 on it.
        std::vector<float> w;
        auto blended = blendDatabase(db, target, db->material(3).traits, 0.01f, 0.05f, sp, &w);
        QCOMPARE(w[3], 1.0f);
        QCOMPARE(blended->layers().size(), size_t(1));
        auto coords = synthesizeDatabaseMaterial(db, 3, target, sp);
        DatabaseMaterialBtf single(db, 3);
        for (int y = 0; y < 32; y += 3)
            for (int x = 0; x < 32; x += 5) {
                const int u = int(std::lround(coords->u(x, y))), v = int(std::lround(coords->v(x, y)));
                for (int l = 0; l < 13; l += 6)
                    QCOMPARE(blended->value(x, y, l, 2), single.value(u, v, l, 2));
            }
    }

    void blendIsTheWeightedSum() {
        auto db = testDatabase();
        const Image target = targetHeight(32);
        DatabaseSynthesisParams sp;
        std::vector<float> w;
        auto blended = blendDatabase(db, target, {0.45f, 0.5f, 0.4f, 0.5f}, 0.4f, 0.05f, sp, &w);
        QVERIFY(blended->layers().size() >= 2);
        for (int y = 0; y < 32; y += 7)
            for (int x = 0; x < 32; x += 7) {
                glm::vec3 ref(0.0f);
                for (const auto& layer : blended->layers()) {
                    const int u = int(std::lround(layer.coords->u(x, y)));
                    const int v = int(std::lround(layer.coords->v(x, y)));
                    ref += layer.weight * db->value(layer.material, u, v, 4, 1);
                }
                const glm::vec3 got = blended->value(x, y, 4, 1);
                for (int c = 0; c < 3; ++c) QVERIFY(std::abs(got[c] - ref[c]) < 1e-6f);
            }
    }

    // Through the graph: a slider change re-evaluates the blend node but runs no synthesis.
    void sliderChangeRecomputesOnlyTheBlend() {
        auto db = testDatabase();
        const Image target = targetHeight(32);
        clearDatabaseSynthesisCache();
        DatabaseSynthesisParams sp;
        const std::vector<float> sliders = {0.45f, 0.5f, 0.4f, 0.5f};
        const uint64_t s0 = databaseSynthesisComputeCount(), p0 = databasePrecomputeCount();
        std::vector<float> w1, w2;
        auto a = blendDatabase(db, target, sliders, 0.4f, 0.05f, sp, &w1);
        const uint64_t s1 = databaseSynthesisComputeCount();
        QCOMPARE(s1 - s0, uint64_t(a->layers().size()));
        QCOMPARE(databasePrecomputeCount() - p0, uint64_t(a->layers().size()));
        // Move a slider a little: the same active materials, new weights, no new synthesis.
        std::vector<float> moved = sliders;
        moved[0] += 0.02f;
        auto b = blendDatabase(db, target, moved, 0.4f, 0.05f, sp, &w2);
        QCOMPARE(b->layers().size(), a->layers().size());
        QCOMPARE(databaseSynthesisComputeCount(), s1);
        QVERIFY(w1 != w2);
        QVERIFY(a->contentHash() != b->contentHash());
        // A new target does synthesize again.
        blendDatabase(db, targetHeight(16), moved, 0.4f, 0.05f, sp);
        QVERIFY(databaseSynthesisComputeCount() > s1);
    }

    void nodeIsRegistered() {
        const NodeDef* def = builtinRegistry().find("database.blend");
        QVERIFY(def);
        for (const char* p : {"roughness", "glossiness", "grain_depth", "colour", "kernel_width",
                              "threshold"})
            QVERIFY2(def->param(p), p);
        QVERIFY(builtinRegistry().find("database.source"));
        QVERIFY(builtinRegistry().find("database.material"));
    }

    void materialWithoutHeightfieldIsAnError() {
        auto sources = acquireLeatherMaterials(16, "small");
        sources.resize(2);
        sources[1].height = Image();
        DatabaseBuildOptions o;
        o.eigenImages = 4;
        o.clusters = 2;
        o.components = 2;
        auto db = std::make_shared<const BtfDatabase>(buildBtfDatabase(sources, leatherTraitNames(), o));
        try {
            synthesizeDatabaseMaterial(db, 1, targetHeight(16), {});
            QFAIL("expected an error");
        } catch (const Error& e) {
            QVERIFY(QString(e.what()).contains("heightfield"));
        }
    }
};

QTEST_GUILESS_MAIN(TestDatabaseBlend)
#include "test_database_blend.moc"

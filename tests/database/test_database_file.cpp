// .mgdb files and manifests: round trip (mapped reading equals the built tables), a Btf view,
// angular interpolation, truncated and damaged files at many offsets, bad manifests naming the
// JSON path.
#include <QTemporaryDir>
#include <QtTest>

#include <cstring>
#include <fstream>
#include <glm/geometric.hpp>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "nodes/btf/btf_data.h"
#include "nodes/btf/btf_file.h"
#include "nodes/database/btf_database.h"
#include "nodes/database/database_builder.h"
#include "nodes/database/leather_demo.h"
#include "manifest_checks.h"

using namespace mg;

namespace {

BtfDatabase smallDatabase(std::vector<DatabaseMaterialSource>* sourcesOut = nullptr) {
    auto sources = acquireLeatherMaterials(16, "small");
    DatabaseBuildOptions o;
    o.eigenImages = 8;
    o.clusters = 3;
    o.components = 4;
    BtfDatabase db = buildBtfDatabase(sources, leatherTraitNames(), o);
    if (sourcesOut) *sourcesOut = std::move(sources);
    return db;
}

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

}  // namespace

class TestDatabaseFile : public QObject {
    Q_OBJECT
private slots:
    void roundTrip() {
        QTemporaryDir dir;
        std::vector<DatabaseMaterialSource> sources;
        const BtfDatabase db = smallDatabase(&sources);
        const std::string path = dir.filePath("a.mgdb").toStdString();
        db.write(path);
        auto back = BtfDatabase::open(path);
        QCOMPARE(back->contentHash(), db.contentHash());
        QCOMPARE(back->materialCount(), 6);
        QCOMPARE(back->traitNames(), leatherTraitNames());
        QCOMPARE(back->compressedBytes(), db.compressedBytes());
        for (int i = 0; i < db.materialCount(); ++i) {
            QCOMPARE(back->material(i).name, db.material(i).name);
            QCOMPARE(back->material(i).traits, db.material(i).traits);
            QCOMPARE(back->material(i).relativeRmse, db.material(i).relativeRmse);
            QVERIFY(back->heightfield(i) != nullptr);
            QVERIFY(*back->heightfield(i) == sources[size_t(i)].height);
            for (int y = 0; y < 16; y += 5)
                for (int x = 0; x < 16; x += 3)
                    for (int l = 0; l < 13; l += 4)
                        for (int v = 0; v < 13; v += 5)
                            QCOMPARE(back->value(i, x, y, l, v), db.value(i, x, y, l, v));
        }
    }

    // value(), reconstructAbrdf() and the Btf view agree; interpolation at sampled directions
    // returns the sampled value and between them a convex combination.
    void reconstructionApis() {
        auto db = std::make_shared<const BtfDatabase>(smallDatabase());
        std::vector<float> abrdf(size_t(db->abrdfSize()));
        db->reconstructAbrdf(2, 5, 7, abrdf.data());
        const int nL = 13;
        for (int v = 0; v < 13; ++v)
            for (int l = 0; l < 13; ++l) {
                const glm::vec3 c = db->value(2, 5, 7, l, v);
                for (int ch = 0; ch < 3; ++ch)
                    QCOMPARE(abrdf[size_t((v * nL + l) * 3 + ch)], c[ch]);
            }
        QCOMPARE(db->value(2, 5 + 16, 7 - 16, 3, 4), db->value(2, 5, 7, 3, 4));  // wraps
        DatabaseMaterialBtf view(db, 2);
        QCOMPARE(view.value(5, 7, 3, 4), db->value(2, 5, 7, 3, 4));
        BtfInterpolator interp(view);
        const auto& dirs = db->lights().directions;
        const glm::vec3 at = interp.sample(5, 7, dirs[3], dirs[4]);
        const glm::vec3 ref = db->value(2, 5, 7, 3, 4);
        for (int ch = 0; ch < 3; ++ch) QVERIFY(std::abs(at[ch] - ref[ch]) < 1e-6f);
        const glm::vec3 mid = glm::normalize(dirs[1] + dirs[2] + dirs[0]);
        const glm::vec3 s = interp.sample(5, 7, mid, dirs[0]);
        float lo = 1e9f, hi = -1e9f;
        for (int l = 0; l < 13; ++l) {
            lo = std::min(lo, db->value(2, 5, 7, l, 0).y);
            hi = std::max(hi, db->value(2, 5, 7, l, 0).y);
        }
        QVERIFY(s.y >= lo - 1e-6f && s.y <= hi + 1e-6f);
    }

    void truncatedFilesFailClearly() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("a.mgdb").toStdString();
        smallDatabase().write(path);
        const std::string bytes = readFile(path);
        const std::string cut = dir.filePath("cut.mgdb").toStdString();
        // Many cut points: inside the header, the directions, the tables and the payloads.
        std::vector<size_t> cuts = {0, 4, 8, 20, 95, 96, 100, 200, 400, 1000};
        for (size_t c = 1500; c < bytes.size(); c += bytes.size() / 37) cuts.push_back(c);
        cuts.push_back(bytes.size() - 1);
        for (size_t c : cuts) {
            writeFileAtomic(cut, bytes.substr(0, c));
            const std::string e = errorOf([&] { BtfDatabase::open(cut); });
            QVERIFY2(!e.empty(), qPrintable(QString("no error at %1").arg(c)));
            QVERIFY2(e.find("cut.mgdb") != std::string::npos, e.c_str());
        }
    }

    void damagedFieldsAreNamed() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("a.mgdb").toStdString();
        smallDatabase().write(path);
        const std::string good = readFile(path);
        auto damaged = [&](size_t offset, uint64_t value, size_t width) {
            std::string b = good;
            std::memcpy(b.data() + offset, &value, width);
            const std::string p = dir.filePath("d.mgdb").toStdString();
            writeFileAtomic(p, b);
            return errorOf([&] { BtfDatabase::open(p); });
        };
        QVERIFY(damaged(0, 0x58, 1).find("magic") != std::string::npos);
        QVERIFY(damaged(8, 7, 4).find("version 7") != std::string::npos);
        QVERIFY(damaged(40, good.size() + 10, 8).find("header records") != std::string::npos);
        QVERIFY(damaged(80, good.size() - 8, 8).find("cluster table") != std::string::npos);
        QVERIFY(damaged(88, 12, 8).find("cluster table") != std::string::npos);
        QVERIFY(damaged(64, good.size() - 2, 8).find("metadata") != std::string::npos);
        uint64_t matTable;
        std::memcpy(&matTable, good.data() + 56, 8);
        QVERIFY(damaged(size_t(matTable) + 8, good.size() + 64, 8).find("cluster ids") !=
                std::string::npos);
        QVERIFY(damaged(size_t(matTable), 70000, 4).find("bad size") != std::string::npos);
        QVERIFY(damaged(size_t(matTable), 17, 4).find("material 0") != std::string::npos);
    }

    void badManifestsNameTheJsonPath() { manifest_checks::badManifestsNameTheJsonPath(); }
    void manifestBuildMatchesInMemoryBuild() {
        manifest_checks::manifestBuildMatchesInMemoryBuild();
    }
};

QTEST_GUILESS_MAIN(TestDatabaseFile)
#include "test_database_file.moc"

// Manifest checks of test_database_file.cpp, kept apart because moc cannot parse the raw
// string literals they use.
#pragma once
#include <QTemporaryDir>
#include <QtTest>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "nodes/btf/btf_file.h"
#include "nodes/database/database_builder.h"
#include "nodes/database/leather_demo.h"

namespace manifest_checks {
using namespace mg;

inline std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

inline void badManifestsNameTheJsonPath() {
        auto err = [](const std::string& json) {
            return errorOf([&] { parseDatabaseManifest(json, "m.json", "/tmp"); });
        };
        QVERIFY(err("{").find("m.json") != std::string::npos);
        QVERIFY(err("[]").find("top level") != std::string::npos);
        QVERIFY(err(R"({"materials": []})").find("traits: missing") != std::string::npos);
        QVERIFY(err(R"({"traits": [1], "materials": []})").find("traits[0]") != std::string::npos);
        QVERIFY(err(R"({"traits": ["a"], "materials": []})").find("materials: no materials") !=
                std::string::npos);
        const std::string base = R"({"traits": ["a", "b"], "materials": [{"name": "x",
            "file": "x.mgbtf", "traits": {"a": 1, "b": 2}}, )";
        QVERIFY(err(base + R"({"name": "y", "file": "y.mgbtf", "traits": {"a": 1}}]})")
                    .find("materials[1].traits.b: missing") != std::string::npos);
        QVERIFY(err(base + R"({"name": "y", "file": "y.mgbtf", "traits": {"a": 1, "b": "z"}}]})")
                    .find("materials[1].traits.b: expected a number") != std::string::npos);
        QVERIFY(err(base + R"({"name": "y", "file": "y.mgbtf", "traits": {"a": 1, "b": 1, "c": 0}}]})")
                    .find("materials[1].traits.c") != std::string::npos);
        QVERIFY(err(base + R"({"name": "x", "file": "y.mgbtf", "traits": {"a": 1, "b": 1}}]})")
                    .find("materials[1].name: duplicate") != std::string::npos);
        QVERIFY(err(base + R"({"name": "y", "traits": {"a": 1, "b": 1}}]})")
                    .find("materials[1].file") != std::string::npos);
        QVERIFY(err(base + R"({"name": "y", "file": "y", "traits": {"a": 1, "b": 1}}],
                    "options": {"clusters": 0}})")
                    .find("options.clusters: must be in") != std::string::npos);
        QVERIFY(err(base + R"({"name": "y", "file": "y", "traits": {"a": 1, "b": 1}}],
                    "options": {"clusterz": 3}})")
                    .find("options.clusterz: unknown option") != std::string::npos);
        QVERIFY(err(base + R"({"name": "y", "file": "y", "traits": {"a": 1, "b": 1}}],
                    "options": {"components": 2.5}})")
                    .find("options.components: expected an integer") != std::string::npos);
        // A valid one resolves relative paths against the base folder.
        DatabaseManifest m = parseDatabaseManifest(
            base + R"({"name": "y", "file": "/abs/y.mgbtf", "traits": {"a": 3, "b": 4}}],
                   "options": {"clusters": 5}})",
            "m.json", "/base");
        QCOMPARE(m.materials.size(), size_t(2));
        QCOMPARE(m.materials[0].file.string(), std::string("/base/x.mgbtf"));
        QCOMPARE(m.materials[1].file.string(), std::string("/abs/y.mgbtf"));
        QCOMPARE(m.materials[1].traits, (std::vector<float>{3.0f, 4.0f}));
        QCOMPARE(m.options.clusters, 5);
    }

    // A manifest of .mgbtf files builds the same database as the in-memory materials.
inline void manifestBuildMatchesInMemoryBuild() {
        QTemporaryDir dir;
        auto sources = acquireLeatherMaterials(16, "small");
        sources.resize(2);
        std::string json = R"({"traits": ["roughness", "glossiness", "grain_depth", "colour"],
                               "materials": [)";
        for (size_t i = 0; i < sources.size(); ++i) {
            writeMgbtf(dir.filePath(QString::fromStdString(sources[i].name + ".mgbtf")).toStdString(),
                       *sources[i].btf);
            json += std::string(i ? "," : "") + R"({"name": ")" + sources[i].name +
                    R"(", "file": ")" + sources[i].name + R"(.mgbtf", "traits": {)";
            for (size_t t = 0; t < 4; ++t)
                json += std::string(t ? "," : "") + "\"" + leatherTraitNames()[t] +
                        "\": " + std::to_string(sources[i].traits[t]);
            json += "}}";
        }
        json += R"(], "options": {"clusters": 2, "components": 3, "eigen_images": 6}})";
        const std::string manifestPath = dir.filePath("m.json").toStdString();
        writeFileAtomic(manifestPath, json);
        DatabaseManifest man = readDatabaseManifest(manifestPath);
        auto loaded = loadManifestMaterials(man);
        BtfDatabase fromFiles = buildBtfDatabase(loaded, man.traits, man.options);
        for (auto& s : sources) {
            s.height = Image();
            for (float& t : s.traits) t = float(std::stod(std::to_string(t)));
        }
        BtfDatabase inMemory = buildBtfDatabase(sources, man.traits, man.options);
        QCOMPARE(fromFiles.value(1, 3, 4, 5, 6), inMemory.value(1, 3, 4, 5, 6));
        QCOMPARE(fromFiles.material(1).relativeRmse, inMemory.material(1).relativeRmse);
        QVERIFY(!hashManifestInputs(man).empty());
    }

}  // namespace manifest_checks

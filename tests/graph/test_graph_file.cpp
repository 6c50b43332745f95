// .mgraph files: exact round trips, atomic saves, and bad input naming the JSON path.
#include <QTemporaryDir>
#include <QtTest>
#include <filesystem>
#include <fstream>

#include "graph/atomic_file.h"
#include "graph/graph_file.h"
#include "test_nodes.h"

using namespace mg;

class TestGraphFile : public QObject {
    Q_OBJECT
    NodeRegistry registry = mgtest::makeTestRegistry();

    Graph sample() {
        Graph g(registry);
        g.addNode("test.source", "src");
        g.addNode("test.scale", "scale");
        g.addNode("test.add", "sum");
        g.setParam("src", "value", 0.1);  // not exactly representable: must survive anyway
        g.setParam("scale", "factor", -3.75);
        g.setName("sum", "Sum of parts");
        g.setPosition("scale", {120.5, -40.25});
        g.connect({"src", "out"}, {"scale", "in"});
        g.connect({"scale", "out"}, {"sum", "a"});
        g.connect({"src", "out"}, {"sum", "b"});
        g.expose("scale", "factor", "strength");
        g.settings().workingSize = 256;
        g.settings().seed = 1234;
        return g;
    }

    // Loads `json` and returns the error message (empty if it loaded).
    std::string loadError(const std::string& json) {
        try {
            graphFromJson(json, registry, "bad.mgraph");
        } catch (const Error& e) {
            return e.what();
        }
        return {};
    }
    static std::string minimal(const std::string& nodes, const std::string& connections = "[]") {
        return R"({"format":"mesograph-graph","version":1,"nodes":)" + nodes +
               R"(,"connections":)" + connections + "}";
    }

private slots:
    void roundTripIsExact() {
        Graph g = sample();
        const std::string text = graphToJson(g);
        Graph back = graphFromJson(text, registry, "mem");
        QVERIFY(back == g);
        QCOMPARE(graphToJson(back), text);
        QCOMPARE(std::get<double>(back.param("src", "value")), 0.1);
        QCOMPARE(back.node("scale").position, glm::dvec2(120.5, -40.25));
        QCOMPARE(back.settings().seed, 1234ll);
    }

    void unknownFieldsAreKeptWithAWarning() {
        std::string json = R"({"format":"mesograph-graph","version":1,"future":{"x":[1,2]},
            "nodes":[{"id":"a","type":"test.source","params":{"value":2,"gone":5},"ui":{"color":"red"}}]})";
        std::vector<std::string> warnings;
        Graph g = graphFromJson(json, registry, "f.mgraph", &warnings);
        QCOMPARE(warnings.size(), size_t(3));  // future, ui kept; params.gone ignored
        bool sawGone = false;
        for (auto& w : warnings) sawGone |= w.find("nodes[0].params.gone") != std::string::npos;
        QVERIFY(sawGone);
        const std::string out = graphToJson(g);
        QVERIFY(out.find("\"future\"") != std::string::npos);
        QVERIFY(out.find("\"color\": \"red\"") != std::string::npos);
        QVERIFY(graphFromJson(out, registry, "again") == g);
        // A top-level description is documented: kept, and no warning.
        warnings.clear();
        Graph d = graphFromJson(R"({"format":"mesograph-graph","version":1,"description":"Fine calf","nodes":[]})",
                                registry, "d.mgraph", &warnings);
        QVERIFY(warnings.empty());
        QVERIFY(graphToJson(d).find("\"description\": \"Fine calf\"") != std::string::npos);
    }

    void editorLayoutIsKeptWithoutWarning() {
        // The editor's frames, comments and reroute dots (docs/editor.md) live in a top-level
        // "editor" object: documented, so kept byte for byte and not warned about.
        const std::string json = R"({"format":"mesograph-graph","version":1,"nodes":[
            {"id":"a","type":"test.source"},{"id":"b","type":"test.scale"}],
            "connections":[{"from":"a.out","to":"b.in"}],
            "editor":{"frames":[{"id":"frame1","title":"Pattern","color":"#3d5a80",
                                 "rect":[-20,-40,400,200.5]}],
                      "comments":[{"id":"comment1","text":"tiles","position":[5,6],"width":180}],
                      "reroutes":[{"from":"a.out","to":"b.in","points":[[100,30.25]]}]}})";
        std::vector<std::string> warnings;
        Graph g = graphFromJson(json, registry, "e.mgraph", &warnings);
        QVERIFY(warnings.empty());
        const std::string out = graphToJson(g);
        QVERIFY(out.find("\"title\": \"Pattern\"") != std::string::npos);
        QVERIFY(out.find("30.25") != std::string::npos);
        Graph back = graphFromJson(out, registry, "again", &warnings);
        QVERIFY(warnings.empty());
        QVERIFY(back == g);
        QCOMPARE(graphToJson(back), out);
        // A file without the object is written exactly as before (no empty "editor" key).
        QVERIFY(graphToJson(sample()).find("\"editor\"") == std::string::npos);
    }

    void saveIsAtomicAndLoadResolvesRelativeFiles() {
        QTemporaryDir dir;
        const std::filesystem::path path = dir.filePath("g.mgraph").toStdString();
        saveGraph(sample(), path);
        Graph loaded = loadGraph(path, registry);
        QVERIFY(loaded == sample());
        QCOMPARE(loaded.settings().resolvePath("height.exr"),
                 (std::filesystem::path(dir.path().toStdString()) / "height.exr").string());
        // Saving into a folder that does not exist fails and leaves no stray files.
        QVERIFY_THROWS_EXCEPTION(Error, saveGraph(sample(), path.parent_path() / "missing" / "g.mgraph"));
        // A failing write leaves the old file byte-identical and no temporary behind.
        const std::string before = readFile(path);
        QVERIFY_THROWS_EXCEPTION(Error, writeViaTempFile(path, [](const std::filesystem::path& tmp) {
            std::ofstream(tmp) << "partial";
            throw Error("simulated crash while writing");
        }));
        QCOMPARE(readFile(path), before);
        QCOMPARE(int(std::distance(std::filesystem::directory_iterator(dir.path().toStdString()),
                                   std::filesystem::directory_iterator())),
                 1);
    }

    void malformedJsonGivesLineAndColumn() {
        std::string e = loadError("{\n  \"format\": \"mesograph-graph\",\n  \"nodes\": [ }\n");
        QVERIFY2(e.find("bad.mgraph:3:") == 0, e.c_str());
        QVERIFY2(e.find("malformed JSON") != std::string::npos, e.c_str());
    }

    void wrongFormatOrVersion() {
        QVERIFY(loadError(R"({"format":"other","version":1,"nodes":[]})").find("bad.mgraph: format:") == 0);
        std::string e = loadError(R"({"format":"mesograph-graph","version":7,"nodes":[]})");
        QVERIFY2(e.find("version: file format version 7 is newer") != std::string::npos, e.c_str());
        e = loadError(R"({"format":"mesograph-graph","nodes":[]})");
        QVERIFY2(e.find("version: expected a number") != std::string::npos, e.c_str());
    }

    void unknownNodeType() {
        std::string e = loadError(minimal(R"([{"id":"a","type":"test.source"},{"id":"b","type":"nope.x"}])"));
        QCOMPARE(e, std::string("bad.mgraph: nodes[1].type: unknown node type 'nope.x'"));
    }

    void wrongParameterType() {
        std::string e = loadError(minimal(R"([{"id":"a","type":"test.scale","params":{"factor":"big"}}])"));
        QCOMPARE(e, std::string("bad.mgraph: nodes[0].params.factor: expected a number, found a string"));
        e = loadError(minimal(R"([{"id":"a","type":"test.source","params":{"size":2.5}}])"));
        QVERIFY2(e.find("nodes[0].params.size: expected an integer") != std::string::npos, e.c_str());
    }

    void outOfRangeValue() {
        std::string e = loadError(minimal(R"([{"id":"a","type":"test.scale","params":{"factor":500}}])"));
        QCOMPARE(e, std::string("bad.mgraph: nodes[0].params.factor: value 500 is outside the "
                                "allowed range [-100, 100]"));
    }

    void unknownPort() {
        std::string e = loadError(minimal(R"([{"id":"a","type":"test.source"},{"id":"b","type":"test.scale"}])",
                                          R"([{"from":"a.out","to":"b.nope"}])"));
        QVERIFY2(e.find("connections[0]: node 'b' (test.scale) has no input 'nope'") != std::string::npos,
                 e.c_str());
    }

    void danglingConnection() {
        std::string e = loadError(minimal(R"([{"id":"a","type":"test.source"}])",
                                          R"([{"from":"a.out","to":"ghost.in"}])"));
        QCOMPARE(e, std::string("bad.mgraph: connections[0].to: dangling connection: no node 'ghost'"));
        e = loadError(minimal(R"([{"id":"a","type":"test.scale"}])", R"([{"from":"a","to":"a.in"}])"));
        QVERIFY2(e.find("connections[0].from: expected 'node.port'") != std::string::npos, e.c_str());
    }

    void cycle() {
        std::string e = loadError(minimal(
            R"([{"id":"a","type":"test.scale"},{"id":"b","type":"test.scale"}])",
            R"([{"from":"a.out","to":"b.in"},{"from":"b.out","to":"a.in"}])"));
        QVERIFY2(e.find("connections[1]: connecting b.out to a.in would create a cycle") != std::string::npos,
                 e.c_str());
    }

    void typeMismatchInFile() {
        std::string e = loadError(minimal(R"([{"id":"s","type":"test.sites"},{"id":"b","type":"test.scale"}])",
                                          R"([{"from":"s.out","to":"b.in"}])"));
        QVERIFY2(e.find("connections[0]: cannot connect s.out (sites) to b.in (image)") != std::string::npos,
                 e.c_str());
    }

    void duplicateIdsAndDoubleInputs() {
        std::string e = loadError(minimal(R"([{"id":"a","type":"test.source"},{"id":"a","type":"test.source"}])"));
        QCOMPARE(e, std::string("bad.mgraph: nodes[1].id: duplicate node id 'a'"));
        e = loadError(minimal(R"([{"id":"a","type":"test.source"},{"id":"c","type":"test.source"},{"id":"b","type":"test.scale"}])",
                              R"([{"from":"a.out","to":"b.in"},{"from":"c.out","to":"b.in"}])"));
        QVERIFY2(e.find("connections[1].to: input b.in is connected twice") != std::string::npos, e.c_str());
    }

    void structuralErrors() {
        QVERIFY(loadError("[1,2]").find("top level must be a JSON object") != std::string::npos);
        std::string e = loadError(R"({"format":"mesograph-graph","version":1,"nodes":{}})");
        QCOMPARE(e, std::string("bad.mgraph: nodes: expected an array, found an object"));
        e = loadError(minimal(R"([{"id":"a","type":"test.source","position":[1]}])"));
        QVERIFY2(e.find("nodes[0].position: expected 2 numbers, found 1") != std::string::npos, e.c_str());
        e = loadError(R"({"format":"mesograph-graph","version":1,"nodes":[],"exposed":[{"node":"x","param":"y"}]})");
        QVERIFY2(e.find("exposed[0].node: no node 'x'") != std::string::npos, e.c_str());
    }

    void missingFileNamesThePath() {
        try {
            loadGraph("/nonexistent/dir/g.mgraph", registry);
            QFAIL("expected an error");
        } catch (const Error& e) {
            QVERIFY2(std::string(e.what()).find("/nonexistent/dir/g.mgraph") != std::string::npos, e.what());
        }
    }
};

QTEST_GUILESS_MAIN(TestGraphFile)
#include "test_graph_file.moc"

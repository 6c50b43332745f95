// Lazy re-evaluation, caching, cancellation, errors as values and determinism of the engine.
#include <QtTest>

#include "graph/evaluator.h"
#include "graph/graph_file.h"
#include "test_nodes.h"

using namespace mg;
using namespace mgtest;

class TestEngine : public QObject {
    Q_OBJECT

    NodeRegistry registry = makeTestRegistry();

    // A -> B -> C and D -> C (C = B + D), the reference topology.
    Graph chain() {
        Graph g(registry);
        g.addNode("test.source", "A");
        g.addNode("test.scale", "B");
        g.addNode("test.add", "C");
        g.addNode("test.source", "D");
        g.setParam("D", "value", 10.0);
        g.connect({"A", "out"}, {"B", "in"});
        g.connect({"B", "out"}, {"C", "a"});
        g.connect({"D", "out"}, {"C", "b"});
        return g;
    }
    static float valueOf(const DataPtr& d) { return dataAs<Image>(d)->at(0, 0); }

private slots:
    void init() { resetCounts(); }

    void evaluatesValues() {
        Graph g = chain();
        ValueCache cache;
        Evaluator eval(g, cache);
        QCOMPARE(valueOf(eval.evaluate(PortRef{"C", "out"})), 1.0f * 2.0f + 10.0f);
    }

    void changingBRecomputesOnlyBAndC() {
        Graph g = chain();
        ValueCache cache;
        { Evaluator(g, cache).evaluate(PortRef{"C", "out"}); }
        QCOMPARE(computes("A"), 1);
        QCOMPARE(computes("B"), 1);
        QCOMPARE(computes("C"), 1);
        QCOMPARE(computes("D"), 1);
        g.setParam("B", "factor", 3.0);
        Evaluator eval(g, cache);
        QCOMPARE(valueOf(eval.evaluate(PortRef{"C", "out"})), 13.0f);
        QCOMPARE(computes("A"), 1);
        QCOMPARE(computes("B"), 2);
        QCOMPARE(computes("C"), 2);
        QCOMPARE(computes("D"), 1);
        // The runs say which nodes came from the cache.
        int cached = 0;
        for (const auto& r : eval.runs()) cached += r.cached;
        QCOMPARE(cached, 2);  // A and D
    }

    void changingNothingRecomputesNothing() {
        Graph g = chain();
        ValueCache cache;
        { Evaluator(g, cache).evaluate(PortRef{"C", "out"}); }
        Graph copy = g;  // an identical snapshot (what the editor evaluates after a no-op)
        copy.setPosition("B", {100, 200});  // moving a node changes no value
        Evaluator eval(copy, cache);
        QCOMPARE(valueOf(eval.evaluate(PortRef{"C", "out"})), 12.0f);
        for (const char* n : {"A", "B", "C", "D"}) QCOMPARE(computes(n), 1);
        QCOMPARE(eval.runs().size(), size_t(1));  // C is a hit: nothing upstream is even pulled
        QVERIFY(eval.runs()[0].cached);
    }

    void settingBackRestoresCachedValue() {
        Graph g = chain();
        ValueCache cache;
        { Evaluator(g, cache).evaluate(PortRef{"C", "out"}); }
        g.setParam("B", "factor", 5.0);
        { Evaluator(g, cache).evaluate(PortRef{"C", "out"}); }
        g.setParam("B", "factor", 2.0);  // back to the first value: both results are cached
        Evaluator eval(g, cache);
        QCOMPARE(valueOf(eval.evaluate(PortRef{"C", "out"})), 12.0f);
        QCOMPARE(computes("B"), 2);
        QCOMPARE(computes("C"), 2);
    }

    void rewiringChangesHash() {
        Graph g = chain();
        ValueCache cache;
        Evaluator e1(g, cache);
        const uint64_t before = e1.hash("C");
        g.connect({"A", "out"}, {"C", "b"});  // replaces D -> C.b
        Evaluator e2(g, cache);
        QVERIFY(e2.hash("C") != before);
        QCOMPARE(valueOf(e2.evaluate(PortRef{"C", "out"})), 3.0f);
        QCOMPARE(g.connections().size(), size_t(3));
    }

    void identicalNodesShareCache() {
        Graph g(registry);
        g.addNode("test.source", "s1");
        g.addNode("test.source", "s2");
        ValueCache cache;
        Evaluator eval(g, cache);
        QCOMPARE(eval.hash("s1"), eval.hash("s2"));  // the node id is not part of the recipe
        eval.evaluate("s1");
        eval.evaluate("s2");
        QCOMPARE(computes("s1") + computes("s2"), 1);
    }

    void diamondComputesSharedUpstreamOnce() {
        Graph g(registry);
        g.addNode("test.source", "s");
        g.addNode("test.scale", "l");
        g.addNode("test.scale", "r");
        g.setParam("r", "factor", 3.0);
        g.addNode("test.add", "sum");
        g.connect({"s", "out"}, {"l", "in"});
        g.connect({"s", "out"}, {"r", "in"});
        g.connect({"l", "out"}, {"sum", "a"});
        g.connect({"r", "out"}, {"sum", "b"});
        ValueCache cache(0);  // no cache at all: memoisation within one evaluation still holds
        Evaluator eval(g, cache);
        QCOMPARE(valueOf(eval.evaluate(PortRef{"sum", "out"})), 5.0f);
        QCOMPARE(computes("s"), 1);
    }

    void errorsAreValues() {
        Graph g(registry);
        g.addNode("test.fail", "bad");
        g.addNode("test.scale", "after");
        g.connect({"bad", "out"}, {"after", "in"});
        ValueCache cache;
        Evaluator eval(g, cache);
        NodeResult r = eval.evaluate("after");
        QVERIFY(!r.ok());
        QVERIFY2(r.error.find("node 'bad' (test.fail): deliberate failure") != std::string::npos,
                 r.error.c_str());
        QVERIFY(r.error.find("node 'after'") != std::string::npos);
        QCOMPARE(cache.stats().entries, size_t(0));  // failures are never cached
        QVERIFY_THROWS_EXCEPTION(Error, eval.evaluate(PortRef{"after", "out"}));
    }

    void missingRequiredInputIsAnError() {
        Graph g(registry);
        g.addNode("test.scale", "lonely");
        ValueCache cache;
        NodeResult r = Evaluator(g, cache).evaluate("lonely");
        QVERIFY(!r.ok());
        QVERIFY2(r.error.find("input 'in' is not connected") != std::string::npos, r.error.c_str());
    }

    void optionalInputMayBeUnconnected() {
        Graph g(registry);
        g.addNode("test.source", "s");
        g.addNode("test.add", "add");
        g.connect({"s", "out"}, {"add", "a"});
        ValueCache cache;
        QCOMPARE(valueOf(Evaluator(g, cache).evaluate(PortRef{"add", "out"})), 1.0f);
    }

    void cancellationKeepsStaleResultOutOfCache() {
        Graph g(registry);
        g.addNode("test.source", "src");
        g.addNode("test.slow", "slow");
        g.connect({"src", "out"}, {"slow", "in"});
        ValueCache cache;
        gSlowStarted = false;
        Evaluator probe(g, cache);
        const uint64_t staleKey = probe.hash("slow");
        bool doneCalled = false;
        auto job = std::make_unique<EvaluationJob>(
            g, std::vector<std::string>{"slow"}, cache, EvalCallbacks{},
            [&](const std::map<std::string, NodeResult>&) { doneCalled = true; });
        QTRY_VERIFY_WITH_TIMEOUT(gSlowStarted.load(), 5000);
        // The user edits the slow node while it computes: the editor cancels the stale job.
        g.setParam("slow", "add", 5.0);
        g.setParam("slow", "ms", 0ll);
        job->cancel();
        job->wait();
        QVERIFY(job->finished());
        QVERIFY(!doneCalled);
        QVERIFY(job->results().empty());
        QVERIFY(!cache.contains(staleKey));
        // The source finished before the cancel and is a valid (content-addressed) entry.
        QVERIFY(cache.contains(probe.hash("src")));
        // The new evaluation computes the new value.
        EvaluationJob fresh(g, {"slow"}, cache);
        fresh.wait();
        auto results = fresh.results();
        QVERIFY(results.at("slow").ok());
        QCOMPARE(dataAs<Image>(results.at("slow").outputs->ports.at("out"))->at(0, 0), 6.0f);
        QVERIFY(!cache.contains(staleKey));
    }

    void progressAndNodeEventsReported() {
        Graph g = chain();
        ValueCache cache;
        std::vector<std::string> finished;
        EvalCallbacks cb;
        cb.nodeFinished = [&](const NodeRun& r) { finished.push_back(r.node); };
        Evaluator eval(g, cache, {}, cb);
        eval.evaluate("C");
        // Upstream before downstream, each node once.
        QCOMPARE(finished.size(), size_t(4));
        QCOMPARE(finished.back(), std::string("C"));
        auto pos = [&](const std::string& n) {
            return std::find(finished.begin(), finished.end(), n) - finished.begin();
        };
        QVERIFY(pos("A") < pos("B"));
    }

    void lruEvictsWithinBudget() {
        Graph g(registry);
        g.addNode("test.source", "s");
        g.setParam("s", "size", 64ll);  // 16 KiB per value
        const size_t one = 64 * 64 * 4;
        ValueCache cache(3 * one + 3 * 1024);
        for (int i = 0; i < 10; ++i) {
            g.setParam("s", "value", double(i));
            Evaluator(g, cache).evaluate("s");
        }
        CacheStats s = cache.stats();
        QVERIFY(s.bytes <= s.budget);
        QCOMPARE(s.entries, size_t(3));
        QCOMPARE(s.evictions, uint64_t(7));
        // The most recent three survive; an older one recomputes.
        resetCounts();
        g.setParam("s", "value", 9.0);
        Evaluator(g, cache).evaluate("s");
        QCOMPARE(computes("s"), 0);
        g.setParam("s", "value", 0.0);
        Evaluator(g, cache).evaluate("s");
        QCOMPARE(computes("s"), 1);
    }

    void bitIdenticalAcrossThreadCounts() {
        Graph g(registry);
        g.addNode("test.noise", "n");
        g.settings().workingSize = 256;
        g.settings().seed = 42;
        auto run = [&](int threads) {
            setThreadCount(threads);
            ValueCache cache;
            return *dataAs<Image>(Evaluator(g, cache).evaluate(PortRef{"n", "out"}));
        };
        Image one = run(1), two = run(2), four = run(4);
        setThreadCount(2);
        QVERIFY(one == two);
        QVERIFY(one == four);
        // The seed matters: another graph seed gives another image.
        g.settings().seed = 43;
        QVERIFY(!(run(2) == one));
    }

    void settingsOnlyAffectNodesThatUseThem() {
        Graph g(registry);
        g.addNode("test.source", "plain");
        g.addNode("test.noise", "gen");
        ValueCache cache;
        Evaluator e1(g, cache);
        const uint64_t plain = e1.hash("plain"), gen = e1.hash("gen");
        g.settings().workingSize = 64;
        Evaluator e2(g, cache);
        QCOMPARE(e2.hash("plain"), plain);
        QVERIFY(e2.hash("gen") != gen);
    }
};

QTEST_GUILESS_MAIN(TestEngine)
#include "test_engine.moc"

// Background evaluation: the UI thread keeps answering while a node computes, a newer edit
// cancels the stale job, results and thumbnails arrive through the event loop, errors show.
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QtTest>

#include "editor_test_nodes.h"
#include "graph_scene.h"

using namespace mg;

namespace {
bool waitIdle(BackgroundEvaluator& e, int ms = 20000) {
    QElapsedTimer t;
    t.start();
    while (!e.isIdle() && t.elapsed() < ms) QTest::qWait(10);
    return e.isIdle();
}
}  // namespace

class TestEditorEvaluation : public QObject {
    Q_OBJECT
private slots:
    void slowCompute_eventLoopStaysResponsive_andEditCancelsStaleJob() {
        GraphModel model(test::editorTestRegistry());
        BackgroundEvaluator evaluator(&model);
        model.addNode("test.slow", {0, 0});
        evaluator.setViewed(PortRef{"slow", "out"});
        test::slowCompleted = 0;
        test::slowCancelled = 0;
        QTRY_VERIFY_WITH_TIMEOUT(evaluator.state("slow") == NodeState::Computing, 5000);

        // While it computes, a 10 ms timer keeps firing: the longest gap stays under 50 ms.
        QElapsedTimer clock;
        clock.start();
        qint64 last = 0, worstGap = 0;
        int ticks = 0;
        QTimer timer;
        timer.setInterval(10);
        connect(&timer, &QTimer::timeout, [&] {
            const qint64 now = clock.elapsed();
            worstGap = std::max(worstGap, now - last);
            last = now;
            ++ticks;
        });
        timer.start();
        QTest::qWait(600);
        timer.stop();
        QVERIFY2(worstGap < 50, qPrintable(QString("worst gap %1 ms").arg(worstGap)));
        QVERIFY(ticks >= 10);
        QVERIFY(!evaluator.isIdle());  // the measurement happened during the compute
        QCOMPARE(test::slowCompleted.load(), 0);

        // A parameter edit cancels the running job and starts a new one.
        const int cancelledJobs = evaluator.jobsCancelled();
        model.setParam("slow", "value", 7.0);
        model.setParam("slow", "seconds", 0.2);
        QVERIFY(evaluator.jobsCancelled() > cancelledJobs);
        QVERIFY(waitIdle(evaluator));
        QTRY_COMPARE(test::slowCancelled.load(), 1);  // the stale compute stopped early
        QCOMPARE(test::slowCompleted.load(), 1);      // only the fresh one ran to the end
        auto value = dataAs<Image>(evaluator.viewedValue());
        QVERIFY(value);
        QCOMPARE(value->at(0, 0), 7.0f);
        QCOMPARE(evaluator.state("slow"), NodeState::Cached);
        // Retired jobs are deleted once their thread has left.
        QTRY_COMPARE(evaluator.retiredJobCount(), 0);
    }

    void thumbnailsAppear_andErrorsShowOnTheNode() {
        GraphModel model(test::editorTestRegistry());
        BackgroundEvaluator evaluator(&model);
        GraphScene scene(&model, &evaluator);
        model.addNode("test.constant", {0, 0});
        model.addNode("test.sites", {0, 200});
        model.addNode("test.fail", {0, 400});
        model.addNode("test.add", {300, 0});
        model.connectPorts({"fail", "out"}, {"add", "a"});
        QSignalSpy thumbs(&evaluator, &BackgroundEvaluator::thumbnailReady);
        QVERIFY(waitIdle(evaluator));
        NodeItem* constant = scene.nodeItem("constant");
        QVERIFY(constant->hasThumbnail());
        // An 8×8 constant 0.5 under min..max normalisation shows as mid grey (gamma 2.2).
        QCOMPARE(constant->thumbnail().size(), QSize(8, 8));
        QCOMPARE(qRed(constant->thumbnail().pixel(3, 3)),
                 int(std::lround(std::pow(0.5, 1 / 2.2) * 255)));
        QVERIFY(scene.nodeItem("sites")->hasThumbnail());  // polylines drawn
        QCOMPARE(constant->evalState(), NodeState::Cached);
        QCOMPARE(scene.nodeItem("fail")->evalState(), NodeState::Error);
        QVERIFY(evaluator.errorOf("fail").contains("this node always fails"));
        QVERIFY(scene.nodeItem("fail")->toolTip().contains("this node always fails"));
        // Downstream of a failure: an error naming the origin.
        QCOMPARE(scene.nodeItem("add")->evalState(), NodeState::Error);
        QVERIFY(evaluator.errorOf("add").contains("fail"));
        QVERIFY(!scene.nodeItem("add")->hasThumbnail());

        // An edit updates the thumbnail; unchanged nodes come from the cache.
        const QImage old = constant->thumbnail();
        model.setParam("constant", "value", 2.0);
        QVERIFY(waitIdle(evaluator));
        QCOMPARE(constant->thumbnail().size(), QSize(8, 8));  // constant: still mid grey
        QVERIFY(evaluator.cache().stats().hits > 0);
        QVERIFY(thumbs.count() >= 3);
        // Thumbnails off: nothing but the viewed output is evaluated.
        evaluator.setThumbnailsEnabled(false);
        thumbs.clear();
        model.setParam("constant", "value", 3.0);
        QVERIFY(waitIdle(evaluator));
        QCOMPARE(thumbs.count(), 0);
    }

    void viewedOutput_reportsValueOrError() {
        GraphModel model(test::editorTestRegistry());
        BackgroundEvaluator evaluator(&model);
        model.addNode("test.constant", {0, 0});
        model.addNode("test.add", {300, 0});
        model.connectPorts({"constant", "out"}, {"add", "a"});
        model.setParam("add", "gain", 2.0);
        QSignalSpy ready(&evaluator, &BackgroundEvaluator::viewedResultReady);
        evaluator.setViewed(PortRef{"add", "out"});
        QVERIFY(waitIdle(evaluator));
        auto img = dataAs<Image>(evaluator.viewedValue());
        QVERIFY(img);
        QCOMPARE(img->at(2, 2), 1.0f);  // 2 × 0.5
        model.disconnectInputs({{"add", "a"}});
        QVERIFY(waitIdle(evaluator));
        QVERIFY(!evaluator.viewedValue());
        QVERIFY(evaluator.viewedError().contains("not connected"));
        QVERIFY(ready.count() >= 2);
        model.removeNodes({"add"});
        QVERIFY(waitIdle(evaluator));
        QVERIFY(evaluator.viewedError().contains("no node"));
    }
};

QTEST_MAIN(TestEditorEvaluation)
#include "test_editor_evaluation.moc"

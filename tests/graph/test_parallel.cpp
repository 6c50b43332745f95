// The thread pool: full coverage of ranges, nesting, exceptions, cancellation, thread counts.
#include <QtTest>
#include <atomic>
#include <chrono>
#include <set>
#include <thread>

#include "graph/parallel.h"

using namespace mg;

class TestParallel : public QObject {
    Q_OBJECT
private slots:
    void cleanup() { setThreadCount(2); }

    void coversEveryIndexOnce() {
        for (int threads : {1, 2, 3}) {
            setThreadCount(threads);
            std::vector<std::atomic<int>> hits(1003);
            parallelFor(0, 1003, 10, [&](int64_t a, int64_t b) {
                QVERIFY(b - a <= 10);
                for (int64_t i = a; i < b; ++i) hits[i]++;
            });
            for (auto& h : hits) QCOMPARE(h.load(), 1);
        }
    }

    void runsAreSharedOutWhenOneSideIsSlow() {
        // Each participant starts on its own run of chunks and takes the others' from the back
        // once it runs out: whichever thread is slow, every chunk runs exactly once, also with
        // fewer chunks than threads.
        const auto caller = std::this_thread::get_id();
        for (int threads : {2, 3, 5}) {
            setThreadCount(threads);
            for (bool callerSlow : {true, false}) {
                for (int chunks : {1, 2, 7, 64}) {
                    std::vector<std::atomic<int>> hits(static_cast<size_t>(chunks));
                    parallelFor(0, chunks, 1, [&](int64_t a, int64_t) {
                        if ((std::this_thread::get_id() == caller) == callerSlow)
                            std::this_thread::sleep_for(std::chrono::microseconds(300));
                        hits[size_t(a)]++;
                    });
                    for (auto& h : hits) QCOMPARE(h.load(), 1);
                }
            }
        }
    }

    void usesSeveralThreadsWhenAsked() {
        setThreadCount(2);
        std::mutex m;
        std::set<std::thread::id> ids;
        parallelFor(0, 64, 1, [&](int64_t, int64_t) {
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
            std::lock_guard lock(m);
            ids.insert(std::this_thread::get_id());
        });
        QCOMPARE(int(ids.size()), 2);
        setThreadCount(1);
        ids.clear();
        parallelFor(0, 64, 1, [&](int64_t, int64_t) {
            std::lock_guard lock(m);
            ids.insert(std::this_thread::get_id());
        });
        QCOMPARE(int(ids.size()), 1);
    }

    void nestedCallsRunSerially() {
        std::atomic<int> total{0};
        parallelFor(0, 8, 1, [&](int64_t, int64_t) {
            parallelFor(0, 100, 7, [&](int64_t a, int64_t b) { total += int(b - a); });
        });
        QCOMPARE(total.load(), 800);
    }

    void exceptionsPropagate() {
        QVERIFY_THROWS_EXCEPTION(std::runtime_error, parallelFor(0, 100, 1, [](int64_t a, int64_t) {
            if (a == 37) throw std::runtime_error("boom");
        }));
        // The pool is still usable afterwards.
        std::atomic<int> n{0};
        parallelFor(0, 10, 1, [&](int64_t, int64_t) { n++; });
        QCOMPARE(n.load(), 10);
    }

    void cancellationStopsEarly() {
        CancelToken token;
        std::atomic<int> ran{0};
        QVERIFY_THROWS_EXCEPTION(Cancelled, parallelFor(0, 1000, 1, [&](int64_t, int64_t) {
            if (++ran == 5) token.cancel();
        }, &token));
        QVERIFY(ran.load() < 1000);
    }

    void tilesCoverTheImage() {
        std::vector<std::atomic<int>> hits(37 * 23);
        parallelForTiles(37, 23, 8, [&](int x0, int y0, int x1, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) hits[y * 37 + x]++;
        });
        for (auto& h : hits) QCOMPARE(h.load(), 1);
    }

    void concurrentCallersDoNotDeadlock() {
        std::atomic<int> total{0};
        std::thread other([&] {
            for (int k = 0; k < 50; ++k) parallelFor(0, 64, 4, [&](int64_t a, int64_t b) { total += int(b - a); });
        });
        for (int k = 0; k < 50; ++k) parallelFor(0, 64, 4, [&](int64_t a, int64_t b) { total += int(b - a); });
        other.join();
        QCOMPARE(total.load(), 2 * 50 * 64);
    }
};

QTEST_GUILESS_MAIN(TestParallel)
#include "test_parallel.moc"

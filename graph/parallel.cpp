#include "parallel.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace mg {
namespace {

thread_local bool tInsideParallel = false;

// How long a thread stays awake for the next event before it blocks: waking a sleeping thread
// costs 5–15 µs on the target VMs, as much as many whole jobs (sub-passes, row bands) take.
constexpr std::chrono::microseconds kSpinTime{50};

inline void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    asm volatile("yield");
#endif
}

// Spins until done() or kSpinTime has passed; returns done().
template <typename Done>
bool spinUntil(Done done) {
    const auto until = std::chrono::steady_clock::now() + kSpinTime;
    for (;;) {
        for (int i = 0; i < 16; ++i) {
            if (done()) return true;
            cpuRelax();
        }
        if (std::chrono::steady_clock::now() >= until) return done();
    }
}

struct Job {
    const std::function<void(int64_t, int64_t)>* body;
    const CancelToken* cancel;
    int64_t begin, end, grain, chunkCount;
    std::atomic<int64_t> nextChunk{0};
    std::atomic<int64_t> chunksDone{0};
    int maxHelpers;  // how many pool workers may join (threadCount - 1 at submit time)
    std::atomic<int> helpers{0};
    std::mutex errorMutex;
    std::exception_ptr error;
    std::mutex doneMutex;
    std::condition_variable doneCv;

    // Runs chunks until none are left; returns when this thread can claim no more.
    void work() {
        for (;;) {
            int64_t c = nextChunk.fetch_add(1);
            if (c >= chunkCount) return;
            bool skip = false;
            {
                std::lock_guard lock(errorMutex);
                skip = error != nullptr;
            }
            if (!skip && cancel && cancel->isCancelled()) {
                std::lock_guard lock(errorMutex);
                if (!error) error = std::make_exception_ptr(Cancelled());
                skip = true;
            }
            if (!skip) {
                int64_t a = begin + c * grain;
                int64_t b = std::min(end, a + grain);
                try {
                    (*body)(a, b);
                } catch (...) {
                    std::lock_guard lock(errorMutex);
                    if (!error) error = std::current_exception();
                }
            }
            if (chunksDone.fetch_add(1) + 1 == chunkCount) {
                std::lock_guard lock(doneMutex);
                doneCv.notify_all();
            }
        }
    }
};

class ThreadPool {
public:
    static ThreadPool& instance() {
        static ThreadPool pool;
        return pool;
    }

    void setThreadCount(int n) {
        n = std::max(1, n);
        std::lock_guard lock(mutex_);
        threadCount_ = n;
        while (int(workers_.size()) < n - 1) workers_.emplace_back([this] { workerLoop(); });
    }
    int threadCount() const { return threadCount_.load(); }

    void run(const std::shared_ptr<Job>& job) {
        {
            std::lock_guard lock(mutex_);
            job->maxHelpers = threadCount_ - 1;
            if (job->maxHelpers > 0) {
                queue_.push_back(job);
                queued_.fetch_add(1, std::memory_order_relaxed);
            }
        }
        cv_.notify_all();
        tInsideParallel = true;
        job->work();
        tInsideParallel = false;
        // The helpers usually finish within microseconds: wait for them awake first.
        if (spinUntil([&] { return job->chunksDone.load() == job->chunkCount; })) return;
        std::unique_lock lock(job->doneMutex);
        job->doneCv.wait(lock, [&] { return job->chunksDone.load() == job->chunkCount; });
    }

    ~ThreadPool() {
        {
            std::lock_guard lock(mutex_);
            stopping_ = true;
        }
        cv_.notify_all();
        for (auto& t : workers_) t.join();
    }

private:
    ThreadPool() { setThreadCount(int(std::max(1u, std::thread::hardware_concurrency()))); }

    void workerLoop() {
        tInsideParallel = true;
        std::unique_lock lock(mutex_);
        for (;;) {
            if (!stopping_ && queue_.empty()) {
                // Jobs come in bursts (one per sub-pass, stage or row band): stay awake for
                // the next one a little before sleeping.
                lock.unlock();
                spinUntil([&] { return queued_.load(std::memory_order_relaxed) != 0; });
                lock.lock();
            }
            cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
            if (stopping_) return;
            std::shared_ptr<Job> job = queue_.front();
            // A job admits at most maxHelpers pool threads, which is how --threads is honoured
            // even though the pool may hold more workers from an earlier, larger setting.
            const int helper = job->helpers.fetch_add(1) + 1;
            const bool exhausted = job->nextChunk.load() >= job->chunkCount;
            if (helper >= job->maxHelpers || exhausted) {
                queue_.pop_front();
                queued_.fetch_sub(1, std::memory_order_relaxed);
            }
            if (helper > job->maxHelpers || exhausted) continue;
            lock.unlock();
            job->work();
            lock.lock();
        }
    }

    std::mutex mutex_;
    std::condition_variable cv_;
    std::deque<std::shared_ptr<Job>> queue_;
    std::atomic<int> queued_{0};  // queue_.size(), readable without the mutex (spinning)
    std::vector<std::thread> workers_;
    std::atomic<int> threadCount_{1};
    bool stopping_ = false;
};

}  // namespace

void setThreadCount(int n) { ThreadPool::instance().setThreadCount(n); }
int threadCount() { return ThreadPool::instance().threadCount(); }

void parallelFor(int64_t begin, int64_t end, int64_t grain,
                 const std::function<void(int64_t, int64_t)>& body, const CancelToken* cancel) {
    if (end <= begin) return;
    grain = std::max<int64_t>(1, grain);
    const int64_t chunkCount = (end - begin + grain - 1) / grain;
    if (tInsideParallel || chunkCount == 1 || threadCount() == 1) {
        for (int64_t a = begin; a < end; a += grain) {
            if (cancel) cancel->checkCancelled();
            body(a, std::min(end, a + grain));
        }
        return;
    }
    auto job = std::make_shared<Job>();
    job->body = &body;
    job->cancel = cancel;
    job->begin = begin;
    job->end = end;
    job->grain = grain;
    job->chunkCount = chunkCount;
    ThreadPool::instance().run(job);
    if (job->error) std::rethrow_exception(job->error);
}

void parallelForTiles(int width, int height, int tileSize,
                      const std::function<void(int, int, int, int)>& body,
                      const CancelToken* cancel) {
    tileSize = std::max(1, tileSize);
    const int tilesX = (width + tileSize - 1) / tileSize;
    const int tilesY = (height + tileSize - 1) / tileSize;
    parallelFor(
        0, int64_t(tilesX) * tilesY, 1,
        [&](int64_t a, int64_t b) {
            for (int64_t t = a; t < b; ++t) {
                int x0 = int(t % tilesX) * tileSize, y0 = int(t / tilesX) * tileSize;
                body(x0, y0, std::min(width, x0 + tileSize), std::min(height, y0 + tileSize));
            }
        },
        cancel);
}

}  // namespace mg

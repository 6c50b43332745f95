#include "parallel.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "error.h"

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

// The chunks of a job are split into one contiguous run per participant (the calling thread
// is participant 0, helpers are numbered as they join). A participant works through its own
// run from the front, then takes chunks from the back of the others' runs. Consecutive jobs
// over the same range (the passes of an algorithm) so give each thread mostly the rows it
// wrote in the previous pass, still in its own cache: with chunks handed out first come,
// first served, half of every pass's input came from the other core's cache.
class ChunkRun {
public:
    void assign(int64_t first, int64_t last) { range_.store(pack(first, last)); }
    // The next chunk from the front (the owner) or the back (a helper that ran out), or −1.
    int64_t takeFront() { return take(true); }
    int64_t takeBack() { return take(false); }
    bool empty() const {
        const uint64_t r = range_.load(std::memory_order_relaxed);
        return int64_t(r >> 32) >= int64_t(uint32_t(r));
    }

private:
    static uint64_t pack(int64_t first, int64_t last) {
        return uint64_t(first) << 32 | uint64_t(uint32_t(last));
    }
    int64_t take(bool front) {
        uint64_t r = range_.load(std::memory_order_relaxed);
        for (;;) {
            const int64_t first = int64_t(r >> 32), last = int64_t(uint32_t(r));
            if (first >= last) return -1;
            const uint64_t next = front ? pack(first + 1, last) : pack(first, last - 1);
            if (range_.compare_exchange_weak(r, next)) return front ? first : last - 1;
        }
    }
    // [first, last) packed in one word so both ends move atomically; one run per cache line.
    alignas(64) std::atomic<uint64_t> range_{0};
};

struct Job {
    const std::function<void(int64_t, int64_t)>* body;
    const CancelToken* cancel;
    int64_t begin, end, grain, chunkCount;
    std::vector<ChunkRun> runs;  // one per participant
    alignas(64) std::atomic<int64_t> chunksDone{0};
    int maxHelpers;  // how many pool workers may join (threadCount - 1 at submit time)
    std::atomic<int> helpers{0};
    std::atomic<bool> failed{false};  // error is set: skip the remaining chunks
    std::mutex errorMutex;
    std::exception_ptr error;
    std::mutex doneMutex;
    std::condition_variable doneCv;

    void splitRuns(int participants) {
        runs = std::vector<ChunkRun>(size_t(participants));
        for (int p = 0; p < participants; ++p)
            runs[size_t(p)].assign(chunkCount * p / participants,
                                   chunkCount * (p + 1) / participants);
    }
    bool allTaken() const {
        return std::all_of(runs.begin(), runs.end(), [](const ChunkRun& r) { return r.empty(); });
    }

    // Runs chunks until none are left; returns when this thread can claim no more.
    void work(int participant) {
        const int n = int(runs.size());
        for (;;) {
            int64_t c = runs[size_t(participant)].takeFront();
            for (int k = 1; c < 0 && k < n; ++k) c = runs[size_t((participant + k) % n)].takeBack();
            if (c < 0) return;
            runChunk(c);
        }
    }

    void runChunk(int64_t c) {
        bool skip = failed.load(std::memory_order_relaxed);
        if (!skip && cancel && cancel->isCancelled()) {
            std::lock_guard lock(errorMutex);
            if (!error) error = std::make_exception_ptr(Cancelled());
            failed = true;
            skip = true;
        }
        if (!skip) {
            const int64_t a = begin + c * grain;
            const int64_t b = std::min(end, a + grain);
            try {
                (*body)(a, b);
            } catch (...) {
                std::lock_guard lock(errorMutex);
                if (!error) error = std::current_exception();
                failed = true;
            }
        }
        if (chunksDone.fetch_add(1) + 1 == chunkCount) {
            std::lock_guard lock(doneMutex);
            doneCv.notify_all();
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
            job->splitRuns(job->maxHelpers + 1);
            if (job->maxHelpers > 0) {
                queue_.push_back(job);
                queued_.fetch_add(1, std::memory_order_relaxed);
            }
        }
        cv_.notify_all();
        tInsideParallel = true;
        job->work(0);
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
            const bool exhausted = job->allTaken();
            if (helper >= job->maxHelpers || exhausted) {
                queue_.pop_front();
                queued_.fetch_sub(1, std::memory_order_relaxed);
            }
            if (helper > job->maxHelpers || exhausted) continue;
            lock.unlock();
            job->work(helper);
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
    if (chunkCount > std::numeric_limits<int32_t>::max())
        throw Error("parallelFor: " + std::to_string(chunkCount) +
                    " chunks (more than 2^31 - 1); use a larger grain");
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

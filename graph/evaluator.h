#pragma once
// Pull evaluation with hash-then-compute caching (after Gaffer). Asking for an output first
// computes the node's recipe hash from (type, version, parameters, used graph settings,
// upstream hashes); an unchanged hash is served from the ValueCache without computing.
// Errors are values: a failed node yields a NodeResult with a message naming the node, and
// nodes downstream of it fail with a message pointing at it. Cancelled or failed computes
// never enter the cache.
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cache.h"
#include "hash.h"
#include "graph.h"

namespace mg {

struct NodeResult {
    NodeOutputsPtr outputs;  // null on error
    std::string error;       // message, naming the node where it arose
    bool ok() const { return outputs != nullptr; }
};

// What happened to one node during an evaluation (the CLI report, the editor status bar).
struct NodeRun {
    std::string node;
    std::string type;
    double ms = 0.0;      // compute wall time (0 when cached)
    bool cached = false;  // served from the cache
    std::string error;
};

struct EvalCallbacks {
    std::function<void(const std::string& node, float fraction)> progress;
    std::function<void(const NodeRun&)> nodeFinished;
    // Called just before a node computes (not for cached nodes); on the evaluating thread.
    std::function<void(const std::string& node, const std::string& type)> nodeStarted;
};

class Evaluator {
public:
    // `graph` must outlive the evaluator (evaluate a snapshot when the graph may change).
    Evaluator(const Graph& graph, ValueCache& cache, CancelToken cancel = {},
              EvalCallbacks callbacks = {});

    uint64_t hash(const std::string& nodeId);
    NodeResult evaluate(const std::string& nodeId);
    // The value on one output port; throws mg::Error (or Cancelled) on failure.
    DataPtr evaluate(const PortRef& output);

    const std::vector<NodeRun>& runs() const { return runs_; }

private:
    void hashFile(Hasher& h, const std::string& path);

    const Graph& graph_;
    ValueCache& cache_;
    CancelToken cancel_;
    EvalCallbacks callbacks_;
    std::map<std::string, uint64_t> hashes_;      // memo for this evaluation
    std::map<std::string, NodeResult> results_;   // memo for this evaluation
    std::vector<NodeRun> runs_;
};

// Runs an evaluation of some targets on a worker thread over a snapshot of the graph.
// The editor starts one per edit and cancels the previous one; the UI thread never waits.
class EvaluationJob {
public:
    using DoneFn = std::function<void(const std::map<std::string, NodeResult>&)>;
    EvaluationJob(Graph snapshot, std::vector<std::string> targets, ValueCache& cache,
                  EvalCallbacks callbacks = {}, DoneFn done = {});
    ~EvaluationJob();  // cancels and joins
    EvaluationJob(const EvaluationJob&) = delete;
    EvaluationJob& operator=(const EvaluationJob&) = delete;

    void cancel() { cancel_.cancel(); }
    bool isCancelled() const { return cancel_.isCancelled(); }
    void wait();
    bool finished() const;
    // Valid after finished(): the results of the targets (absent for cancelled ones).
    std::map<std::string, NodeResult> results() const;
    std::vector<NodeRun> runs() const;

private:
    Graph graph_;
    std::vector<std::string> targets_;
    CancelToken cancel_;
    mutable std::mutex mutex_;
    std::map<std::string, NodeResult> results_;
    std::vector<NodeRun> runs_;
    bool finished_ = false;
    std::thread thread_;
};

}  // namespace mg

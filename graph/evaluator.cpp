#include "evaluator.h"

#include <filesystem>

#include "hash.h"

namespace mg {

Evaluator::Evaluator(const Graph& graph, ValueCache& cache, CancelToken cancel,
                     EvalCallbacks callbacks)
    : graph_(graph), cache_(cache), cancel_(std::move(cancel)), callbacks_(std::move(callbacks)) {}

void Evaluator::hashFile(Hasher& h, const std::string& path) {
    // A file parameter's value is its name; its content may change on disk between
    // evaluations. Size and modification time stand in for the content (cheap, like make).
    std::error_code ec;
    auto size = std::filesystem::file_size(path, ec);
    h.add(ec ? -1ll : (long long)size);
    auto time = std::filesystem::last_write_time(path, ec);
    h.add(ec ? 0ll : (long long)time.time_since_epoch().count());
}

uint64_t Evaluator::hash(const std::string& id) {
    if (auto it = hashes_.find(id); it != hashes_.end()) return it->second;
    const NodeInstance& n = graph_.node(id);
    const NodeDef& def = graph_.defOf(id);
    Hasher h;
    h.add(def.type).add(def.version);
    for (const auto& spec : def.params) {
        const ParamValue& v = n.params.at(spec.name);
        h.add(spec.name).add(uint64_t(v.index()));
        std::visit(
            [&](const auto& x) {
                using T = std::decay_t<decltype(x)>;
                if constexpr (std::is_same_v<T, std::string>) {
                    h.add(x);
                } else if constexpr (std::is_same_v<T, glm::dvec2>) {
                    h.add(x.x).add(x.y);
                } else if constexpr (std::is_same_v<T, glm::dvec4>) {
                    h.add(x.x).add(x.y).add(x.z).add(x.w);
                } else {
                    h.add(x);
                }
            },
            v);
        if (spec.type == ParamType::File)
            hashFile(h, graph_.settings().resolvePath(std::get<std::string>(v)));
    }
    if (def.uses & UsesWorkingSize) h.add("size").add(graph_.settings().workingSize);
    if (def.uses & UsesSeed) h.add("seed").add(graph_.settings().seed);
    for (const auto& in : def.inputs) {
        h.add(in.name);
        if (auto src = graph_.sourceOf({id, in.name}))
            h.add(hash(src->node)).add(src->port);
        else
            h.add("unconnected");
    }
    uint64_t value = h.value();
    hashes_[id] = value;
    return value;
}

NodeResult Evaluator::evaluate(const std::string& id) {
    if (auto it = results_.find(id); it != results_.end()) return it->second;
    cancel_.checkCancelled();
    const NodeInstance& n = graph_.node(id);
    const NodeDef& def = graph_.defOf(id);
    const std::string who = "node '" + id + "' (" + def.type + ")";
    NodeRun run{id, def.type, 0.0, false, {}};
    auto finish = [&](NodeResult r) {
        run.error = r.error;
        runs_.push_back(run);
        if (callbacks_.nodeFinished) callbacks_.nodeFinished(run);
        results_[id] = r;
        return r;
    };

    const uint64_t key = hash(id);
    if (NodeOutputsPtr cached = cache_.find(key)) {
        run.cached = true;
        return finish({cached, {}});
    }

    // Pull the inputs first; an upstream failure is reported here, pointing at its origin.
    std::map<std::string, DataPtr> inputs;
    for (const auto& in : def.inputs) {
        auto src = graph_.sourceOf({id, in.name});
        if (!src) {
            if (!in.optional) return finish({nullptr, who + ": input '" + in.name + "' is not connected"});
            continue;
        }
        NodeResult up = evaluate(src->node);
        if (!up.ok())
            return finish({nullptr, who + ": input '" + in.name + "' failed: " + up.error});
        auto value = up.outputs->ports.find(src->port);
        if (value == up.outputs->ports.end())
            return finish({nullptr, who + ": upstream " + src->str() + " produced no value"});
        inputs[in.name] = value->second;
    }

    ProgressFn progress;
    if (callbacks_.progress) progress = [this, id](float f) { callbacks_.progress(id, f); };
    ComputeContext ctx(def, id, n.params, std::move(inputs), graph_.settings(), cancel_, progress);
    if (callbacks_.nodeStarted) callbacks_.nodeStarted(id, def.type);
    const auto t0 = std::chrono::steady_clock::now();
    try {
        def.compute(ctx);
        cancel_.checkCancelled();  // a compute that ignored the token must not publish
    } catch (const Cancelled&) {
        throw;  // nothing is cached; the caller sees the cancellation
    } catch (const std::exception& e) {
        run.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        return finish({nullptr, who + ": " + e.what()});
    }
    run.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    auto outputs = std::make_shared<NodeOutputs>();
    outputs->ports = ctx.outputs();
    for (const auto& out : def.outputs)
        if (!outputs->ports.count(out.name))
            return finish({nullptr, who + ": produced no value for output '" + out.name + "'"});
    cache_.insert(key, outputs);
    return finish({outputs, {}});
}

DataPtr Evaluator::evaluate(const PortRef& output) {
    const NodeDef& def = graph_.defOf(output.node);
    if (!def.output(output.port))
        throw Error("node '" + output.node + "' (" + def.type + ") has no output '" + output.port + "'");
    NodeResult r = evaluate(output.node);
    if (!r.ok()) throw Error(r.error);
    return r.outputs->ports.at(output.port);
}

EvaluationJob::EvaluationJob(Graph snapshot, std::vector<std::string> targets, ValueCache& cache,
                             EvalCallbacks callbacks, DoneFn done)
    : graph_(std::move(snapshot)), targets_(std::move(targets)) {
    thread_ = std::thread([this, &cache, callbacks = std::move(callbacks), done = std::move(done)] {
        Evaluator eval(graph_, cache, cancel_, callbacks);
        std::map<std::string, NodeResult> results;
        try {
            for (const auto& t : targets_) results[t] = eval.evaluate(t);
        } catch (const Cancelled&) {
        } catch (const std::exception& e) {
            // A target that is not in the graph (the snapshot was taken after a delete).
            for (const auto& t : targets_)
                if (!results.count(t)) results[t] = NodeResult{nullptr, e.what()};
        }
        {
            std::lock_guard lock(mutex_);
            results_ = results;
            runs_ = eval.runs();
            finished_ = true;
        }
        if (done && !cancel_.isCancelled()) done(results);
    });
}

EvaluationJob::~EvaluationJob() {
    cancel_.cancel();
    wait();
}

void EvaluationJob::wait() {
    if (thread_.joinable()) thread_.join();
}

bool EvaluationJob::finished() const {
    std::lock_guard lock(mutex_);
    return finished_;
}

std::map<std::string, NodeResult> EvaluationJob::results() const {
    std::lock_guard lock(mutex_);
    return results_;
}

std::vector<NodeRun> EvaluationJob::runs() const {
    std::lock_guard lock(mutex_);
    return runs_;
}

}  // namespace mg

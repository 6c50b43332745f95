#include "background_evaluator.h"

#include <QMetaObject>
#include <set>

#include "data_preview.h"

namespace mg {

namespace {

bool hasPreview(PortType t) {
    return t == PortType::Image || t == PortType::SiteSet || t == PortType::CoordMap;
}

// The first output of a node that has a picture, or empty.
std::string previewPort(const NodeDef& def) {
    for (const auto& out : def.outputs)
        if (hasPreview(out.type)) return out.name;
    return {};
}

}  // namespace

// Per-job state shared with the worker thread.
struct JobShared {
    std::mutex mutex;
    std::map<std::string, float> progress;  // nodes that reported progress and have not finished
    std::atomic<bool> inDone{false};        // the done callback is still building thumbnails
};

BackgroundEvaluator::BackgroundEvaluator(GraphModel* model, QObject* parent)
    : QObject(parent), model_(model) {
    connect(model_, &GraphModel::changed, this, [this](bool affectsResults) {
        if (affectsResults) schedule();
    });
    connect(model_, &GraphModel::graphReset, this, [this] {
        states_.clear();
        errors_.clear();
        schedule();
    });
    progressTimer_.setInterval(50);
    connect(&progressTimer_, &QTimer::timeout, this, &BackgroundEvaluator::pollProgress);
    reapTimer_.setInterval(100);
    connect(&reapTimer_, &QTimer::timeout, this, &BackgroundEvaluator::reapRetired);
}

BackgroundEvaluator::~BackgroundEvaluator() {
    // Shutdown: the only place that waits for workers.
    if (job_) job_->cancel();
    for (auto& r : retired_) r.job->cancel();
    job_.reset();
    retired_.clear();
}

void BackgroundEvaluator::setViewed(const std::optional<PortRef>& port) {
    if (viewed_ == port) return;
    viewed_ = port;
    viewedValue_.reset();
    viewedError_.clear();
    emit viewedResultReady();
    schedule();
}

void BackgroundEvaluator::setThumbnailsEnabled(bool on) {
    if (thumbnails_ == on) return;
    thumbnails_ = on;
    schedule();
}

void BackgroundEvaluator::schedule() {
    // Stale work stops now; the new job starts once this event-loop turn's edits are done.
    retireCurrent();
    if (restartPending_) return;
    restartPending_ = true;
    QMetaObject::invokeMethod(this, &BackgroundEvaluator::start, Qt::QueuedConnection);
}

void BackgroundEvaluator::retireCurrent() {
    if (!job_) return;
    job_->cancel();
    ++jobsCancelled_;
    retired_.push_back({std::move(job_), std::move(jobShared_)});
    reapTimer_.start();
    progressTimer_.stop();
    for (auto it = states_.begin(); it != states_.end(); ++it)
        if (it.value() == NodeState::Computing || it.value() == NodeState::Pending) {
            it.value() = NodeState::Unknown;
            emit nodeStateChanged(it.key());
        }
    progress_.clear();
}

void BackgroundEvaluator::start() {
    restartPending_ = false;
    retireCurrent();
    ++generation_;
    clock_.start();
    emit evaluationStarted();
    startPhase(Phase::Viewed);
}

std::vector<std::string> BackgroundEvaluator::thumbnailTargets(const Graph& g) const {
    std::vector<std::string> targets;
    if (!thumbnails_) return targets;
    for (const auto& n : g.nodes()) {
        const NodeDef* def = g.registry().find(n.type);
        if (!def || previewPort(*def).empty()) continue;
        if (viewed_ && viewed_->node == n.id) continue;  // done in the first phase
        targets.push_back(n.id);
    }
    return targets;
}

void BackgroundEvaluator::startPhase(Phase phase) {
    phase_ = phase;
    const Graph& graph = model_->graph();
    std::vector<std::string> targets;
    if (phase == Phase::Viewed) {
        if (viewed_ && graph.hasNode(viewed_->node)) targets.push_back(viewed_->node);
        if (viewed_ && !graph.hasNode(viewed_->node)) {
            viewedValue_.reset();
            viewedError_ = tr("no node '%1' in the graph").arg(GraphModel::q(viewed_->node));
            emit viewedResultReady();
        }
    } else {
        targets = thumbnailTargets(graph);
    }
    if (targets.empty()) {
        if (phase == Phase::Viewed) return startPhase(Phase::Thumbnails);
        lastMs_ = clock_.nsecsElapsed() / 1e6;
        emit idle();
        return;
    }

    // Mark what will compute: hashing is cheap (no compute), the cache says what is ready.
    {
        Evaluator hasher(graph, cache_);
        std::set<std::string> seen;
        std::vector<std::string> stack = targets;
        while (!stack.empty()) {
            const std::string id = stack.back();
            stack.pop_back();
            if (!seen.insert(id).second || !graph.hasNode(id)) continue;
            try {
                const bool ready = cache_.contains(hasher.hash(id));
                setState(id, ready ? NodeState::Cached : NodeState::Pending);
            } catch (const std::exception&) {
            }
            for (const auto& in : graph.defOf(id).inputs)
                if (auto src = graph.sourceOf({id, in.name})) stack.push_back(src->node);
        }
    }

    std::map<std::string, std::string> previewPorts;  // node -> output shown in its thumbnail
    for (const auto& id : targets)
        if (graph.hasNode(id)) previewPorts[id] = previewPort(graph.defOf(id));

    const int generation = generation_;
    auto shared = std::make_shared<JobShared>();
    EvalCallbacks callbacks;
    callbacks.progress = [shared](const std::string& node, float fraction) {
        std::lock_guard lock(shared->mutex);
        shared->progress[node] = fraction;
    };
    callbacks.nodeFinished = [this, shared, generation](const NodeRun& run) {
        {
            std::lock_guard lock(shared->mutex);
            shared->progress.erase(run.node);
        }
        QMetaObject::invokeMethod(
            this, [this, generation, run] { onNodeFinished(generation, run); },
            Qt::QueuedConnection);
    };
    const int size = thumbnailSize_;
    auto done = [this, shared, generation, phase, previewPorts,
                 size](const std::map<std::string, NodeResult>& results) {
        shared->inDone = true;
        // Thumbnails are made here, on the worker, so the UI only blits them.
        std::map<std::string, QImage> thumbnails;
        for (const auto& [node, result] : results) {
            if (!result.ok()) continue;
            auto port = previewPorts.find(node);
            if (port == previewPorts.end() || port->second.empty()) continue;
            auto value = result.outputs->ports.find(port->second);
            if (value != result.outputs->ports.end())
                thumbnails[node] = thumbnailOf(value->second, size);
        }
        QMetaObject::invokeMethod(
            this,
            [this, generation, phase, results, thumbnails = std::move(thumbnails)] {
                onPhaseDone(generation, phase, results, thumbnails);
            },
            Qt::QueuedConnection);
        shared->inDone = false;
    };
    job_ = std::make_unique<EvaluationJob>(graph, targets, cache_, std::move(callbacks),
                                           std::move(done));
    ++jobsStarted_;
    jobShared_ = shared;
    progressTimer_.start();
}

void BackgroundEvaluator::setState(const std::string& node, NodeState s, const QString& error) {
    const QString id = GraphModel::q(node);
    const bool changed = states_.value(id, NodeState::Unknown) != s || errors_.value(id) != error;
    states_[id] = s;
    if (error.isEmpty())
        errors_.remove(id);
    else
        errors_[id] = error;
    if (changed) emit nodeStateChanged(id);
}

void BackgroundEvaluator::onNodeFinished(int generation, const NodeRun& run) {
    if (generation != generation_) return;
    progress_.erase(run.node);
    if (!run.error.empty())
        setState(run.node, NodeState::Error, QString::fromStdString(run.error));
    else
        setState(run.node, NodeState::Cached);
}

void BackgroundEvaluator::onPhaseDone(int generation, Phase phase,
                                      std::map<std::string, NodeResult> results,
                                      std::map<std::string, QImage> thumbnails) {
    if (generation != generation_ || !job_) return;
    // The worker is leaving; delete it from the reaper, never join here.
    retired_.push_back({std::move(job_), std::move(jobShared_)});
    reapTimer_.start();
    progressTimer_.stop();
    progress_.clear();
    for (const auto& [node, result] : results)
        setState(node, result.ok() ? NodeState::Cached : NodeState::Error,
                 QString::fromStdString(result.error));
    for (const auto& [node, image] : thumbnails) emit thumbnailReady(GraphModel::q(node), image);
    if (phase == Phase::Viewed && viewed_) {
        viewedValue_.reset();
        viewedError_.clear();
        auto it = results.find(viewed_->node);
        if (it != results.end()) {
            if (!it->second.ok()) {
                viewedError_ = QString::fromStdString(it->second.error);
            } else if (auto port = it->second.outputs->ports.find(viewed_->port);
                       port != it->second.outputs->ports.end()) {
                viewedValue_ = port->second;
            } else {
                viewedError_ = tr("node '%1' has no output '%2'")
                                   .arg(GraphModel::q(viewed_->node), GraphModel::q(viewed_->port));
            }
        }
        emit viewedResultReady();
    }
    if (phase == Phase::Viewed) {
        startPhase(Phase::Thumbnails);
    } else {
        lastMs_ = clock_.nsecsElapsed() / 1e6;
        emit idle();
    }
}

void BackgroundEvaluator::pollProgress() {
    if (!jobShared_) return;
    std::map<std::string, float> now;
    {
        std::lock_guard lock(jobShared_->mutex);
        now = jobShared_->progress;
    }
    for (const auto& [node, fraction] : now) {
        progress_[node] = fraction;
        setState(node, NodeState::Computing);
        emit nodeProgress(GraphModel::q(node), fraction);
    }
}

void BackgroundEvaluator::reapRetired() {
    std::erase_if(retired_, [](const Retired& r) {
        // Past its work and out of the done callback: joining the thread is immediate.
        return r.job->finished() && !r.shared->inDone;
    });
    if (retired_.empty()) reapTimer_.stop();
}

QString BackgroundEvaluator::computingText() const {
    QStringList parts;
    for (const auto& [node, fraction] : progress_)
        parts << QStringLiteral("%1 (%2%)").arg(GraphModel::q(node)).arg(int(fraction * 100));
    if (parts.isEmpty() && job_) {
        for (auto it = states_.begin(); it != states_.end(); ++it)
            if (it.value() == NodeState::Pending) parts << it.key();
        if (parts.size() > 4) parts = parts.mid(0, 4) << QStringLiteral("…");
    }
    return parts.join(", ");
}

}  // namespace mg

#pragma once
// BackgroundEvaluator: keeps what the user sees up to date without ever blocking the UI.
// It owns the session's ValueCache. On every model change it cancels the running
// mg::EvaluationJob and starts a new one over a snapshot (a copy) of the graph: first the
// viewed output, then the nodes that show thumbnails. Workers report back through queued
// calls; a cancelled job is retired and deleted once its thread has noticed, so the UI thread
// never joins a computing thread (only the destructor, at shutdown, waits).
#include <QElapsedTimer>
#include <QHash>
#include <QImage>
#include <QObject>
#include <QTimer>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "graph/evaluator.h"
#include "graph_model.h"

namespace mg {

struct JobShared;
enum class NodeState { Unknown, Pending, Computing, Cached, Error };

class BackgroundEvaluator : public QObject {
    Q_OBJECT
public:
    explicit BackgroundEvaluator(GraphModel* model, QObject* parent = nullptr);
    ~BackgroundEvaluator() override;  // cancels and joins every job (shutdown only)

    ValueCache& cache() { return cache_; }
    // The output shown in the 2D view (evaluated first), or none.
    void setViewed(const std::optional<PortRef>& port);
    const std::optional<PortRef>& viewed() const { return viewed_; }
    void setThumbnailsEnabled(bool on);
    bool thumbnailsEnabled() const { return thumbnails_; }
    int thumbnailSize() const { return thumbnailSize_; }

    // Nothing scheduled, nothing running.
    bool isIdle() const { return !job_ && !restartPending_; }
    NodeState state(const QString& node) const { return states_.value(node, NodeState::Unknown); }
    QString errorOf(const QString& node) const { return errors_.value(node); }
    // The most recent value of the viewed port (null before the first result or on error).
    DataPtr viewedValue() const { return viewedValue_; }
    QString viewedError() const { return viewedError_; }
    double lastEvaluationMs() const { return lastMs_; }
    QString computingText() const;  // "blur (40%)" for the status bar
    int retiredJobCount() const { return int(retired_.size()); }
    int jobsStarted() const { return jobsStarted_; }
    int jobsCancelled() const { return jobsCancelled_; }

public slots:
    // Cancels stale work and evaluates again (coalesced: several edits in one event-loop turn
    // start one job).
    void schedule();

signals:
    void nodeStateChanged(const QString& node);
    void nodeProgress(const QString& node, float fraction);
    void thumbnailReady(const QString& node, const QImage& image);
    void viewedResultReady();  // viewedValue()/viewedError() changed
    void evaluationStarted();
    void idle();  // every scheduled evaluation has finished

private:
    enum class Phase { Viewed, Thumbnails };
    struct Retired {
        std::unique_ptr<EvaluationJob> job;
        std::shared_ptr<JobShared> shared;
    };
    void start();
    void startPhase(Phase phase);
    void retireCurrent();
    void onNodeFinished(int generation, const NodeRun& run);
    void onPhaseDone(int generation, Phase phase, std::map<std::string, NodeResult> results,
                     std::map<std::string, QImage> thumbnails);
    void pollProgress();
    void reapRetired();
    void setState(const std::string& node, NodeState s, const QString& error = {});
    std::vector<std::string> thumbnailTargets(const Graph& g) const;

    GraphModel* model_;
    ValueCache cache_;
    std::optional<PortRef> viewed_;
    bool thumbnails_ = true;
    int thumbnailSize_ = 96;

    std::unique_ptr<EvaluationJob> job_;
    std::shared_ptr<JobShared> jobShared_;  // the running job's progress, see .cpp
    std::vector<Retired> retired_;
    int generation_ = 0;
    Phase phase_ = Phase::Viewed;
    bool restartPending_ = false;
    QElapsedTimer clock_;
    double lastMs_ = 0.0;
    int jobsStarted_ = 0, jobsCancelled_ = 0;

    QHash<QString, NodeState> states_;
    QHash<QString, QString> errors_;
    std::map<std::string, float> progress_;
    DataPtr viewedValue_;
    QString viewedError_;
    QTimer progressTimer_, reapTimer_;
};

}  // namespace mg

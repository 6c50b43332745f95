#pragma once
// MainWindow: the editor's document window. It owns the model, the background evaluator and
// the panels, and handles files: New/Open/Save/Save As/Recent (QSettings), the unsaved-changes
// prompt, atomic saves, autosave every minute to the user data directory with crash recovery
// on the next start, presets, and the status bar (what is computing, cache use, last time).
#include <QDateTime>
#include <QLabel>
#include <QMainWindow>
#include <QMessageBox>
#include <QTimer>
#include <functional>

#include "background_evaluator.h"
#include "exposed_panel.h"
#include "graph_model.h"
#include "graph_scene.h"
#include "graph_view.h"
#include "image_view.h"
#include "inspector.h"
#include "nodes/export/export_value.h"
#include "preset_browser.h"
#include "viewport_panel.h"

class QDockWidget;
class QMenu;
class QThread;
class QUndoView;

namespace mg {

struct AutosaveEntry {
    QString autosavePath;  // the autosaved graph
    QString sourcePath;    // the document it belongs to (empty for an untitled one)
    QDateTime saved;
};

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(const NodeRegistry& registry = builtinRegistry(), QWidget* parent = nullptr);
    ~MainWindow() override;

    GraphModel* model() const { return model_; }
    GraphScene* scene() const { return scene_; }
    GraphView* view() const { return view_; }
    BackgroundEvaluator* evaluator() const { return evaluator_; }
    Inspector* inspector() const { return inspector_; }
    ImageView* imageView() const { return imageView_; }
    ExposedPanel* exposedPanel() const { return exposed_; }
    PresetBrowser* presetBrowser() const { return presets_; }
    ViewportPanel* viewport3d() const { return viewport3d_; }
    QDockWidget* viewport3dDock() const { return view3dDock_; }
    const QString& filePath() const { return filePath_; }

    // File operations; they return an error message (empty on success) and never prompt.
    QString openFile(const QString& path);
    QString saveTo(const QString& path);
    void newDocument();
    // Shows NODE.PORT in the 2D view (selects the node).
    QString viewPort(const QString& nodeDotPort);
    QStringList recentFiles() const;

    // Asked before discarding unsaved changes; tests replace it. Default: a message box.
    std::function<QMessageBox::StandardButton(const QString& what)> askUnsaved;
    // Asked to restore an autosave; tests replace it. Default: a message box.
    std::function<bool(const AutosaveEntry&)> askRestore;
    // True when it is fine to drop the current document (saved, discarded, or unmodified).
    bool maybeSave();

    // Autosave: every `ms` (default one minute) when there are unsaved changes.
    void setAutosaveInterval(int ms) { autosaveTimer_.setInterval(ms); }
    static QString autosaveDir();
    QString autosavePath() const;  // this document's autosave file
    QString autosaveNow();          // writes it now; returns the error message
    // Autosaves left behind by a session that did not close cleanly and are newer than their
    // document; offers each (askRestore) and opens the chosen one as a modified document.
    static QList<AutosaveEntry> recoverableAutosaves();
    bool offerRecovery();
    bool restoreAutosave(const AutosaveEntry& entry);

    QString savePreset(const QString& name);  // into the user's preset folder, with thumbnail

    // Exports the output shown in the 2D view (File ▸ Export Material…) on a worker thread.
    // Returns an error message (nothing viewed, no value yet, a target the output's type
    // cannot take, an export already running) or empty when it started; exportFinished
    // reports the outcome.
    QString startExport(const ExportRequest& request);
    bool exportRunning() const { return exportThread_ != nullptr; }

    // Waits (event loop running) until the evaluation has finished, up to `timeoutMs`.
    bool waitForEvaluation(int timeoutMs);
    // The whole window as an image (for --screenshot and the docs).
    QImage screenshot();

signals:
    // `message`: the files written (one line per target) or the error.
    void exportFinished(bool ok, const QString& message);

protected:
    void closeEvent(QCloseEvent* event) override;

private:
    void buildMenus();
    void buildDocks();
    void updateTitle();
    void updateStatus();
    void addRecent(const QString& path);
    void rebuildRecentMenu();
    void selectionChanged();
    void removeOwnAutosave();
    void openDialog();
    bool saveDialog(bool forceAsk);
    void savePresetDialog();
    void exportDialog();

    GraphModel* model_;
    BackgroundEvaluator* evaluator_;
    QThread* exportThread_ = nullptr;
    GraphScene* scene_;
    GraphView* view_;
    Inspector* inspector_;
    ImageView* imageView_;
    ExposedPanel* exposed_;
    PresetBrowser* presets_;
    ViewportPanel* viewport3d_;
    QDockWidget* view3dDock_ = nullptr;
    QUndoView* history_;
    QMenu* recentMenu_ = nullptr;
    QLabel *computingLabel_, *cacheLabel_, *timeLabel_;
    QTimer statusTimer_, autosaveTimer_;
    QString filePath_;
    QString untitledKey_;  // names an untitled document's autosave
    int autosavedIndex_ = -1;  // undo index at the last autosave
};

}  // namespace mg

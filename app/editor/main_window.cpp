#include "main_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QRegularExpression>
#include <QCryptographicHash>
#include <QDir>
#include <QDockWidget>
#include <QEventLoop>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QJsonDocument>
#include <QJsonObject>
#include <QMenuBar>
#include <QScrollArea>
#include <QSettings>
#include <QStandardPaths>
#include <QStatusBar>
#include <QThread>
#include <QUndoView>
#include <QUuid>

#include "graph/atomic_file.h"
#include "graph/graph_file.h"
#include "export_dialog.h"

namespace mg {

namespace {

constexpr int kMaxRecent = 10;
constexpr int kAutosaveMs = 60 * 1000;

QString humanBytes(size_t bytes) {
    if (bytes < 1024 * 1024) return QObject::tr("%1 KiB").arg(bytes / 1024);
    return QObject::tr("%1 MiB").arg(double(bytes) / (1024.0 * 1024.0), 0, 'f', 1);
}

}  // namespace

MainWindow::MainWindow(const NodeRegistry& registry, QWidget* parent) : QMainWindow(parent) {
    model_ = new GraphModel(registry, this);
    evaluator_ = new BackgroundEvaluator(model_, this);
    scene_ = new GraphScene(model_, evaluator_, this);
    view_ = new GraphView(scene_, this);
    setCentralWidget(view_);
    untitledKey_ = QStringLiteral("untitled-") + QUuid::createUuid().toString(QUuid::Id128).left(12);

    askUnsaved = [this](const QString& what) {
        return QMessageBox::question(
            this, tr("Unsaved changes"),
            tr("%1 has unsaved changes. Save them first?").arg(what),
            QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
    };
    askRestore = [this](const AutosaveEntry& e) {
        const QString what = e.sourcePath.isEmpty() ? tr("an untitled graph") : e.sourcePath;
        return QMessageBox::question(
                   this, tr("Recover unsaved work"),
                   tr("MesoGraph did not close cleanly. An autosave of %1 from %2 is newer than "
                      "the saved file.\nRestore it?")
                       .arg(what, e.saved.toString(Qt::TextDate))) == QMessageBox::Yes;
    };

    buildDocks();
    buildMenus();
    presets_->setRegistry(&registry);

    computingLabel_ = new QLabel(this);
    cacheLabel_ = new QLabel(this);
    timeLabel_ = new QLabel(this);
    statusBar()->addPermanentWidget(computingLabel_);
    statusBar()->addPermanentWidget(cacheLabel_);
    statusBar()->addPermanentWidget(timeLabel_);
    statusTimer_.setInterval(250);
    connect(&statusTimer_, &QTimer::timeout, this, &MainWindow::updateStatus);
    statusTimer_.start();
    updateStatus();

    connect(scene_, &GraphScene::statusMessage, statusBar(), &QStatusBar::showMessage);
    connect(inspector_, &Inspector::statusMessage, statusBar(), &QStatusBar::showMessage);
    connect(scene_, &QGraphicsScene::selectionChanged, this, &MainWindow::selectionChanged);
    connect(scene_, &GraphScene::nodeActivated, this, [this](const QString& id) {
        scene_->selectNodes({id});
        imageView_->setNode(model_->graph(), id);
    });
    connect(exposed_, &ExposedPanel::nodeRequested, this, [this](const QString& id) {
        scene_->selectNodes({id});
        if (auto* item = scene_->nodeItem(id)) view_->centerOn(item);
    });
    connect(imageView_, &ImageView::portChosen, evaluator_, &BackgroundEvaluator::setViewed);
    connect(evaluator_, &BackgroundEvaluator::viewedResultReady, this, [this] {
        imageView_->setData(evaluator_->viewedValue(), evaluator_->viewedError());
        const auto& port = evaluator_->viewed();
        viewport3d_->setData(evaluator_->viewedValue(),
                             port ? GraphModel::q(port->str()) : QString(),
                             evaluator_->viewedError());
    });
    connect(model_->undoStack(), &QUndoStack::cleanChanged, this, &MainWindow::updateTitle);
    connect(model_->undoStack(), &QUndoStack::indexChanged, this, &MainWindow::updateTitle);
    connect(model_, &GraphModel::nodeRemoved, this, [this](const QString& id) {
        if (imageView_->port() && imageView_->port()->node == GraphModel::s(id))
            imageView_->setNode(model_->graph(), {});
    });
    connect(presets_, &PresetBrowser::presetActivated, this,
            [this](const QString& path, bool isUser) {
                if (!maybeSave()) return;
                const QString problem = openFile(path);
                if (!problem.isEmpty()) {
                    QMessageBox::warning(this, tr("Open preset"), problem);
                    return;
                }
                // A built-in preset opens as a new document: saving must not overwrite it.
                if (!isUser) {
                    filePath_.clear();
                    updateTitle();
                }
            });

    autosaveTimer_.setInterval(kAutosaveMs);
    connect(&autosaveTimer_, &QTimer::timeout, this, [this] {
        const QString problem = autosaveNow();
        if (!problem.isEmpty()) statusBar()->showMessage(tr("Autosave failed: %1").arg(problem), 8000);
    });
    autosaveTimer_.start();

    resize(1440, 900);
    updateTitle();
}

MainWindow::~MainWindow() {
    // An export in flight finishes writing (its files are written atomically either way).
    if (exportThread_) exportThread_->wait();
    // The panels die before the scene: nothing may call back into them.
    disconnect(scene_, nullptr, this, nullptr);
    disconnect(evaluator_, nullptr, this, nullptr);
}

void MainWindow::buildDocks() {
    setDockNestingEnabled(true);
    inspector_ = new Inspector(model_, this);
    imageView_ = new ImageView(this);
    exposed_ = new ExposedPanel(model_, this);
    presets_ = new PresetBrowser(this);
    viewport3d_ = new ViewportPanel(this);
    history_ = new QUndoView(model_->undoStack(), this);
    history_->setEmptyLabel(tr("<opened>"));

    auto dock = [this](QWidget* w, const QString& title, const QString& name,
                       Qt::DockWidgetArea area) {
        auto* d = new QDockWidget(title, this);
        d->setObjectName(name);
        d->setWidget(w);
        addDockWidget(area, d);
        return d;
    };
    auto* view2d = dock(imageView_, tr("2D View"), "view2d", Qt::RightDockWidgetArea);
    // Long parameter lists scroll instead of squeezing their rows.
    auto* inspectorScroll = new QScrollArea(this);
    inspectorScroll->setWidget(inspector_);
    inspectorScroll->setWidgetResizable(true);
    inspectorScroll->setFrameShape(QFrame::NoFrame);
    auto* inspector = dock(inspectorScroll, tr("Inspector"), "inspector", Qt::RightDockWidgetArea);
    auto* exposed = dock(exposed_, tr("Exposed"), "exposed", Qt::RightDockWidgetArea);
    auto* history = dock(history_, tr("History"), "history", Qt::RightDockWidgetArea);
    auto* presets = dock(presets_, tr("Presets"), "presets", Qt::LeftDockWidgetArea);
    view3dDock_ = dock(viewport3d_, tr("3D View"), "view3d", Qt::LeftDockWidgetArea);
    splitDockWidget(presets, view3dDock_, Qt::Vertical);
    splitDockWidget(view2d, inspector, Qt::Vertical);
    tabifyDockWidget(inspector, exposed);
    tabifyDockWidget(exposed, history);
    inspector->raise();
    resizeDocks({view2d, inspector}, {460, 420}, Qt::Vertical);
    resizeDocks({view2d}, {470}, Qt::Horizontal);
    resizeDocks({presets}, {420}, Qt::Horizontal);
    resizeDocks({presets, view3dDock_}, {260, 600}, Qt::Vertical);
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(tr("&New"), QKeySequence::New, this, [this] {
        if (maybeSave()) newDocument();
    });
    file->addAction(tr("&Open…"), QKeySequence::Open, this, &MainWindow::openDialog);
    recentMenu_ = file->addMenu(tr("Open &Recent"));
    rebuildRecentMenu();
    file->addSeparator();
    file->addAction(tr("&Save"), QKeySequence::Save, this, [this] { saveDialog(false); });
    file->addAction(tr("Save &As…"), QKeySequence::SaveAs, this, [this] { saveDialog(true); });
    file->addAction(tr("Save as &Preset…"), this, &MainWindow::savePresetDialog);
    file->addAction(tr("&Export Material…"), QKeySequence(tr("Ctrl+E")), this,
                    &MainWindow::exportDialog);
    file->addSeparator();
    file->addAction(tr("&Quit"), QKeySequence::Quit, this, &QWidget::close);

    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    QAction* undo = model_->undoStack()->createUndoAction(this, tr("&Undo"));
    undo->setShortcut(QKeySequence::Undo);
    QAction* redo = model_->undoStack()->createRedoAction(this, tr("&Redo"));
    redo->setShortcut(QKeySequence::Redo);
    edit->addAction(undo);
    edit->addAction(redo);
    edit->addSeparator();
    edit->addAction(view_->cutAction());
    edit->addAction(view_->copyAction());
    edit->addAction(view_->pasteAction());
    edit->addAction(view_->duplicateAction());
    edit->addAction(view_->deleteAction());
    edit->addAction(tr("Select &All"), QKeySequence::SelectAll, this, [this] {
        for (const auto& n : model_->graph().nodes())
            if (auto* item = scene_->nodeItem(GraphModel::q(n.id))) item->setSelected(true);
    });
    edit->addSeparator();
    edit->addAction(tr("Add &Node…  (Tab)"), this,
                    [this] { view_->openNodeMenu(view_->cursorScenePos()); });
    edit->addAction(view_->addFrameAction());
    edit->addAction(view_->addCommentAction());

    QMenu* viewMenu = menuBar()->addMenu(tr("&View"));
    viewMenu->addAction(view_->frameAction());
    QAction* thumbs = viewMenu->addAction(tr("Node &Thumbnails"));
    thumbs->setCheckable(true);
    thumbs->setChecked(true);
    connect(thumbs, &QAction::toggled, this, [this](bool on) {
        evaluator_->setThumbnailsEnabled(on);
        for (const auto& n : model_->graph().nodes())
            if (auto* item = scene_->nodeItem(GraphModel::q(n.id))) item->refresh();
        scene_->update();
    });
    viewMenu->addSeparator();
    view3dDock_->toggleViewAction()->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_3));
    for (QDockWidget* d : findChildren<QDockWidget*>()) viewMenu->addAction(d->toggleViewAction());
}

void MainWindow::updateTitle() {
    const QString name = filePath_.isEmpty() ? tr("untitled") : QFileInfo(filePath_).fileName();
    setWindowTitle(QStringLiteral("%1[*] — MesoGraph").arg(name));
    setWindowModified(model_->isModified());
    setWindowFilePath(filePath_);
}

void MainWindow::updateStatus() {
    const QString computing = evaluator_->computingText();
    computingLabel_->setText(evaluator_->isIdle() ? tr("Idle")
                                                  : tr("Computing: %1").arg(computing));
    const CacheStats stats = evaluator_->cache().stats();
    cacheLabel_->setText(tr("Cache: %1 / %2 (%3 values)")
                             .arg(humanBytes(stats.bytes), humanBytes(stats.budget))
                             .arg(stats.entries));
    timeLabel_->setText(tr("Last evaluation: %1 ms").arg(evaluator_->lastEvaluationMs(), 0, 'f', 0));
}

void MainWindow::selectionChanged() {
    const QStringList ids = scene_->selectedNodeIds();
    if (ids.size() == 1) {
        inspector_->showNode(ids.front());
        imageView_->setNode(model_->graph(), ids.front());
    } else if (ids.isEmpty()) {
        inspector_->showNode({});  // graph settings; the 2D view keeps its output
    }
}

QString MainWindow::openFile(const QString& path) {
    std::vector<std::string> warnings;
    Graph g(model_->registry());
    try {
        g = loadGraph(GraphModel::s(path), model_->registry(), &warnings);
    } catch (const std::exception& e) {
        return QString::fromUtf8(e.what());
    }
    removeOwnAutosave();
    filePath_ = QFileInfo(path).absoluteFilePath();
    model_->resetGraph(g);
    model_->setBaseDir(GraphModel::s(QFileInfo(filePath_).absolutePath()));
    autosavedIndex_ = model_->undoStack()->index();
    addRecent(filePath_);
    updateTitle();
    view_->frameAll();
    // Show the first graph output in the 2D view.
    const auto outs = model_->graph().outputs();
    if (!outs.empty()) viewPort(GraphModel::q(outs.front().str()));
    if (!warnings.empty())
        statusBar()->showMessage(GraphModel::q(warnings.front()) +
                                     (warnings.size() > 1 ? tr(" (+%1 more)").arg(warnings.size() - 1)
                                                          : QString()),
                                 8000);
    return {};
}

QString MainWindow::saveTo(const QString& path) {
    try {
        saveGraph(model_->graph(), GraphModel::s(path));  // atomic: temp file + rename
    } catch (const std::exception& e) {
        return QString::fromUtf8(e.what());
    }
    const QString absolute = QFileInfo(path).absoluteFilePath();
    if (absolute != filePath_) removeOwnAutosave();
    filePath_ = absolute;
    model_->setBaseDir(GraphModel::s(QFileInfo(filePath_).absolutePath()));
    model_->markSaved();
    removeOwnAutosave();
    addRecent(filePath_);
    updateTitle();
    statusBar()->showMessage(tr("Saved %1").arg(filePath_), 4000);
    return {};
}

void MainWindow::newDocument() {
    removeOwnAutosave();
    filePath_.clear();
    untitledKey_ = QStringLiteral("untitled-") + QUuid::createUuid().toString(QUuid::Id128).left(12);
    model_->resetGraph(Graph(model_->registry()));
    imageView_->setNode(model_->graph(), {});
    updateTitle();
}

QString MainWindow::viewPort(const QString& text) {
    auto ref = PortRef::parse(GraphModel::s(text));
    if (!ref) return tr("'%1' is not NODE.PORT").arg(text);
    const Graph& g = model_->graph();
    if (!g.hasNode(ref->node)) return tr("no node '%1' in the graph").arg(GraphModel::q(ref->node));
    if (!g.defOf(ref->node).output(ref->port))
        return tr("node '%1' has no output '%2'").arg(GraphModel::q(ref->node), GraphModel::q(ref->port));
    scene_->selectNodes({GraphModel::q(ref->node)});
    imageView_->setNode(g, GraphModel::q(ref->node));
    const int index = imageView_->outputCombo()->findData(text);
    imageView_->outputCombo()->setCurrentIndex(index);
    evaluator_->setViewed(ref);
    return {};
}

QStringList MainWindow::recentFiles() const {
    return QSettings().value(QStringLiteral("recentFiles")).toStringList();
}

void MainWindow::addRecent(const QString& path) {
    QStringList files = recentFiles();
    files.removeAll(path);
    files.prepend(path);
    while (files.size() > kMaxRecent) files.removeLast();
    QSettings().setValue(QStringLiteral("recentFiles"), files);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
    if (!recentMenu_) return;
    recentMenu_->clear();
    const QStringList files = recentFiles();
    for (const QString& f : files)
        recentMenu_->addAction(QFileInfo(f).fileName() + QStringLiteral("  —  ") + f, this, [this, f] {
            if (!maybeSave()) return;
            const QString problem = openFile(f);
            if (!problem.isEmpty()) QMessageBox::warning(this, tr("Open"), problem);
        });
    recentMenu_->setEnabled(!files.isEmpty());
}

bool MainWindow::maybeSave() {
    if (!model_->isModified()) return true;
    const QString what = filePath_.isEmpty() ? tr("The untitled graph") : QFileInfo(filePath_).fileName();
    switch (askUnsaved(what)) {
        case QMessageBox::Save: return saveDialog(false);
        case QMessageBox::Discard: return true;
        default: return false;
    }
}

void MainWindow::openDialog() {
    if (!maybeSave()) return;
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Open graph"), filePath_.isEmpty() ? PresetBrowser::builtinPresetDir() : QFileInfo(filePath_).absolutePath(),
        tr("MesoGraph graphs (*.mgraph);;All files (*)"));
    if (path.isEmpty()) return;
    const QString problem = openFile(path);
    if (!problem.isEmpty()) QMessageBox::warning(this, tr("Open"), problem);
}

bool MainWindow::saveDialog(bool forceAsk) {
    QString path = filePath_;
    if (forceAsk || path.isEmpty()) {
        path = QFileDialog::getSaveFileName(this, tr("Save graph"), path.isEmpty() ? QStringLiteral("untitled.mgraph") : path,
                                            tr("MesoGraph graphs (*.mgraph)"));
        if (path.isEmpty()) return false;
        if (QFileInfo(path).suffix().isEmpty()) path += QStringLiteral(".mgraph");
    }
    const QString problem = saveTo(path);
    if (!problem.isEmpty()) {
        QMessageBox::warning(this, tr("Save"), problem);
        return false;
    }
    return true;
}

QString MainWindow::autosaveDir() {
    const QString dir =
        QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + QStringLiteral("/autosave");
    QDir().mkpath(dir);
    return dir;
}

QString MainWindow::autosavePath() const {
    const QString key =
        filePath_.isEmpty()
            ? untitledKey_
            : QFileInfo(filePath_).completeBaseName() + "-" +
                  QString::fromLatin1(QCryptographicHash::hash(filePath_.toUtf8(), QCryptographicHash::Sha1).toHex().left(10));
    return autosaveDir() + "/" + key + ".mgraph";
}

QString MainWindow::autosaveNow() {
    if (!model_->isModified() || model_->undoStack()->index() == autosavedIndex_) return {};
    const QString path = autosavePath();
    try {
        writeFileAtomic(GraphModel::s(path), graphToJson(model_->graph()));
        const QJsonObject info{{"source", filePath_}, {"pid", qint64(QCoreApplication::applicationPid())}};
        writeFileAtomic(GraphModel::s(path.left(path.size() - 7) + ".json"),
                        QJsonDocument(info).toJson().toStdString());
    } catch (const std::exception& e) {
        return QString::fromUtf8(e.what());
    }
    autosavedIndex_ = model_->undoStack()->index();
    statusBar()->showMessage(tr("Autosaved"), 2000);
    return {};
}

void MainWindow::removeOwnAutosave() {
    const QString path = autosavePath();
    QFile::remove(path);
    QFile::remove(path.left(path.size() - 7) + ".json");
    autosavedIndex_ = -1;
}

QList<AutosaveEntry> MainWindow::recoverableAutosaves() {
    QList<AutosaveEntry> entries;
    const QDir dir(autosaveDir());
    for (const QFileInfo& f : dir.entryInfoList({QStringLiteral("*.mgraph")}, QDir::Files, QDir::Time)) {
        AutosaveEntry e;
        e.autosavePath = f.absoluteFilePath();
        e.saved = f.lastModified();
        QFile info(f.absolutePath() + "/" + f.completeBaseName() + ".json");
        if (info.open(QIODevice::ReadOnly))
            e.sourcePath = QJsonDocument::fromJson(info.readAll()).object().value("source").toString();
        // Only what is newer than the document on disk is worth offering.
        if (!e.sourcePath.isEmpty() && QFileInfo::exists(e.sourcePath) &&
            QFileInfo(e.sourcePath).lastModified() >= e.saved)
            continue;
        entries << e;
    }
    return entries;
}

bool MainWindow::restoreAutosave(const AutosaveEntry& e) {
    Graph g(model_->registry());
    try {
        g = graphFromJson(readFile(GraphModel::s(e.autosavePath)), model_->registry(),
                          GraphModel::s(e.autosavePath));
    } catch (const std::exception& ex) {
        statusBar()->showMessage(tr("Cannot restore: %1").arg(QString::fromUtf8(ex.what())), 8000);
        return false;
    }
    if (!e.sourcePath.isEmpty() && QFileInfo::exists(e.sourcePath)) {
        if (!openFile(e.sourcePath).isEmpty()) newDocument();
    } else {
        newDocument();
        filePath_ = e.sourcePath;  // a document that was never saved where it wanted to be
    }
    QFile::remove(e.autosavePath);  // this session autosaves it again under its own name
    QFile::remove(e.autosavePath.left(e.autosavePath.size() - 7) + ".json");
    // One undoable step from the file on disk to the recovered work: unsaved until saved.
    model_->replaceGraph(tr("Restore autosave"), g);
    updateTitle();
    view_->frameAll();
    autosaveNow();
    return true;
}

bool MainWindow::offerRecovery() {
    for (const AutosaveEntry& e : recoverableAutosaves())
        if (askRestore(e)) return restoreAutosave(e);
    return false;
}

QString MainWindow::savePreset(const QString& name) {
    QString safe = name.trimmed();
    safe.replace(QRegularExpression(QStringLiteral("[^A-Za-z0-9_\\- ]")), QStringLiteral("_"));
    if (safe.isEmpty()) return tr("a preset needs a name");
    const QString base = PresetBrowser::userPresetDir() + "/" + safe;
    try {
        saveGraph(model_->graph(), GraphModel::s(base + ".mgraph"));
        QImage thumb = imageView_->shownImage();
        if (!thumb.isNull()) {
            thumb = thumb.scaled(128, 128, Qt::KeepAspectRatio, Qt::SmoothTransformation);
            writeViaTempFile(GraphModel::s(base + ".png"), [&](const std::filesystem::path& tmp) {
                if (!thumb.save(QString::fromStdString(tmp.string()), "PNG"))
                    throw Error("cannot write " + tmp.string());
            });
        }
    } catch (const std::exception& e) {
        return QString::fromUtf8(e.what());
    }
    presets_->refresh();
    statusBar()->showMessage(tr("Saved preset %1").arg(safe), 4000);
    return {};
}

void MainWindow::savePresetDialog() {
    bool ok = false;
    const QString name = QInputDialog::getText(
        this, tr("Save as preset"),
        tr("Preset name (the graph and its %1 exposed parameter(s) are stored):")
            .arg(model_->graph().exposed().size()),
        QLineEdit::Normal, filePath_.isEmpty() ? QString() : QFileInfo(filePath_).completeBaseName(), &ok);
    if (!ok) return;
    const QString problem = savePreset(name);
    if (!problem.isEmpty()) QMessageBox::warning(this, tr("Save as preset"), problem);
}

bool MainWindow::waitForEvaluation(int timeoutMs) {
    if (evaluator_->isIdle()) return true;
    QEventLoop loop;
    QTimer timeout;
    timeout.setSingleShot(true);
    bool ok = false;
    connect(&timeout, &QTimer::timeout, &loop, &QEventLoop::quit);
    connect(evaluator_, &BackgroundEvaluator::idle, &loop, [&] {
        if (!evaluator_->isIdle()) return;  // a newer evaluation is already scheduled
        ok = true;
        loop.quit();
    });
    timeout.start(timeoutMs);
    loop.exec();
    return ok;
}

QImage MainWindow::screenshot() {
    updateStatus();
    QCoreApplication::processEvents();
    return grab().toImage();
}

QString MainWindow::startExport(const ExportRequest& request) {
    if (exportThread_) return tr("An export is still running");
    const std::optional<PortRef>& port = evaluator_->viewed();
    if (!port) return tr("Nothing to export: show an output in the 2D view first");
    const DataPtr value = evaluator_->viewedValue();
    const QString what = tr("output %1").arg(GraphModel::q(port->str()));
    if (!value) {
        const QString error = evaluator_->viewedError();
        return error.isEmpty() ? tr("The %1 has no value yet").arg(what)
                               : tr("The %1 failed: %2").arg(what, error);
    }
    const PortType type = value->portType();
    try {
        checkExportRequest(type, what.toStdString(), request);  // refused before the thread
    } catch (const std::exception& e) {
        return QString::fromUtf8(e.what());
    }
    statusBar()->showMessage(tr("Exporting %1…").arg(what));
    exportThread_ = QThread::create([this, value, type, what, request] {
        bool ok = true;
        QString message;
        try {
            const ExportSummary summary =
                exportGraphValue(*value, type, what.toStdString(), request);
            QStringList lines;
            for (const std::string& l : summary.written) lines << GraphModel::q(l);
            for (const std::string& w : summary.warnings) lines << tr("warning: ") + GraphModel::q(w);
            message = lines.join('\n');
        } catch (const std::exception& e) {
            ok = false;
            message = QString::fromUtf8(e.what());
        }
        QMetaObject::invokeMethod(this, [this, ok, message] {
            exportThread_->wait();
            exportThread_->deleteLater();
            exportThread_ = nullptr;
            statusBar()->showMessage(ok ? tr("Exported: %1").arg(message.section('\n', 0, 0))
                                        : tr("Export failed: %1").arg(message),
                                     8000);
            emit exportFinished(ok, message);
        }, Qt::QueuedConnection);
    });
    exportThread_->start(QThread::LowPriority);
    return {};
}

void MainWindow::exportDialog() {
    const std::optional<PortRef>& port = evaluator_->viewed();
    const DataPtr value = evaluator_->viewedValue();
    const bool isBtf = value && value->portType() == PortType::Btf;
    const QString folder = filePath_.isEmpty() ? QDir::currentPath()
                                               : QFileInfo(filePath_).absolutePath() + "/export";
    ExportDialog dialog(isBtf, port ? GraphModel::q(port->node) : QStringLiteral("material"),
                        folder, this);
    if (dialog.exec() != QDialog::Accepted) return;
    const QString error = startExport(dialog.request());
    if (!error.isEmpty()) QMessageBox::warning(this, tr("Export Material"), error);
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (!maybeSave()) {
        event->ignore();
        return;
    }
    removeOwnAutosave();  // a clean exit leaves nothing to recover
    event->accept();
}

}  // namespace mg

// Files: save/open round trip, title and modified state, the unsaved prompt, autosave and
// crash recovery, presets, and the scriptable start with --screenshot (the real executable).
#include <QListWidget>
#include <QProcess>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>

#include "editor_test_nodes.h"
#include "graph/atomic_file.h"
#include "graph/graph_file.h"
#include "main_window.h"

using namespace mg;

class TestEditorFiles : public QObject {
    Q_OBJECT
    QTemporaryDir home_;

    static void buildSample(GraphModel& m) {
        m.addNode("test.constant", {0, 0});
        m.addNode("test.add", {250, 20});
        m.connectPorts({"constant", "out"}, {"add", "a"});
        m.setParam("constant", "value", 0.3);
        m.setExposed("constant", "value", true);
    }

private slots:
    void initTestCase() {
        // Keep settings, autosaves and presets away from the user's own.
        QStandardPaths::setTestModeEnabled(true);
        QCoreApplication::setOrganizationName("MesoGraphTest");
        QCoreApplication::setApplicationName("mesograph-test");
        QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, home_.path());
        QSettings().clear();
        QDir(MainWindow::autosaveDir()).removeRecursively();
        QDir(PresetBrowser::userPresetDir()).removeRecursively();
    }

    void saveOpen_roundTrip_titleAndRecent() {
        QTemporaryDir dir;
        const QString path = dir.filePath("sample.mgraph");
        MainWindow w(test::editorTestRegistry());
        w.askUnsaved = [](const QString&) { return QMessageBox::Discard; };
        buildSample(*w.model());
        QVERIFY(w.isWindowModified());
        QVERIFY(w.windowTitle().startsWith("untitled[*]"));
        QCOMPARE(w.saveTo(path), QString());
        QVERIFY(!w.isWindowModified());
        QVERIFY(w.windowTitle().startsWith("sample.mgraph[*]"));
        QCOMPARE(w.recentFiles().front(), QFileInfo(path).absoluteFilePath());

        MainWindow w2(test::editorTestRegistry());
        QCOMPARE(w2.openFile(path), QString());
        QCOMPARE(graphToJson(w2.model()->graph()), graphToJson(w.model()->graph()));
        QCOMPARE(w2.model()->undoStack()->count(), 0);
        QVERIFY(!w2.isWindowModified());
        QCOMPARE(w2.scene()->nodeItemCount(), 2);
        QCOMPARE(w2.exposedPanel()->findChildren<QObject*>().isEmpty(), false);
        // The document's folder resolves relative file parameters.
        QCOMPARE(w2.model()->graph().settings().baseDir, dir.path().toStdString());
        w2.model()->setParam("add", "gain", 2.0);
        QVERIFY(w2.isWindowModified());

        // Unsaved-changes prompt.
        w2.askUnsaved = [](const QString&) { return QMessageBox::Cancel; };
        QVERIFY(!w2.maybeSave());
        w2.askUnsaved = [](const QString&) { return QMessageBox::Discard; };
        QVERIFY(w2.maybeSave());

        // Failures name the culprit and change nothing.
        const QString missing = w2.openFile(dir.filePath("missing.mgraph"));
        QVERIFY2(missing.contains("missing.mgraph"), qPrintable(missing));
        QCOMPARE(w2.filePath(), QFileInfo(path).absoluteFilePath());
        QVERIFY(!w2.saveTo(dir.filePath("no/such/dir/x.mgraph")).isEmpty());
        // The in-process screenshot is the whole window.
        w2.resize(900, 640);
        QCOMPARE(w2.screenshot().size(), QSize(900, 640) * w2.devicePixelRatio());
    }

    void autosave_writtenAndOfferedForRecovery() {
        QTemporaryDir dir;
        const QString path = dir.filePath("work.mgraph");
        MainWindow w(test::editorTestRegistry());
        w.askUnsaved = [](const QString&) { return QMessageBox::Discard; };
        buildSample(*w.model());
        QCOMPARE(w.saveTo(path), QString());
        const std::string saved = graphToJson(w.model()->graph());
        w.setAutosaveInterval(50);
        QVERIFY(!QFile::exists(w.autosavePath()));  // nothing unsaved yet
        w.model()->addNode("test.constant", {0, 300});
        w.model()->setParam("constant2", "value", 0.9);
        QTRY_VERIFY(QFile::exists(w.autosavePath()));
        const std::string unsaved = graphToJson(w.model()->graph());
        QCOMPARE(graphToJson(graphFromJson(readFile(w.autosavePath().toStdString()),
                                           test::editorTestRegistry(), "autosave")),
                 unsaved);
        // The autosave lives in the user data directory.
        QVERIFY(w.autosavePath().startsWith(
            QStandardPaths::writableLocation(QStandardPaths::AppDataLocation)));

        // "Crash": w never closes cleanly. The next start finds the autosave.
        const auto entries = MainWindow::recoverableAutosaves();
        QCOMPARE(entries.size(), 1);
        QCOMPARE(entries.front().sourcePath, QFileInfo(path).absoluteFilePath());
        MainWindow next(test::editorTestRegistry());
        next.askUnsaved = [](const QString&) { return QMessageBox::Discard; };
        QString offered;
        next.askRestore = [&](const AutosaveEntry& e) {
            offered = e.sourcePath;
            return true;
        };
        QVERIFY(next.offerRecovery());
        QCOMPARE(offered, QFileInfo(path).absoluteFilePath());
        QCOMPARE(graphToJson(next.model()->graph()), unsaved);
        QCOMPARE(next.filePath(), QFileInfo(path).absoluteFilePath());
        QVERIFY(next.isWindowModified());  // recovered work is unsaved until saved
        next.model()->undoStack()->undo();  // back to what is on disk
        QCOMPARE(graphToJson(next.model()->graph()), saved);
        next.model()->undoStack()->redo();
        QCOMPARE(next.saveTo(path), QString());
        QVERIFY(MainWindow::recoverableAutosaves().isEmpty());

        // Declined offers leave the autosave in place; a clean close removes a window's own.
        w.model()->setParam("constant2", "value", 0.1);
        QTRY_VERIFY(QFile::exists(w.autosavePath()));
        MainWindow third(test::editorTestRegistry());
        third.askRestore = [](const AutosaveEntry&) { return false; };
        QVERIFY(!third.offerRecovery());
        QCOMPARE(MainWindow::recoverableAutosaves().size(), 1);
        w.close();  // askUnsaved: discard
        QVERIFY(!QFile::exists(w.autosavePath()));
    }

    void savePreset_listedInBrowser() {
        MainWindow w(test::editorTestRegistry());
        w.askUnsaved = [](const QString&) { return QMessageBox::Discard; };
        buildSample(*w.model());
        QCOMPARE(w.savePreset("My leather"), QString());
        const QString file = PresetBrowser::userPresetDir() + "/My leather.mgraph";
        QVERIFY(QFile::exists(file));
        QVERIFY(w.presetBrowser()->presetFiles().contains(file));
        const Graph g = loadGraph(file.toStdString(), test::editorTestRegistry());
        QCOMPARE(g.exposed().size(), size_t(1));  // presets keep their exposed parameters
        QVERIFY(!w.savePreset("  ").isEmpty());
    }

    void screenshotOption_writesWindowPng_andFailsOnBadInput() {
        QTemporaryDir dir;
        const QString graph = dir.filePath("empty.mgraph");
        writeFileAtomic(graph.toStdString(), graphToJson(Graph(builtinRegistry())));
        const QString png = dir.filePath("shot.png");
        QProcess p;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("XDG_CONFIG_HOME", dir.filePath("config"));
        env.insert("XDG_DATA_HOME", dir.filePath("data"));
        p.setProcessEnvironment(env);
        const QString exe = QStringLiteral(MG_BIN_DIR "/mesograph");
        p.start(exe, {graph, "--screenshot", png, "--window-size", "800x600"});
        QVERIFY(p.waitForFinished(120000));
        QCOMPARE(p.exitStatus(), QProcess::NormalExit);
        QVERIFY2(p.exitCode() == 0, p.readAllStandardError().constData());
        QImage shot(png);
        QVERIFY(!shot.isNull());
        QCOMPARE(shot.size(), QSize(800, 600));

        const QString bad = dir.filePath("bad.png");
        p.start(exe, {dir.filePath("missing.mgraph"), "--screenshot", bad});
        QVERIFY(p.waitForFinished(120000));
        QCOMPARE(p.exitCode(), 1);
        QVERIFY(p.readAllStandardError().contains("missing.mgraph"));
        QVERIFY(!QFile::exists(bad));
        p.start(exe, {graph, "--view", "nosuchnode.out", "--screenshot", bad});
        QVERIFY(p.waitForFinished(120000));
        QCOMPARE(p.exitCode(), 1);
    }

    void presetBrowser_rendersThumbnail_cachedByContentHash() {
        // A tiny preset without a PNG beside it, in a presets folder of its own.
        QTemporaryDir dir;
        const QString file = dir.filePath("tiny.mgraph");
        Graph g(builtinRegistry());
        g.addNode("density.perlin", "density");
        saveGraph(g, file.toStdString());
        qputenv("MESOGRAPH_PRESETS", dir.path().toUtf8());
        const QString cached = PresetBrowser::cachedThumbnailPath(file);
        QFile::remove(cached);
        {
            PresetBrowser browser;
            QSignalSpy rendered(&browser, &PresetBrowser::thumbnailRendered);
            browser.setRegistry(&builtinRegistry());
            QVERIFY(browser.isRenderingThumbnails());  // off the UI thread
            QTRY_VERIFY_WITH_TIMEOUT(!browser.isRenderingThumbnails(), 60000);
            QVERIFY(rendered.count() >= 1);
            QCOMPARE(rendered.front().front().toString(), file);
            const QImage thumb(cached);
            QVERIFY(!thumb.isNull());
            // The density noise, not a blank square.
            int lo = 255, hi = 0;
            for (int y = 0; y < thumb.height(); ++y)
                for (int x = 0; x < thumb.width(); ++x) {
                    lo = std::min(lo, qGray(thumb.pixel(x, y)));
                    hi = std::max(hi, qGray(thumb.pixel(x, y)));
                }
            QVERIFY(hi - lo > 40);
            QCOMPARE(browser.presetFiles().front(), QFileInfo(file).absoluteFilePath());
            // The list shows it in place of the placeholder.
            const QImage icon = browser.list()->item(0)->icon().pixmap(thumb.size()).toImage();
            QCOMPARE(icon.size(), thumb.size());
            const QPoint centre(thumb.width() / 2, thumb.height() / 2);
            QCOMPARE(qGray(icon.pixel(centre)), qGray(thumb.pixel(centre)));
        }
        {
            // Next time it comes from the cache: nothing is rendered again.
            PresetBrowser browser;
            QSignalSpy rendered(&browser, &PresetBrowser::thumbnailRendered);
            browser.setRegistry(&builtinRegistry());
            QTRY_VERIFY_WITH_TIMEOUT(!browser.isRenderingThumbnails(), 60000);
            QCOMPARE(rendered.count(), 0);
        }
        // An edited preset has another hash: its thumbnail is due again.
        g.setParam("density", "scale", 9ll);
        saveGraph(g, file.toStdString());
        QVERIFY(PresetBrowser::cachedThumbnailPath(file) != cached);
        QVERIFY(!QFileInfo::exists(PresetBrowser::cachedThumbnailPath(file)));
        qunsetenv("MESOGRAPH_PRESETS");
    }
};

QTEST_MAIN(TestEditorFiles)
#include "test_editor_files.moc"

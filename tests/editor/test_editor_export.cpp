// File ▸ Export Material…: the output shown in the 2D view is exported on a worker thread
// through the same exportGraphValue as `mesograph-cli export` — a heightfield to baked maps +
// MaterialX, a BTF also to a Bonn image set and the native file — while the UI keeps running;
// refusals (nothing viewed, a site set, a BTF target for an image) name the output.
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>
#include <filesystem>

#include "main_window.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/import_image_set.h"

using namespace mg;
namespace fs = std::filesystem;

class TestEditorExport : public QObject {
    Q_OBJECT

    static bool viewAndWait(MainWindow& w, const QString& port) {
        if (!w.viewPort(port).isEmpty()) return false;
        return w.waitForEvaluation(60000) && w.evaluator()->viewedValue() != nullptr;
    }

    // Runs an export and waits for its report; the event loop keeps turning meanwhile.
    static QList<QVariant> exportAndWait(MainWindow& w, const ExportRequest& request) {
        QSignalSpy finished(&w, &MainWindow::exportFinished);
        const QString error = w.startExport(request);
        if (!error.isEmpty()) return {false, error};
        if (!finished.wait(120000)) return {false, QString("timeout")};
        return finished.takeFirst();
    }

private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true);
        QCoreApplication::setOrganizationName("MesoGraphTest");
        QCoreApplication::setApplicationName("mesograph-test-export");
    }

    void heightfieldExportsMaterialxAndRefusesBtfTargets() {
        MainWindow w;
        w.askUnsaved = [](const QString&) { return QMessageBox::Discard; };
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        ExportRequest none;
        none.materialxDir = "unused";
        QVERIFY(w.startExport(none).contains("Nothing to export"));

        w.model()->setSettings(64, 0);
        QString density, sites;
        QVERIFY(w.model()->addNode("density.perlin", {0, 0}, &density).isEmpty());
        QVERIFY(w.model()->addNode("sites.polyline", {300, 0}, &sites).isEmpty());
        QVERIFY(viewAndWait(w, density + ".density"));

        QTemporaryDir tmp;
        const fs::path dir = fs::path(tmp.path().toStdString()) / "mx";
        ExportRequest request;
        request.materialxDir = dir;
        request.name = "spots";
        const QList<QVariant> result = exportAndWait(w, request);
        QVERIFY2(result.value(0).toBool(), qPrintable(result.value(1).toString()));
        QVERIFY(result.value(1).toString().contains("spots.mtlx"));
        QVERIFY(fs::exists(dir / "spots.mtlx"));
        QVERIFY(!w.exportRunning());

        ExportRequest bonn;
        bonn.bonnDir = fs::path(tmp.path().toStdString()) / "bonn";
        const QList<QVariant> refused = exportAndWait(w, bonn);  // refused before the thread
        QVERIFY(!refused.value(0).toBool());
        QVERIFY2(refused.value(1).toString().contains(density + ".density") &&
                     refused.value(1).toString().contains("need a Btf"),
                 qPrintable(refused.value(1).toString()));
        QVERIFY(!fs::exists(bonn.bonnDir));

        QVERIFY(w.viewPort(sites + ".sites").isEmpty());
        QVERIFY(w.waitForEvaluation(60000));
        QVERIFY(w.startExport(request).contains("export takes Image and Btf outputs"));
    }

    void btfExportsImageSetAndNativeFile() {
        MainWindow w;
        w.askUnsaved = [](const QString&) { return QMessageBox::Discard; };
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        w.model()->setSettings(16, 0);
        QString density, acquire;
        QVERIFY(w.model()->addNode("density.perlin", {0, 0}, &density).isEmpty());
        QVERIFY(w.model()->addNode("btf.acquire", {300, 0}, &acquire).isEmpty());
        QVERIFY(w.model()->setParam(acquire, "sampling", std::string("small")).isEmpty());
        QVERIFY(w.model()->connectPorts({density.toStdString(), "density"},
                                        {acquire.toStdString(), "height"}).isEmpty());
        QVERIFY(viewAndWait(w, acquire + ".btf"));

        QTemporaryDir tmp;
        const fs::path root = tmp.path().toStdString();
        ExportRequest request;
        request.bonnDir = root / "set";
        request.mgbtfFile = root / "leather.mgbtf";
        const QList<QVariant> result = exportAndWait(w, request);
        QVERIFY2(result.value(0).toBool(), qPrintable(result.value(1).toString()));
        QCOMPARE(int(scanImageSet(request.bonnDir).files.size()), 13 * 13);
        const auto written = openMgbtf(request.mgbtfFile);
        const auto shown = dataAs<Btf>(w.evaluator()->viewedValue());
        QVERIFY(shown);
        QCOMPARE(written->width(), 16);
        QCOMPARE(written->value(3, 5, 2, 7), shown->value(3, 5, 2, 7));
    }
};

QTEST_MAIN(TestEditorExport)
#include "test_editor_export.moc"

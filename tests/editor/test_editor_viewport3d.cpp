// The 3D dock: selecting a node shows its output on the mesh (heightfield shading, or BTF
// shading built off the UI thread), updated when the evaluation finishes; the View menu
// shows and hides the dock. Uses the built-in nodes and the real OpenGL widget (Mesa under
// xvfb-run).
#include <QAction>
#include <QDockWidget>
#include <QSettings>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>

#include "main_window.h"

using namespace mg;

namespace {

// Standard deviation of the luminance: a blank (one-colour) picture gives 0.
double spread(const QImage& image) {
    double sum = 0.0, sum2 = 0.0;
    const double n = double(image.width()) * image.height();
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const double l = qGray(image.pixel(x, y));
            sum += l;
            sum2 += l * l;
        }
    const double mean = sum / n;
    return std::sqrt(std::max(0.0, sum2 / n - mean * mean));
}

// Fraction of pixels whose grey level differs by more than 8.
double changed(const QImage& a, const QImage& b) {
    if (a.size() != b.size()) return 1.0;
    int count = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            count += std::abs(qGray(a.pixel(x, y)) - qGray(b.pixel(x, y))) > 8;
    return double(count) / (double(a.width()) * a.height());
}

}  // namespace

class TestEditorViewport3d : public QObject {
    Q_OBJECT
    QTemporaryDir home_;

private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true);
        QCoreApplication::setOrganizationName("MesoGraphTest");
        QCoreApplication::setApplicationName("mesograph-test-3d");
        QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, home_.path());
    }

    void selectingHeightfieldNode_showsItInTheDock() {
        MainWindow w;
        w.askUnsaved = [](const QString&) { return QMessageBox::Discard; };
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        QDockWidget* dock = w.viewport3dDock();
        QVERIFY(dock && dock->isVisible());
        ViewportPanel* panel = w.viewport3d();
        QCOMPARE(panel->shownKind(), QString());
        const QImage empty = panel->viewport()->grabFramebuffer();
        QVERIFY(!empty.isNull());

        w.model()->setSettings(128, 0);
        QString density, sites;
        QVERIFY(w.model()->addNode("density.perlin", {0, 0}, &density).isEmpty());
        QVERIFY(w.model()->setParam(density, "scale", 8ll).isEmpty());
        QVERIFY(w.model()->addNode("sites.polyline", {300, 0}, &sites).isEmpty());

        // Select the density node as a user does: its output is evaluated, then shown in 3D.
        w.scene()->selectNodes({density});
        QTRY_COMPARE_WITH_TIMEOUT(panel->shownKind(), QString("heightfield"), 30000);
        QVERIFY(panel->caption().contains(density + ".density"));
        const QImage shown = panel->viewport()->grabFramebuffer();
        QVERIFY(spread(shown) > 10.0);          // not blank
        QVERIFY(changed(empty, shown) > 0.05);  // and the heightfield changed the picture

        // A site set has no 3D preview: the mesh goes flat and the caption says why.
        w.scene()->selectNodes({sites});
        QTRY_VERIFY_WITH_TIMEOUT(panel->caption().contains("no 3D preview"), 30000);
        QCOMPARE(panel->shownKind(), QString());

        // The View menu entry hides and shows the dock.
        QAction* toggle = dock->toggleViewAction();
        QVERIFY(toggle->isChecked());
        toggle->trigger();
        QVERIFY(!dock->isVisible());
        toggle->trigger();
        QVERIFY(dock->isVisible());
    }

    void selectingBtfNode_showsBtfShading() {
        MainWindow w;
        w.askUnsaved = [](const QString&) { return QMessageBox::Discard; };
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        ViewportPanel* panel = w.viewport3d();
        w.model()->setSettings(16, 0);
        QString density, acquire;
        w.model()->addNode("density.perlin", {0, 0}, &density);
        w.model()->addNode("btf.acquire", {300, 0}, &acquire);
        QVERIFY(w.model()->setParam(acquire, "sampling", std::string("small")).isEmpty());
        QVERIFY(w.model()->connectPorts({GraphModel::s(density), "density"},
                                        {GraphModel::s(acquire), "height"})
                    .isEmpty());
        w.scene()->selectNodes({acquire});
        QTRY_COMPARE_WITH_TIMEOUT(panel->shownKind(), QString("btf"), 60000);
        QVERIFY(!panel->isBuildingModel());
        QVERIFY(spread(panel->viewport()->grabFramebuffer()) > 5.0);
    }
};

QTEST_MAIN(TestEditorViewport3d)
#include "test_editor_viewport3d.moc"

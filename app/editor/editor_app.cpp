#include "editor_app.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QPalette>
#include <QStyleFactory>
#include <QEventLoop>
#include <QTimer>
#include <cstdio>

#include "graph/atomic_file.h"
#include "main_window.h"

namespace mg {

namespace {

// A dark Fusion theme: images and thumbnails read better on dark grey, as in other node tools.
void applyDarkTheme(QApplication& app) {
    app.setStyle(QStyleFactory::create(QStringLiteral("Fusion")));
    QPalette p;
    const QColor window(45, 46, 51), base(32, 33, 37), text(220, 220, 222), accent(230, 150, 50);
    p.setColor(QPalette::Window, window);
    p.setColor(QPalette::WindowText, text);
    p.setColor(QPalette::Base, base);
    p.setColor(QPalette::AlternateBase, window);
    p.setColor(QPalette::ToolTipBase, base);
    p.setColor(QPalette::ToolTipText, text);
    p.setColor(QPalette::Text, text);
    p.setColor(QPalette::Button, window);
    p.setColor(QPalette::ButtonText, text);
    p.setColor(QPalette::Highlight, accent);
    p.setColor(QPalette::HighlightedText, Qt::black);
    p.setColor(QPalette::Link, accent);
    p.setColor(QPalette::Disabled, QPalette::Text, QColor(120, 120, 120));
    p.setColor(QPalette::Disabled, QPalette::ButtonText, QColor(120, 120, 120));
    p.setColor(QPalette::Disabled, QPalette::WindowText, QColor(120, 120, 120));
    app.setPalette(p);
}

void fail(const QString& message) {
    std::fprintf(stderr, "mesograph: %s\n", message.toLocal8Bit().constData());
}

}  // namespace

int runEditor(int argc, char** argv) {
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("MesoGraph"));
    QApplication::setApplicationName(QStringLiteral("mesograph"));
    QApplication::setApplicationVersion(QStringLiteral("0.1.0"));
    applyDarkTheme(app);

    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral("MesoGraph node editor"));
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument(QStringLiteral("graph"), QStringLiteral("A .mgraph file to open"),
                                 QStringLiteral("[GRAPH]"));
    QCommandLineOption view(QStringLiteral("view"), QStringLiteral("Show NODE.PORT in the 2D view"),
                            QStringLiteral("NODE.PORT"));
    QCommandLineOption shot(QStringLiteral("screenshot"),
                            QStringLiteral("Wait for the evaluation, save the window to FILE.png, quit"),
                            QStringLiteral("FILE.png"));
    QCommandLineOption size(QStringLiteral("window-size"),
                            QStringLiteral("Window size for the screenshot (default 1440x900)"),
                            QStringLiteral("WxH"), QStringLiteral("1440x900"));
    QCommandLineOption timeout(QStringLiteral("timeout"),
                               QStringLiteral("Seconds to wait for the evaluation (default 300)"),
                               QStringLiteral("SECONDS"), QStringLiteral("300"));
    QCommandLineOption noThumbs(QStringLiteral("no-thumbnails"), QStringLiteral("Hide node thumbnails"));
    parser.addOptions({view, shot, size, timeout, noThumbs});
    parser.process(app);

    const QStringList args = parser.positionalArguments();
    if (args.size() > 1) {
        fail(QStringLiteral("expected at most one graph file, got %1").arg(args.size()));
        return 1;
    }
    const bool screenshot = parser.isSet(shot);
    const QStringList wh = parser.value(size).split('x');
    if (wh.size() != 2 || wh[0].toInt() <= 0 || wh[1].toInt() <= 0) {
        fail(QStringLiteral("--window-size expects WxH, e.g. 1440x900"));
        return 1;
    }

    MainWindow window;
    if (parser.isSet(noThumbs)) window.evaluator()->setThumbnailsEnabled(false);
    if (!args.isEmpty()) {
        const QString problem = window.openFile(args.front());
        if (!problem.isEmpty()) {
            fail(problem);
            if (screenshot) return 1;
        }
    }
    if (parser.isSet(view)) {
        const QString problem = window.viewPort(parser.value(view));
        if (!problem.isEmpty()) {
            fail(problem);
            if (screenshot) return 1;
        }
    }
    window.resize(wh[0].toInt(), wh[1].toInt());
    window.show();

    if (!screenshot) {
        QTimer::singleShot(0, &window, [&window] {
            window.view()->frameAll();
            window.offerRecovery();
        });
        return app.exec();
    }

    // Screenshot: lay out, frame the graph, wait for the evaluation (no fixed sleep).
    QCoreApplication::processEvents();
    window.view()->frameAll();
    if (!window.waitForEvaluation(parser.value(timeout).toInt() * 1000)) {
        fail(QStringLiteral("the evaluation did not finish within %1 s").arg(parser.value(timeout)));
        return 2;
    }
    // A BTF in the 3D dock builds its shading model on a worker: wait for that as well.
    if (window.viewport3d()->isBuildingModel()) {
        QEventLoop loop;
        QObject::connect(window.viewport3d(), &ViewportPanel::shown, &loop, &QEventLoop::quit);
        QTimer::singleShot(parser.value(timeout).toInt() * 1000, &loop, &QEventLoop::quit);
        loop.exec();
    }
    window.view()->frameAll();
    const QImage image = window.screenshot();
    const QString out = parser.value(shot);
    try {
        writeViaTempFile(out.toStdString(), [&](const std::filesystem::path& tmp) {
            if (!image.save(QString::fromStdString(tmp.string()), "PNG"))
                throw Error("cannot write '" + out.toStdString() + "'");
        });
    } catch (const std::exception& e) {
        fail(QString::fromUtf8(e.what()));
        return 3;
    }
    // Not an unsaved session: nothing to recover.
    window.model()->markSaved();
    window.close();
    return 0;
}

}  // namespace mg

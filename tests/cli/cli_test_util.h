#pragma once
// Shared by the CLI suites: run the real mesograph-cli binary and look at what it did.
#include <QJsonDocument>
#include <QProcess>
#include <QString>
#include <QStringList>
#include <QTest>
#include <string>

#include "graph/atomic_file.h"

namespace mg::clitest {

struct CliRun {
    int exitCode = -1;
    QString out;  // stdout
    QString err;  // stderr
};

inline QString cliPath() { return QStringLiteral(MG_BIN_DIR "/mesograph-cli"); }

// Runs mesograph-cli with `args` (in `workDir` when given) and waits for it to finish.
inline CliRun runCli(const QStringList& args, const QString& workDir = {}) {
    QProcess p;
    if (!workDir.isEmpty()) p.setWorkingDirectory(workDir);
    p.start(cliPath(), args);
    CliRun r;
    if (!p.waitForStarted(10000)) {
        r.err = "could not start " + cliPath() + ": " + p.errorString();
        return r;
    }
    p.waitForFinished(300000);
    r.out = QString::fromUtf8(p.readAllStandardOutput());
    r.err = QString::fromUtf8(p.readAllStandardError());
    r.exitCode = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    return r;
}

// "exit 2, stderr: ..." — what QVERIFY2 shows when an exit code is not the expected one.
inline QByteArray describe(const CliRun& r) {
    return ("exit " + QString::number(r.exitCode) + "\n--- stdout:\n" + r.out +
            "\n--- stderr:\n" + r.err)
        .toUtf8();
}

inline void writeText(const QString& path, const std::string& text) {
    writeFileAtomic(path.toStdString(), text);
}

// Parses JSON text; fails the calling test (through the returned null document) otherwise.
inline QJsonDocument parseJson(const QString& text, QString* error) {
    QJsonParseError e;
    QJsonDocument doc = QJsonDocument::fromJson(text.toUtf8(), &e);
    if (e.error != QJsonParseError::NoError)
        *error = e.errorString() + " at offset " + QString::number(e.offset);
    return doc;
}

}  // namespace mg::clitest

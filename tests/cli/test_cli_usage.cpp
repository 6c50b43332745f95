// mesograph-cli's command line itself: help, version, and exit code 2 with a message on
// stderr for every kind of bad usage.
#include <QTemporaryDir>
#include <QTest>

#include "cli_test_util.h"

using namespace mg::clitest;

class TestCliUsage : public QObject {
    Q_OBJECT

    QTemporaryDir tmp_;
    QString graph_;

    void expectUsageError(const QStringList& args, const QString& mentioned) {
        const CliRun r = runCli(args);
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.startsWith("mesograph-cli: error: "), describe(r));
        QVERIFY2(r.err.contains(mentioned), describe(r));
        QVERIFY2(r.out.isEmpty(), describe(r));
    }

private slots:
    void initTestCase() {
        QVERIFY(tmp_.isValid());
        graph_ = tmp_.filePath("empty.mgraph");
        writeText(graph_, R"({"format": "mesograph-graph", "version": 1, "nodes": []})");
    }

    void helpListsEveryCommand() {
        for (const QStringList& args : {QStringList{"--help"}, QStringList{"help"}}) {
            const CliRun r = runCli(args);
            QVERIFY2(r.exitCode == 0, describe(r));
            QVERIFY(r.out.startsWith("usage: mesograph-cli COMMAND"));
            for (const char* command : {"eval", "info", "nodes"})
                QVERIFY2(r.out.contains(QString("\n  ") + command + " "), describe(r));
            QVERIFY(r.out.contains("exit codes: 0 success, 1 evaluation failed, 2 bad usage"));
        }
    }

    void commandHelp() {
        CliRun r = runCli({"help", "eval"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY(r.out.startsWith("usage: mesograph-cli eval GRAPH -o DIR"));
        for (const char* option : {"--set", "--write", "--size", "--seed", "--threads", "--report",
                                   "--quiet"})
            QVERIFY2(r.out.contains(option), option);
        r = runCli({"info", "--help"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY(r.out.startsWith("usage: mesograph-cli info GRAPH [--json]"));
        r = runCli({"nodes", "-h"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY(r.out.startsWith("usage: mesograph-cli nodes"));
    }

    void version() {
        const CliRun r = runCli({"--version"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY2(r.out.startsWith("mesograph-cli " MG_TEST_VERSION " (graph format 1)"),
                 describe(r));
    }

    void noArgumentsPrintsUsageAndFails() {
        const CliRun r = runCli({});
        QCOMPARE(r.exitCode, 2);
        QVERIFY(r.err.startsWith("usage: mesograph-cli"));
        QVERIFY(r.out.isEmpty());
    }

    void badUsageExitsTwo() {
        expectUsageError({"frobnicate"}, "unknown command 'frobnicate'");
        expectUsageError({"help", "frobnicate"}, "unknown command 'frobnicate'");
        expectUsageError({"eval"}, "missing GRAPH");
        expectUsageError({"eval", graph_}, "missing -o DIR");
        expectUsageError({"eval", graph_, "-o"}, "-o needs a value");
        expectUsageError({"eval", graph_, "-o", tmp_.filePath("o"), "--bogus"},
                         "unknown option '--bogus'");
        expectUsageError({"eval", graph_, graph_, "-o", tmp_.filePath("o")},
                         "unexpected argument");
        expectUsageError({"eval", graph_, "-o", tmp_.filePath("o"), "--size", "0"},
                         "--size: 0 is outside [1, 16384]");
        expectUsageError({"eval", graph_, "-o", tmp_.filePath("o"), "--size", "big"},
                         "--size: expected an integer, got 'big'");
        expectUsageError({"eval", graph_, "-o", tmp_.filePath("o"), "--threads", "-3"},
                         "--threads");
        expectUsageError({"eval", graph_, "-o", tmp_.filePath("o"), "--seed", "1.5"}, "--seed");
        expectUsageError({"eval", graph_, "-o", tmp_.filePath("o"), "--set", "novalue"},
                         "--set: expected KEY=VALUE, got 'novalue'");
        expectUsageError({"eval", graph_, "--write", "noport=x.exr"},
                         "--write: expected NODE.PORT=FILE");
        expectUsageError({"eval", graph_, "--write", "ghost.out=x.exr"}, "no node 'ghost'");
        expectUsageError({"info"}, "missing GRAPH");
        expectUsageError({"info", graph_, "--yaml"}, "unknown option '--yaml'");
        expectUsageError({"info", tmp_.filePath("missing.mgraph")}, "missing.mgraph");
        expectUsageError({"nodes", "extra"}, "unexpected argument 'extra'");
        expectUsageError({"nodes", "--json", "--markdown"}, "exclude each other");
    }

    void graphWithoutOutputsWarnsAndSucceeds() {
        const CliRun r = runCli({"eval", graph_, "-o", tmp_.filePath("nothing")});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY2(r.err.contains("warning: ") && r.err.contains("nothing to do"), describe(r));
        QVERIFY(r.out.isEmpty());
    }

    void loadWarningsGoToStderr() {
        const QString g = tmp_.filePath("future.mgraph");
        writeText(g, R"({"format": "mesograph-graph", "version": 1, "nodes": [],
                         "comment": "from a newer version"})");
        const CliRun r = runCli({"info", g});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY2(r.err.contains("mesograph-cli: warning: ") && r.err.contains("'comment'"),
                 describe(r));
    }
};

QTEST_GUILESS_MAIN(TestCliUsage)
#include "test_cli_usage.moc"

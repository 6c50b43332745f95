// docs/nodes.md is generated from the registry (`mesograph-cli nodes --markdown`, through
// scripts/gen-node-docs.sh); this suite fails when the page and the registry drift apart.
#include <QTest>
#include <algorithm>

#include "cli_test_util.h"

using namespace mg::clitest;

class TestNodeDocs : public QObject {
    Q_OBJECT

private slots:
    void nodeReferenceIsUpToDate() {
        const CliRun r = runCli({"nodes", "--markdown"});
        QVERIFY2(r.exitCode == 0, describe(r));
        const std::string generated = r.out.toStdString();
        std::string committed;
        try {
            committed = mg::readFile(MG_SOURCE_DIR "/docs/nodes.md");
        } catch (const std::exception& e) {
            QFAIL(qPrintable(QString("docs/nodes.md is missing (%1): run scripts/gen-node-docs.sh")
                                 .arg(e.what())));
        }
        if (committed != generated) {
            // Point at the first line that differs, so the failure says what changed.
            size_t i = 0;
            while (i < committed.size() && i < generated.size() && committed[i] == generated[i])
                ++i;
            const int line = int(std::count(committed.begin(), committed.begin() + i, '\n')) + 1;
            auto lineAt = [](const std::string& s, size_t pos) {
                const size_t start = s.rfind('\n', pos == 0 ? 0 : pos - 1);
                const size_t from = start == std::string::npos ? 0 : start + 1;
                const std::string line = s.substr(from, s.find('\n', from) - from);
                return line.empty() ? std::string("(empty line)") : line;
            };
            QFAIL(qPrintable(QString("docs/nodes.md is out of date: run scripts/gen-node-docs.sh\n"
                                     "first difference at line %1:\n  docs:      %2\n"
                                     "  generated: %3")
                                 .arg(line)
                                 .arg(QString::fromStdString(lineAt(committed, i)))
                                 .arg(QString::fromStdString(lineAt(generated, i)))));
        }
    }
};

QTEST_GUILESS_MAIN(TestNodeDocs)
#include "test_node_docs.moc"

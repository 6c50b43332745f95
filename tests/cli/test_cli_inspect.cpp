// mesograph-cli info and nodes, run as a real process: the JSON parses, carries the contract
// fields and agrees with the graph file and with the registry the binary was built with.
#include <QJsonArray>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QTest>

#include "cli_test_util.h"
#include "graph/graph_file.h"
#include "nodes/register_all.h"

using namespace mg;
using namespace mg::clitest;

namespace {

const char* const kGraph = R"({
  "format": "mesograph-graph", "version": 1,
  "settings": {"size": 64, "seed": 11},
  "nodes": [
    {"id": "base", "type": "height.constant", "name": "Base", "params": {"value": 0.75}},
    {"id": "soft", "type": "height.blur", "params": {"radius": 3}},
    {"id": "inv", "type": "height.invert"},
    {"id": "out", "type": "io.image_write", "params": {"filename": "h.png", "depth": "16"}}
  ],
  "connections": [
    {"from": "base.out", "to": "soft.in"},
    {"from": "soft.out", "to": "out.image"},
    {"from": "soft.out", "to": "inv.in"}
  ],
  "exposed": [{"node": "soft", "param": "radius", "name": "softness"}]
})";

// JSON value for a parameter value, as the CLI prints it.
QJsonValue expectedJson(const ParamValue& v) {
    if (auto b = std::get_if<bool>(&v)) return *b;
    if (auto i = std::get_if<long long>(&v)) return double(*i);
    if (auto d = std::get_if<double>(&v)) return *d;
    if (auto s = std::get_if<std::string>(&v)) return QString::fromStdString(*s);
    if (auto p = std::get_if<glm::dvec2>(&v)) return QJsonArray{p->x, p->y};
    const auto& c = std::get<glm::dvec4>(v);
    return QJsonArray{c.r, c.g, c.b, c.a};
}

QJsonValue optionalJson(const std::optional<double>& v) {
    return v ? QJsonValue(*v) : QJsonValue(QJsonValue::Null);
}

}  // namespace

class TestCliInspect : public QObject {
    Q_OBJECT

    QTemporaryDir tmp_;
    QString graphPath_;

private slots:
    void initTestCase() {
        QVERIFY(tmp_.isValid());
        graphPath_ = tmp_.filePath("inspect.mgraph");
        writeText(graphPath_, kGraph);
    }

    void infoJsonListsNodesExposedOutputs() {
        const CliRun r = runCli({"info", graphPath_, "--json"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QString error;
        const QJsonObject j = parseJson(r.out, &error).object();
        QVERIFY2(error.isEmpty(), qPrintable(error));

        QCOMPARE(j["graph"].toString(), graphPath_);
        QCOMPARE(j["settings"].toObject()["size"].toInt(), 64);
        QCOMPARE(j["settings"].toObject()["seed"].toInt(), 11);

        const QJsonArray nodes = j["nodes"].toArray();
        QCOMPARE(nodes.size(), 4);
        QCOMPARE(nodes[0].toObject()["id"].toString(), QString("base"));
        QCOMPARE(nodes[0].toObject()["type"].toString(), QString("height.constant"));
        QCOMPARE(nodes[0].toObject()["name"].toString(), QString("Base"));
        QCOMPARE(nodes[0].toObject()["params"].toObject()["value"].toDouble(), 0.75);
        // Every parameter is listed, defaults included.
        QCOMPARE(nodes[0].toObject()["params"].toObject()["size"].toInt(), 0);
        QCOMPARE(nodes[1].toObject()["params"].toObject()["radius"].toDouble(), 3.0);
        QCOMPARE(nodes[3].toObject()["params"].toObject()["depth"].toString(), QString("16"));
        QCOMPARE(nodes[3].toObject()["output_node"].toBool(), true);

        QCOMPARE(j["connections"].toArray().size(), 3);

        const QJsonArray exposed = j["exposed"].toArray();
        QCOMPARE(exposed.size(), 1);
        const QJsonObject e = exposed[0].toObject();
        QCOMPARE(e["name"].toString(), QString("softness"));
        QCOMPARE(e["node"].toString(), QString("soft"));
        QCOMPARE(e["param"].toString(), QString("radius"));
        QCOMPARE(e["type"].toString(), QString("float"));
        QCOMPARE(e["value"].toDouble(), 3.0);
        const ParamSpec& radius = *builtinRegistry().find("height.blur")->param("radius");
        QCOMPARE(e["default"], expectedJson(radius.defaultValue));
        QCOMPARE(e["min"], optionalJson(radius.min));
        QCOMPARE(e["max"], optionalJson(radius.max));

        // Outputs: inv.out (unconnected) and out.image (an output node), in graph order.
        const QJsonArray outputs = j["outputs"].toArray();
        QCOMPARE(outputs.size(), 2);
        QCOMPARE(outputs[0].toObject()["node"].toString(), QString("inv"));
        QCOMPARE(outputs[0].toObject()["port"].toString(), QString("out"));
        QCOMPARE(outputs[0].toObject()["type"].toString(), QString("image"));
        QCOMPARE(outputs[0].toObject()["output_node"].toBool(), false);
        QCOMPARE(outputs[1].toObject()["node"].toString(), QString("out"));
        QCOMPARE(outputs[1].toObject()["port"].toString(), QString("image"));
        QCOMPARE(outputs[1].toObject()["output_node"].toBool(), true);
    }

    void infoTextListsTheSameThings() {
        const CliRun r = runCli({"info", graphPath_});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY2(r.out.contains("settings  size 64, seed 11"), describe(r));
        QVERIFY2(r.out.contains("nodes (4)"), describe(r));
        QVERIFY2(r.out.contains("  base  height.constant  \"Base\""), describe(r));
        QVERIFY2(r.out.contains("      value = 0.75"), describe(r));
        QVERIFY2(r.out.contains("  base.out -> soft.in"), describe(r));
        QVERIFY2(r.out.contains("  softness  soft.radius  float = 3  (default"), describe(r));
        QVERIFY2(r.out.contains("outputs (2)"), describe(r));
        QVERIFY2(r.out.contains("  out.image  image  (output node)"), describe(r));
    }

    void infoOfBadGraphIsBadInput() {
        const QString bad = tmp_.filePath("bad.mgraph");
        writeText(bad, "{\"format\": \"mesograph-graph\", \"version\": 1, \"nodes\": [");
        const CliRun r = runCli({"info", bad, "--json"});
        QVERIFY2(r.exitCode == 2, describe(r));
        QVERIFY2(r.err.contains(bad + ":1:"), describe(r));
        QVERIFY2(r.out.isEmpty(), describe(r));
    }

    void nodesJsonMatchesTheRegistry() {
        const CliRun r = runCli({"nodes", "--json"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QString error;
        const QJsonArray list = parseJson(r.out, &error).array();
        QVERIFY2(error.isEmpty(), qPrintable(error));

        const auto defs = builtinRegistry().all();
        QVERIFY2(!defs.empty(), "the built-in registry should not be empty");
        QCOMPARE(list.size(), qsizetype(defs.size()));
        for (size_t i = 0; i < defs.size(); ++i) {
            const NodeDef& def = *defs[i];
            const QJsonObject n = list[qsizetype(i)].toObject();
            const QString where = QString::fromStdString(def.type);
            QCOMPARE(n["type"].toString(), where);
            QCOMPARE(n["label"].toString(), QString::fromStdString(def.label));
            QVERIFY2(n["category"].isString() && n["description"].isString(), qPrintable(where));
            QCOMPARE(n["version"].toInt(), def.version);
            QCOMPARE(n["output_node"].toBool(), def.isOutput);

            const QJsonArray inputs = n["inputs"].toArray();
            QCOMPARE(inputs.size(), qsizetype(def.inputs.size()));
            for (size_t k = 0; k < def.inputs.size(); ++k) {
                const QJsonObject p = inputs[qsizetype(k)].toObject();
                QCOMPARE(p["name"].toString(), QString::fromStdString(def.inputs[k].name));
                QCOMPARE(p["type"].toString(),
                         QString::fromStdString(std::string(portTypeName(def.inputs[k].type))));
                QCOMPARE(p["optional"].toBool(), def.inputs[k].optional);
                QVERIFY(p["description"].isString());
            }
            const QJsonArray outputs = n["outputs"].toArray();
            QCOMPARE(outputs.size(), qsizetype(def.outputs.size()));
            for (size_t k = 0; k < def.outputs.size(); ++k) {
                const QJsonObject p = outputs[qsizetype(k)].toObject();
                QCOMPARE(p["name"].toString(), QString::fromStdString(def.outputs[k].name));
                QCOMPARE(p["type"].toString(),
                         QString::fromStdString(std::string(portTypeName(def.outputs[k].type))));
            }
            const QJsonArray params = n["params"].toArray();
            QCOMPARE(params.size(), qsizetype(def.params.size()));
            for (size_t k = 0; k < def.params.size(); ++k) {
                const ParamSpec& spec = def.params[k];
                const QJsonObject p = params[qsizetype(k)].toObject();
                const QString at = where + "." + QString::fromStdString(spec.name);
                QCOMPARE(p["name"].toString(), QString::fromStdString(spec.name));
                QCOMPARE(p["label"].toString(), QString::fromStdString(spec.label));
                QCOMPARE(p["type"].toString(),
                         QString::fromStdString(std::string(paramTypeName(spec.type))));
                QVERIFY2(p["default"] == expectedJson(spec.defaultValue), qPrintable(at));
                QVERIFY2(p["min"] == optionalJson(spec.min), qPrintable(at));
                QVERIFY2(p["max"] == optionalJson(spec.max), qPrintable(at));
                QVERIFY2(p["soft_min"] == optionalJson(spec.softMin), qPrintable(at));
                QVERIFY2(p["soft_max"] == optionalJson(spec.softMax), qPrintable(at));
                QCOMPARE(p["choices"].toArray().size(), qsizetype(spec.choices.size()));
                for (size_t c = 0; c < spec.choices.size(); ++c)
                    QCOMPARE(p["choices"].toArray()[qsizetype(c)].toString(),
                             QString::fromStdString(spec.choices[c]));
                QCOMPARE(p["hint"].toString(),
                         QString::fromStdString(std::string(uiHintName(spec.hint))));
                QVERIFY(p["description"].isString());
            }
        }
    }

    void nodesListingNamesEveryType() {
        const CliRun r = runCli({"nodes"});
        QVERIFY2(r.exitCode == 0, describe(r));
        for (const NodeDef* def : builtinRegistry().all())
            QVERIFY2(r.out.contains("  " + QString::fromStdString(def->type) + " "),
                     qPrintable(QString::fromStdString(def->type)));
        QVERIFY(r.out.contains(QString::number(builtinRegistry().all().size()) + " node types"));
    }

    void nodesMarkdownHasASectionPerType() {
        const CliRun r = runCli({"nodes", "--markdown"});
        QVERIFY2(r.exitCode == 0, describe(r));
        QVERIFY(r.out.startsWith("# Node reference\n"));
        for (const NodeDef* def : builtinRegistry().all())
            QVERIFY2(r.out.contains("### `" + QString::fromStdString(def->type) + "` — "),
                     qPrintable(QString::fromStdString(def->type)));
        // A parameter row: name, type, default, hard range; slider range.
        QVERIFY2(r.out.contains("| `radius` | float | `2` | [0, 1024]; slider 0 to 32 |"),
                 qPrintable(r.out.left(2000)));
    }
};

QTEST_GUILESS_MAIN(TestCliInspect)
#include "test_cli_inspect.moc"

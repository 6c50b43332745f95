#include "graph_file.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <cmath>
#include <set>

#include "atomic_file.h"

namespace mg {
namespace {

std::string str(const QString& s) { return s.toStdString(); }
QString qs(const std::string& s) { return QString::fromStdString(s); }

// Error carrying a JSON path; the loader prefixes the source name.
Error at(const std::string& path, const std::string& message) {
    return Error(path + ": " + message);
}

std::string jsonTypeName(const QJsonValue& v) {
    switch (v.type()) {
        case QJsonValue::Null: return "null";
        case QJsonValue::Bool: return "a boolean";
        case QJsonValue::Double: return "a number";
        case QJsonValue::String: return "a string";
        case QJsonValue::Array: return "an array";
        case QJsonValue::Object: return "an object";
        default: return "nothing";
    }
}

QJsonObject requireObject(const QJsonValue& v, const std::string& path) {
    if (!v.isObject()) throw at(path, "expected an object, found " + jsonTypeName(v));
    return v.toObject();
}
QJsonArray requireArray(const QJsonValue& v, const std::string& path) {
    if (!v.isArray()) throw at(path, "expected an array, found " + jsonTypeName(v));
    return v.toArray();
}
std::string requireString(const QJsonValue& v, const std::string& path) {
    if (!v.isString()) throw at(path, "expected a string, found " + jsonTypeName(v));
    return str(v.toString());
}
double requireNumber(const QJsonValue& v, const std::string& path) {
    if (!v.isDouble()) throw at(path, "expected a number, found " + jsonTypeName(v));
    return v.toDouble();
}

std::vector<double> requireNumbers(const QJsonValue& v, const std::string& path, size_t minCount,
                                   size_t maxCount) {
    QJsonArray a = requireArray(v, path);
    if (size_t(a.size()) < minCount || size_t(a.size()) > maxCount)
        throw at(path, "expected " +
                           (minCount == maxCount ? std::to_string(minCount)
                                                 : std::to_string(minCount) + " to " +
                                                       std::to_string(maxCount)) +
                           " numbers, found " + std::to_string(a.size()));
    std::vector<double> out;
    for (int i = 0; i < a.size(); ++i)
        out.push_back(requireNumber(a[i], path + "[" + std::to_string(i) + "]"));
    return out;
}

ParamValue paramFromJson(const ParamSpec& spec, const QJsonValue& v, const std::string& path) {
    switch (spec.type) {
        case ParamType::Float: return requireNumber(v, path);
        case ParamType::Int: {
            double d = requireNumber(v, path);
            if (d != std::floor(d) || std::abs(d) > 9.0e15)
                throw at(path, "expected an integer, found " + std::to_string(d));
            return (long long)d;
        }
        case ParamType::Bool:
            if (!v.isBool()) throw at(path, "expected a boolean, found " + jsonTypeName(v));
            return v.toBool();
        case ParamType::Enum:
        case ParamType::String:
        case ParamType::File: return requireString(v, path);
        case ParamType::Vec2: {
            auto n = requireNumbers(v, path, 2, 2);
            return glm::dvec2(n[0], n[1]);
        }
        case ParamType::Color: {
            auto n = requireNumbers(v, path, 3, 4);
            return glm::dvec4(n[0], n[1], n[2], n.size() == 4 ? n[3] : 1.0);
        }
    }
    throw at(path, "unsupported parameter type");
}

QJsonValue paramToJson(const ParamValue& v) {
    if (auto b = std::get_if<bool>(&v)) return *b;
    if (auto i = std::get_if<long long>(&v)) return double(*i);
    if (auto d = std::get_if<double>(&v)) return *d;
    if (auto s = std::get_if<std::string>(&v)) return qs(*s);
    if (auto p = std::get_if<glm::dvec2>(&v)) return QJsonArray{p->x, p->y};
    const auto& c = std::get<glm::dvec4>(v);
    return QJsonArray{c.r, c.g, c.b, c.a};
}

// Splits an object into known keys (returned as-is) and the rest, kept as compact JSON text.
std::string extrasOf(const QJsonObject& o, const std::set<QString>& known, const std::string& path,
                     std::vector<std::string>* warnings) {
    QJsonObject extra;
    for (auto it = o.begin(); it != o.end(); ++it) {
        if (known.count(it.key())) continue;
        extra.insert(it.key(), it.value());
        // "description" (one line for preset browsers) and "editor" (the editor's frames,
        // comments and reroute dots, docs/editor.md) are documented and kept like any extra
        // field, but are not a surprise worth a warning.
        if (warnings && it.key() != "description" && it.key() != "editor")
            warnings->push_back(path + ": unknown field '" + str(it.key()) + "' kept");
    }
    if (extra.isEmpty()) return {};
    return QJsonDocument(extra).toJson(QJsonDocument::Compact).toStdString();
}

void mergeExtras(QJsonObject& o, const std::string& extraJson) {
    if (extraJson.empty()) return;
    QJsonObject extra = QJsonDocument::fromJson(QByteArray::fromStdString(extraJson)).object();
    for (auto it = extra.begin(); it != extra.end(); ++it)
        if (!o.contains(it.key())) o.insert(it.key(), it.value());
}

PortRef portRefFromJson(const QJsonValue& v, const std::string& path) {
    std::string text = requireString(v, path);
    auto ref = PortRef::parse(text);
    if (!ref) throw at(path, "expected 'node.port', found '" + text + "'");
    return *ref;
}

Graph parse(const QJsonObject& root, const NodeRegistry& registry,
            std::vector<std::string>* warnings) {
    Graph g(registry);
    if (!root.contains("format") || root["format"].toString() != "mesograph-graph")
        throw at("format", "not a MesoGraph graph (expected \"format\": \"mesograph-graph\")");
    const double version = requireNumber(root["version"], "version");
    if (version != std::floor(version) || version < 1)
        throw at("version", "expected a positive integer");
    if (version > kGraphFormatVersion)
        throw at("version", "file format version " + std::to_string(int(version)) +
                                " is newer than this MesoGraph understands (" +
                                std::to_string(kGraphFormatVersion) + ")");

    if (root.contains("settings")) {
        QJsonObject s = requireObject(root["settings"], "settings");
        if (s.contains("size")) {
            double size = requireNumber(s["size"], "settings.size");
            if (size != std::floor(size) || size < 1 || size > 16384)
                throw at("settings.size", "expected an integer in [1, 16384]");
            g.settings().workingSize = int(size);
        }
        if (s.contains("seed")) {
            double seed = requireNumber(s["seed"], "settings.seed");
            if (seed != std::floor(seed)) throw at("settings.seed", "expected an integer");
            g.settings().seed = (long long)seed;
        }
    }

    const QJsonArray nodes = requireArray(root["nodes"], "nodes");
    for (int i = 0; i < nodes.size(); ++i) {
        const std::string path = "nodes[" + std::to_string(i) + "]";
        QJsonObject o = requireObject(nodes[i], path);
        const std::string id = requireString(o["id"], path + ".id");
        const std::string type = requireString(o["type"], path + ".type");
        if (!registry.find(type)) throw at(path + ".type", "unknown node type '" + type + "'");
        if (!isValidNodeId(id))
            throw at(path + ".id", "invalid node id '" + id + "' (use letters, digits, '_' and '-')");
        if (g.hasNode(id)) throw at(path + ".id", "duplicate node id '" + id + "'");
        g.addNode(type, id);
        const NodeDef& def = *registry.find(type);
        if (o.contains("name")) g.setName(id, requireString(o["name"], path + ".name"));
        if (o.contains("position")) {
            auto p = requireNumbers(o["position"], path + ".position", 2, 2);
            g.setPosition(id, {p[0], p[1]});
        }
        if (o.contains("params")) {
            QJsonObject params = requireObject(o["params"], path + ".params");
            for (auto it = params.begin(); it != params.end(); ++it) {
                const std::string ppath = path + ".params." + str(it.key());
                const ParamSpec* spec = def.param(str(it.key()));
                if (!spec) {
                    if (warnings)
                        warnings->push_back(ppath + ": node type '" + type +
                                            "' has no such parameter; ignored");
                    continue;
                }
                ParamValue v = paramFromJson(*spec, it.value(), ppath);
                std::string problem = validateParam(*spec, v);
                if (!problem.empty()) throw at(ppath, problem);
                g.setParam(id, spec->name, v);
            }
        }
        g.setExtraJson(id, extrasOf(o, {"id", "type", "name", "position", "params"}, path, warnings));
    }

    if (root.contains("connections")) {
        const QJsonArray conns = requireArray(root["connections"], "connections");
        for (int i = 0; i < conns.size(); ++i) {
            const std::string path = "connections[" + std::to_string(i) + "]";
            QJsonObject o = requireObject(conns[i], path);
            PortRef from = portRefFromJson(o["from"], path + ".from");
            PortRef to = portRefFromJson(o["to"], path + ".to");
            if (!g.hasNode(from.node))
                throw at(path + ".from", "dangling connection: no node '" + from.node + "'");
            if (!g.hasNode(to.node))
                throw at(path + ".to", "dangling connection: no node '" + to.node + "'");
            if (g.sourceOf(to))
                throw at(path + ".to", "input " + to.str() + " is connected twice");
            std::string problem = g.checkConnection(from, to);
            if (!problem.empty()) throw at(path, problem);
            g.connect(from, to);
        }
    }

    if (root.contains("exposed")) {
        const QJsonArray exposed = requireArray(root["exposed"], "exposed");
        for (int i = 0; i < exposed.size(); ++i) {
            const std::string path = "exposed[" + std::to_string(i) + "]";
            QJsonObject o = requireObject(exposed[i], path);
            const std::string node = requireString(o["node"], path + ".node");
            const std::string param = requireString(o["param"], path + ".param");
            const std::string name =
                o.contains("name") ? requireString(o["name"], path + ".name") : std::string();
            if (!g.hasNode(node)) throw at(path + ".node", "no node '" + node + "'");
            try {
                g.expose(node, param, name);
            } catch (const Error& e) {
                throw at(path, e.what());
            }
        }
    }
    g.extraJson() = extrasOf(root, {"format", "version", "settings", "nodes", "connections", "exposed"},
                             "(top level)", warnings);
    return g;
}

}  // namespace

Graph graphFromJson(const std::string& json, const NodeRegistry& registry,
                    const std::string& source, std::vector<std::string>* warnings) {
    QJsonParseError err;
    QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(json), &err);
    if (err.error != QJsonParseError::NoError) {
        // Report line and column, which editors show, rather than a byte offset.
        int line = 1, col = 1;
        for (int i = 0; i < err.offset && i < int(json.size()); ++i) {
            if (json[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
        throw Error(source + ":" + std::to_string(line) + ":" + std::to_string(col) +
                    ": malformed JSON: " + str(err.errorString()));
    }
    if (!doc.isObject()) throw Error(source + ": the top level must be a JSON object");
    std::vector<std::string> localWarnings;
    try {
        Graph g = parse(doc.object(), registry, &localWarnings);
        if (warnings)
            for (auto& w : localWarnings) warnings->push_back(source + ": " + w);
        return g;
    } catch (const Error& e) {
        throw Error(source + ": " + e.what());
    }
}

std::string graphToJson(const Graph& g) {
    QJsonObject root;
    root["format"] = "mesograph-graph";
    root["version"] = kGraphFormatVersion;
    root["settings"] = QJsonObject{{"size", g.settings().workingSize},
                                   {"seed", double(g.settings().seed)}};
    QJsonArray nodes;
    for (const auto& n : g.nodes()) {
        QJsonObject o;
        o["id"] = qs(n.id);
        o["type"] = qs(n.type);
        if (!n.name.empty()) o["name"] = qs(n.name);
        o["position"] = QJsonArray{n.position.x, n.position.y};
        QJsonObject params;
        for (const auto& [name, value] : n.params) params[qs(name)] = paramToJson(value);
        o["params"] = params;
        mergeExtras(o, n.extraJson);
        nodes.append(o);
    }
    root["nodes"] = nodes;
    QJsonArray conns;
    for (const auto& c : g.connections())
        conns.append(QJsonObject{{"from", qs(c.from.str())}, {"to", qs(c.to.str())}});
    root["connections"] = conns;
    QJsonArray exposed;
    for (const auto& e : g.exposed())
        exposed.append(QJsonObject{{"node", qs(e.node)}, {"param", qs(e.param)}, {"name", qs(e.name)}});
    root["exposed"] = exposed;
    mergeExtras(root, g.extraJson());
    return QJsonDocument(root).toJson(QJsonDocument::Indented).toStdString();
}

Graph loadGraph(const std::filesystem::path& path, const NodeRegistry& registry,
                std::vector<std::string>* warnings) {
    Graph g = graphFromJson(readFile(path), registry, path.string(), warnings);
    g.settings().baseDir = std::filesystem::absolute(path).parent_path().string();
    return g;
}

void saveGraph(const Graph& graph, const std::filesystem::path& path) {
    writeFileAtomic(path, graphToJson(graph));
}

}  // namespace mg

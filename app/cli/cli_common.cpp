#include "cli_common.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "graph/cache.h"
#include "graph/evaluator.h"
#include "graph/graph_file.h"
#include "graph/param.h"
#include "nodes/register_all.h"

namespace mg::cli {

void GraphRunArgs::take(ArgReader& r) {
    std::string v;
    if (r.option("--set", v)) {
        sets.push_back(v);
    } else if (r.option("--threads", v)) {
        threads = parseIntOption("--threads", v, 1, 1024);
    } else if (r.nextIsOption()) {
        throw UsageError("unknown option '" + r.peek() + "'");
    } else {
        positional.push_back(r.take());
    }
}

const std::string& GraphRunArgs::graphPath() const {
    if (positional.empty()) throw UsageError("missing GRAPH");
    if (positional.size() > 1) throw UsageError("unexpected argument '" + positional[1] + "'");
    return positional[0];
}

void applySetAssignment(Graph& graph, const std::string& assignment) {
    const auto [name, text] = splitAssignment("--set", assignment);
    const auto target = graph.resolveParam(name);
    if (!target) {
        std::string known;
        for (const auto& e : graph.exposed()) known += (known.empty() ? "" : ", ") + e.name;
        throw Error("--set: unknown parameter '" + name + "' (" +
                    (known.empty() ? std::string("the graph exposes none")
                                   : "exposed: " + known) +
                    "; or use NODE.PARAM)");
    }
    const auto& [node, param] = *target;
    const ParamSpec& spec = *graph.defOf(node).param(param);
    try {
        ParamValue value = parseParamText(spec, text);
        const std::string problem = validateParam(spec, value);
        if (!problem.empty()) throw Error(problem);
        graph.setParam(node, param, value);
    } catch (const Error& e) {
        throw Error("--set " + name + " (" + node + "." + param + ", " +
                    std::string(paramTypeName(spec.type)) + "): " + e.what());
    }
}

glm::dvec2 parseNumberPair(std::string_view option, const std::string& text) {
    std::string t = text;
    for (char& c : t)
        if (c == ',') c = ' ';
    std::istringstream in(t);
    double a, b;
    std::string rest;
    if (!(in >> a >> b) || (in >> rest) || !std::isfinite(a) || !std::isfinite(b))
        throw UsageError(std::string(option) + " expects two numbers A,B, got '" + text + "'");
    return {a, b};
}

void printError(const std::string& message) {
    std::cerr << kProgram << ": error: " << message << std::endl;
}

void printWarning(const std::string& message) {
    std::cerr << kProgram << ": warning: " << message << std::endl;
}

bool ArgReader::nextIsOption() const {
    if (atEnd()) return false;
    const std::string& a = peek();
    return a.size() > 1 && a[0] == '-';
}

bool ArgReader::option(std::string_view name, std::string& value) {
    if (atEnd()) return false;
    const std::string& a = peek();
    if (a == name) {
        if (pos_ + 1 >= args_.size())
            throw UsageError("option " + std::string(name) + " needs a value");
        value = args_[pos_ + 1];
        pos_ += 2;
        return true;
    }
    if (a.size() > name.size() + 1 && a.compare(0, name.size(), name) == 0 &&
        a[name.size()] == '=') {
        value = a.substr(name.size() + 1);
        ++pos_;
        return true;
    }
    return false;
}

bool ArgReader::flag(std::string_view name) {
    if (atEnd() || peek() != name) return false;
    ++pos_;
    return true;
}

Graph loadGraphFile(const std::string& path) {
    std::vector<std::string> warnings;
    Graph graph = loadGraph(path, builtinRegistry(), &warnings);
    for (const auto& w : warnings) printWarning(w);
    return graph;
}

long long parseIntOption(std::string_view option, const std::string& text, long long min,
                         long long max) {
    long long v = 0;
    auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
        throw UsageError(std::string(option) + ": expected an integer, got '" + text + "'");
    if (v < min || v > max)
        throw UsageError(std::string(option) + ": " + text + " is outside [" +
                         std::to_string(min) + ", " + std::to_string(max) + "]");
    return v;
}

std::pair<std::string, std::string> splitAssignment(std::string_view option,
                                                    const std::string& text) {
    const size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
        throw UsageError(std::string(option) + ": expected KEY=VALUE, got '" + text + "'");
    return {text.substr(0, eq), text.substr(eq + 1)};
}

Json& Json::push(Json value) {
    items_.emplace_back(std::string(), std::move(value));
    return *this;
}

Json& Json::set(std::string key, Json value) {
    items_.emplace_back(std::move(key), std::move(value));
    return *this;
}

std::string jsonQuote(std::string_view text) {
    std::string out = "\"";
    for (unsigned char c : text) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (c < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else {
                    out += char(c);  // UTF-8 passes through unchanged
                }
        }
    }
    return out + "\"";
}

namespace {

constexpr size_t kInlineWidth = 96;

std::string numberText(double v) {
    if (!std::isfinite(v)) return "null";  // JSON has no NaN or infinity
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest form that round-trips
    return std::string(buf, r.ptr);
}

}  // namespace

void Json::dumpTo(std::string& out, int indent) const {
    const std::string pad(size_t(indent + 2), ' ');
    switch (kind_) {
        case Kind::Null: out += "null"; return;
        case Kind::Bool: out += bool_ ? "true" : "false"; return;
        case Kind::Number: out += numberText(number_); return;
        case Kind::String: out += jsonQuote(string_); return;
        case Kind::Array:
        case Kind::Object: {
            const bool isObject = kind_ == Kind::Object;
            if (items_.empty()) {
                out += isObject ? "{}" : "[]";
                return;
            }
            // Containers of scalars that fit a line ([x, y], colours, one report entry) stay
            // on one line; the rest get one item per line.
            bool flat = true;
            for (const auto& item : items_)
                if (item.second.kind_ == Kind::Array || item.second.kind_ == Kind::Object)
                    flat = false;
            if (flat) {
                std::string line = isObject ? "{" : "[";
                for (size_t i = 0; i < items_.size(); ++i) {
                    if (i) line += ", ";
                    if (isObject) line += jsonQuote(items_[i].first) + ": ";
                    items_[i].second.dumpTo(line, indent);
                }
                line += isObject ? "}" : "]";
                if (indent + line.size() <= kInlineWidth) {
                    out += line;
                    return;
                }
            }
            out += isObject ? "{\n" : "[\n";
            for (size_t i = 0; i < items_.size(); ++i) {
                out += pad;
                if (isObject) out += jsonQuote(items_[i].first) + ": ";
                items_[i].second.dumpTo(out, indent + 2);
                out += i + 1 < items_.size() ? ",\n" : "\n";
            }
            out += std::string(size_t(indent), ' ');
            out += isObject ? "}" : "]";
            return;
        }
    }
}

std::string Json::dump() const {
    std::string out;
    dumpTo(out, 0);
    return out;
}

Json paramValueJson(const ParamValue& value) {
    if (auto b = std::get_if<bool>(&value)) return Json(*b);
    if (auto i = std::get_if<long long>(&value)) return Json(*i);
    if (auto d = std::get_if<double>(&value)) return Json(*d);
    if (auto s = std::get_if<std::string>(&value)) return Json(*s);
    if (auto p = std::get_if<glm::dvec2>(&value)) return Json::array().push(p->x).push(p->y);
    const auto& c = std::get<glm::dvec4>(value);
    return Json::array().push(c.r).push(c.g).push(c.b).push(c.a);
}

Json optionalNumberJson(const std::optional<double>& value) {
    return value ? Json(*value) : Json();
}

DataPtr evaluateGraphOutput(const std::string& graphPath, const std::string& portText,
                            const std::vector<std::string>& sets, PortType* type) {
    Graph graph = loadGraphFile(graphPath);
    for (const auto& assignment : sets) applySetAssignment(graph, assignment);
    const auto port = PortRef::parse(portText);
    if (!port) throw UsageError("--output: expected NODE.PORT, got '" + portText + "'");
    if (!graph.hasNode(port->node))
        throw Error("--output " + portText + ": the graph has no node '" + port->node + "'");
    const NodeDef& def = graph.defOf(port->node);
    const PortSpec* spec = def.output(port->port);
    if (!spec) {
        std::string known;
        for (const auto& out : def.outputs) known += (known.empty() ? "" : ", ") + out.name;
        throw Error("--output " + portText + ": node '" + port->node + "' (" + def.type +
                    ") has no output '" + port->port +
                    "' (outputs: " + (known.empty() ? "none" : known) + ")");
    }
    if (type) *type = spec->type;
    ValueCache cache;
    Evaluator eval(graph, cache);
    try {
        return eval.evaluate(*port);
    } catch (const Error& e) {
        throw EvaluationFailed(e.what());
    }
}

}  // namespace mg::cli

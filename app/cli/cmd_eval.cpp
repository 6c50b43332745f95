// `mesograph-cli eval`: load a graph, apply overrides, evaluate its output nodes and --write
// targets, write the files, and report what happened (stdout: the files; stderr: progress and
// errors; --report: JSON).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include "cli_common.h"
#include "graph/atomic_file.h"
#include "graph/evaluator.h"
#include "graph/parallel.h"
#include "nodes/io/output_writer.h"
#include "nodes/io/value_file.h"

namespace mg::cli {
namespace {

const char* const kUsage =
    R"(usage: mesograph-cli eval GRAPH -o DIR [options]

Evaluates GRAPH (.mgraph) and writes every output node's file into DIR, plus each --write
target. The written files are printed on stdout, one per line; progress goes to stderr.

options:
  -o, --output DIR       folder for the output nodes' files (created if missing); may be
                         left out when --write is given, then only the --write targets are
                         evaluated
  --set NAME=VALUE       override a parameter; NAME is an exposed parameter's public name or
                         NODE.PARAM; VALUE as for the parameter's type (1.5, 3, true, median,
                         "0.5,0.5" for vec2, "R,G,B[,A]" for colours); repeatable
  --write NODE.PORT=FILE save one output port directly: .exr/.png for images, .json for site
                         sets (see docs/cli.md); relative to the current folder; repeatable
  --size N               working resolution of generators (overrides the graph's setting)
  --seed S               global seed (overrides the graph's setting)
  --threads N            worker threads (default: all cores); results do not depend on it
  --report FILE.json     write a JSON report: files, per-node time, cache hits, errors
  -q, --quiet            no progress on stderr (errors and warnings are still printed)

exit codes: 0 success, 1 evaluation or writing failed, 2 bad usage or bad input file,
130 interrupted (Ctrl-C; no partial files are left)
)";

struct EvalOptions {
    std::string outDir;
    GraphRunArgs run;  // GRAPH, --set, --threads
    std::vector<std::string> writes;
    std::optional<long long> size, seed;
    std::string reportPath;
    bool quiet = false;
};

EvalOptions parseOptions(const std::vector<std::string>& args) {
    EvalOptions o;
    ArgReader r(args);
    while (!r.atEnd()) {
        std::string v;
        if (r.option("-o", v) || r.option("--output", v)) {
            o.outDir = v;
        } else if (r.option("--write", v)) {
            o.writes.push_back(v);
        } else if (r.option("--size", v)) {
            o.size = parseIntOption("--size", v, 1, 16384);
        } else if (r.option("--seed", v)) {
            o.seed = parseIntOption("--seed", v, std::numeric_limits<long long>::min(),
                                    std::numeric_limits<long long>::max());
        } else if (r.option("--report", v)) {
            o.reportPath = v;
        } else if (r.flag("--quiet") || r.flag("-q")) {
            o.quiet = true;
        } else {
            o.run.take(r);
        }
    }
    o.run.graphPath();  // GRAPH given, and only one
    if (o.outDir.empty() && o.writes.empty())
        throw UsageError("missing -o DIR (or at least one --write NODE.PORT=FILE)");
    return o;
}

struct WriteTarget {
    PortRef port;
    std::string file;
};

WriteTarget parseWrite(const Graph& graph, const std::string& assignment) {
    const auto [portText, file] = splitAssignment("--write", assignment);
    const auto port = PortRef::parse(portText);
    if (!port) throw UsageError("--write: expected NODE.PORT=FILE, got '" + assignment + "'");
    if (!graph.hasNode(port->node))
        throw Error("--write " + portText + ": the graph has no node '" + port->node + "'");
    const NodeDef& def = graph.defOf(port->node);
    if (!def.output(port->port)) {
        std::string known;
        for (const auto& o : def.outputs) known += (known.empty() ? "" : ", ") + o.name;
        throw Error("--write " + portText + ": node '" + port->node + "' (" + def.type +
                    ") has no output '" + port->port + "' (outputs: " +
                    (known.empty() ? "none" : known) + ")");
    }
    if (file.empty()) throw UsageError("--write " + portText + ": missing FILE");
    // A file name the writer will refuse is caught now, not after minutes of computing.
    const PortType type = def.output(port->port)->type;
    try {
        if (type == PortType::Image) imageFormatForPath(file);
        if (type == PortType::SiteSet && std::filesystem::path(file).extension() != ".json")
            throw Error("site sets are written as JSON; give the file a .json extension");
    } catch (const Error& e) {
        throw Error("--write " + portText + ": " + e.what());
    }
    return {*port, file};
}

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Microsecond resolution is all a timing report needs.
double roundMs(double ms) { return std::round(ms * 1000.0) / 1000.0; }

std::string formatMs(double ms) {
    char buf[32];
    std::snprintf(buf, sizeof buf, ms < 10.0 ? "%.2f ms" : "%.1f ms", ms);
    return buf;
}

// Progress lines on stderr: each node's start and finish, and percentages for nodes that report
// progress and run long, throttled so that long runs show life without flooding the terminal.
class ProgressPrinter {
public:
    EvalCallbacks callbacks() {
        EvalCallbacks cb;
        cb.nodeStarted = [this](const std::string& node, const std::string& type) {
            std::lock_guard lock(mutex_);
            running_[node] = Running{Clock::now(), Clock::now(), -100};  // first report due at 1 s
            std::cerr << "  start  " << node << " (" << type << ")" << std::endl;
        };
        cb.progress = [this](const std::string& node, float fraction) {
            std::lock_guard lock(mutex_);  // progress may come from worker threads
            auto it = running_.find(node);
            if (it == running_.end()) return;
            const auto now = Clock::now();
            const int percent = int(std::clamp(fraction, 0.0f, 1.0f) * 100.0f);
            Running& state = it->second;
            if (now - state.start < kFirstReport) return;
            const bool stepped = percent >= state.lastPercent + 10 && now - state.lastPrint >= kMinGap;
            if (!stepped && !(now - state.lastPrint >= kHeartbeat && percent != state.lastPercent))
                return;
            state.lastPrint = now;
            state.lastPercent = percent;
            char line[160];
            std::snprintf(line, sizeof line, "  %3d%%   %s  %.1f s", percent, node.c_str(),
                          std::chrono::duration<double>(now - state.start).count());
            std::cerr << line << std::endl;
        };
        cb.nodeFinished = [this](const NodeRun& run) {
            std::lock_guard lock(mutex_);
            running_.erase(run.node);
            if (run.cached)
                std::cerr << "  cached " << run.node << std::endl;
            else if (!run.error.empty())
                std::cerr << "  failed " << run.node << std::endl;
            else
                std::cerr << "  done   " << run.node << "  " << formatMs(run.ms) << std::endl;
        };
        return cb;
    }

private:
    // Quiet for the first second; then a line per 10 % step, or every 5 s on slow steps.
    static constexpr auto kFirstReport = std::chrono::seconds(1);
    static constexpr auto kMinGap = std::chrono::milliseconds(250);
    static constexpr auto kHeartbeat = std::chrono::seconds(5);
    struct Running {
        Clock::time_point start, lastPrint;
        int lastPercent;
    };
    std::mutex mutex_;
    std::map<std::string, Running> running_;
};

// The errors worth reading: nodes that failed although everything they read was fine. Nodes
// that failed only because an input failed are listed in `downstream`.
std::vector<std::string> rootCauses(const Graph& graph, const std::vector<NodeRun>& runs,
                                    std::vector<std::string>& downstream) {
    std::set<std::string> failedNodes;
    for (const auto& r : runs)
        if (!r.error.empty()) failedNodes.insert(r.node);
    std::vector<std::string> causes;
    for (const auto& r : runs) {
        if (r.error.empty()) continue;
        bool inputFailed = false;
        for (const auto& in : graph.defOf(r.node).inputs)
            if (auto src = graph.sourceOf({r.node, in.name}); src && failedNodes.count(src->node))
                inputFailed = true;
        if (inputFailed)
            downstream.push_back(r.node);
        else
            causes.push_back(r.error);
    }
    return causes;
}

// Ctrl-C cancels the evaluation; nothing half-written is left behind.
CancelToken gInterrupt;
void onInterrupt(int) { gInterrupt.cancel(); }

Json reportJson(const EvalOptions& o, const Graph& graph, const std::vector<WrittenFile>& files,
                const std::vector<NodeRun>& runs, double totalMs, const CacheStats& cache,
                const std::vector<std::string>& errors) {
    Json outputs = Json::array();
    for (const auto& f : files)
        outputs.push(Json::object().set("node", f.node).set("port", f.port).set("file", f.file));
    Json nodes = Json::array();
    for (const auto& r : runs) {
        Json n = Json::object().set("id", r.node).set("type", r.type).set("ms", roundMs(r.ms)).set(
            "cached", r.cached);
        if (!r.error.empty()) n.set("error", r.error);
        nodes.push(std::move(n));
    }
    Json errorList = Json::array();
    for (const auto& e : errors) errorList.push(e);
    return Json::object()
        .set("graph", o.run.graphPath())
        .set("ok", errors.empty())
        .set("errors", std::move(errorList))
        .set("settings", Json::object()
                             .set("size", graph.settings().workingSize)
                             .set("seed", graph.settings().seed))
        .set("outputs", std::move(outputs))
        .set("nodes", std::move(nodes))
        .set("total_ms", roundMs(totalMs))
        .set("threads", threadCount())
        .set("cache", Json::object().set("hits", size_t(cache.hits)).set("misses",
                                                                           size_t(cache.misses)));
}

int runEval(const std::vector<std::string>& args) {
    const EvalOptions o = parseOptions(args);

    // Everything that can be checked before computing is checked here (exit 2).
    Graph graph = loadGraphFile(o.run.graphPath());
    for (const auto& s : o.run.sets) applySetAssignment(graph, s);
    if (o.size) graph.settings().workingSize = int(*o.size);
    if (o.seed) graph.settings().seed = *o.seed;
    if (o.run.threads) setThreadCount(int(*o.run.threads));
    std::vector<WriteTarget> writes;
    for (const auto& w : o.writes) writes.push_back(parseWrite(graph, w));

    // A bad file name pattern is a fault of the graph file: report it before computing.
    const std::string graphName = std::filesystem::path(o.run.graphPath()).stem().string();
    if (!o.outDir.empty())
        for (const auto& n : graph.nodes())
            if (graph.defOf(n.id).isOutput && graph.defOf(n.id).param("filename"))
                expandOutputPattern(std::get<std::string>(graph.param(n.id, "filename")),
                                    graphName, n);

    if (!o.outDir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(o.outDir, ec);
        if (ec || !std::filesystem::is_directory(o.outDir))
            throw Error("-o " + o.outDir + ": cannot create the output folder" +
                        (ec ? ": " + ec.message() : std::string()));
    }

    // Targets: the output nodes (when there is an output folder) and the --write sources.
    std::vector<std::string> targets;
    std::set<std::string> seen;
    bool hasOutputNodes = false;
    if (!o.outDir.empty())
        for (const auto& n : graph.nodes())
            if (graph.defOf(n.id).isOutput && seen.insert(n.id).second) {
                targets.push_back(n.id);
                hasOutputNodes = true;
            }
    for (const auto& w : writes)
        if (seen.insert(w.port.node).second) targets.push_back(w.port.node);
    if (targets.empty())
        printWarning(o.run.graphPath() + " has no output nodes and no --write was given: nothing to do");

    ProgressPrinter printer;
    ValueCache cache;
    Evaluator eval(graph, cache, gInterrupt, o.quiet ? EvalCallbacks{} : printer.callbacks());
    std::signal(SIGINT, onInterrupt);
    std::signal(SIGTERM, onInterrupt);

    const auto t0 = Clock::now();
    std::vector<WrittenFile> written;
    std::vector<std::string> errors;
    std::vector<std::string> downstreamFailures;
    try {
        // Compute every target before writing anything: a failed run writes no files, so an
        // output folder never mixes fresh and stale results.
        bool failed = false;
        for (const auto& t : targets) failed |= !eval.evaluate(t).ok();
        if (failed) errors = rootCauses(graph, eval.runs(), downstreamFailures);
        if (errors.empty()) {
            try {
                if (hasOutputNodes) written = writeOutputNodes(eval, graph, o.outDir, graphName);
                for (const auto& w : writes) {
                    try {
                        writeDataFile(eval.evaluate(w.port), w.file);
                    } catch (const Error& e) {
                        throw Error("--write " + w.port.str() + ": " + e.what());
                    }
                    written.push_back({w.port.node, w.port.port, w.file});
                }
            } catch (const Error& e) {
                errors.push_back(e.what());
            }
        }
    } catch (const Cancelled&) {
        printError("interrupted");
        return kExitInterrupted;
    }
    const double totalMs = msSince(t0);

    for (const auto& f : written) std::cout << f.file << "\n";
    std::cout.flush();
    for (const auto& e : errors) printError(e);
    if (!downstreamFailures.empty()) {
        std::string list;
        for (const auto& n : downstreamFailures) list += (list.empty() ? "" : ", ") + n;
        printError("not computed because of the failure" +
                   std::string(errors.size() > 1 ? "s" : "") + " above: " + list);
    }
    if (!o.quiet)
        std::cerr << "  total  " << formatMs(totalMs) << ", " << written.size() << " file(s), "
                  << threadCount() << " thread(s)" << std::endl;

    if (!o.reportPath.empty()) {
        try {
            const auto parent = std::filesystem::path(o.reportPath).parent_path();
            std::error_code ec;
            if (!parent.empty()) std::filesystem::create_directories(parent, ec);
            writeFileAtomic(o.reportPath, reportJson(o, graph, written, eval.runs(), totalMs,
                                                     cache.stats(), errors)
                                                  .dump() +
                                              "\n");
        } catch (const Error& e) {
            printError(std::string("--report: ") + e.what());
            return kExitEvalFailed;
        }
    }
    return errors.empty() ? kExitOk : kExitEvalFailed;
}

}  // namespace

extern const Command kEvalCommand;
const Command kEvalCommand{"eval", "evaluate a graph and write its outputs", kUsage, runEval};

}  // namespace mg::cli

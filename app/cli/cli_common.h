#pragma once
// What every mesograph-cli command shares: the command table entry, exit codes, argument
// reading, error printing and an order-keeping JSON writer for machine-readable output.
#include <optional>
#include <stdexcept>
#include <glm/vec2.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "graph/graph.h"
#include "graph/param.h"

namespace mg::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitEvalFailed = 1;  // a node failed, or outputs could not be written
inline constexpr int kExitUsage = 2;       // bad usage or bad input file
inline constexpr int kExitInterrupted = 130;

inline constexpr const char* kProgram = "mesograph-cli";

// One command: `run` gets the arguments after the command name and returns the exit code.
// It may throw UsageError (exit 2, with a pointer to the command's help) or mg::Error for bad
// input (exit 2); main() prints them.
struct Command {
    const char* name;
    const char* summary;  // one line for the command list
    const char* usage;    // the command's full help text
    int (*run)(const std::vector<std::string>& args);
};

class UsageError : public std::runtime_error {
public:
    explicit UsageError(const std::string& message) : std::runtime_error(message) {}
};

// "mesograph-cli: error: MESSAGE" / "mesograph-cli: warning: MESSAGE" on stderr.
void printError(const std::string& message);
void printWarning(const std::string& message);

// Reads arguments left to right. Options take their value as "--opt VALUE" or "--opt=VALUE".
class ArgReader {
public:
    explicit ArgReader(std::vector<std::string> args) : args_(std::move(args)) {}
    bool atEnd() const { return pos_ >= args_.size(); }
    const std::string& peek() const { return args_.at(pos_); }
    std::string take() { return args_.at(pos_++); }
    // True if the next argument looks like an option ("-x", "--xyz"; "-" alone is not one).
    bool nextIsOption() const;
    // If the next argument is option `name`, consumes it with its value (UsageError if the
    // value is missing) and returns true.
    bool option(std::string_view name, std::string& value);
    // If the next argument is flag `name`, consumes it and returns true.
    bool flag(std::string_view name);

private:
    std::vector<std::string> args_;
    size_t pos_ = 0;
};

// The arguments every command that runs a graph shares: GRAPH (the one positional argument),
// --set NODE.PARAM=VALUE (repeatable) and --threads N. Used as the last branch of a command's
// option loop: take() consumes one of them, or throws UsageError for an unknown option.
struct GraphRunArgs {
    std::vector<std::string> sets;
    std::optional<long long> threads;
    std::vector<std::string> positional;

    void take(ArgReader& r);
    // The GRAPH argument; UsageError when it is missing or followed by another.
    const std::string& graphPath() const;
};

// Applies one --set NODE.PARAM=VALUE (or EXPOSED=VALUE): mg::Error naming the parameter, its
// node and type, and the exposed names when the parameter is unknown.
void applySetAssignment(Graph& graph, const std::string& assignment);

// "A,B" (or "A B") → two finite numbers; UsageError naming the option otherwise.
glm::dvec2 parseNumberPair(std::string_view option, const std::string& text);

// A node failed while evaluating (exit 1), as opposed to bad input (mg::Error, exit 2).
struct EvaluationFailed : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Loads GRAPH, applies the --set assignments and evaluates one output port "NODE.PORT" (what
// render and export take). `type` receives the port's type. Throws UsageError / mg::Error for
// bad input, EvaluationFailed when a node fails.
DataPtr evaluateGraphOutput(const std::string& graphPath, const std::string& portText,
                            const std::vector<std::string>& sets, PortType* type);

// Loads a .mgraph file with the built-in node catalogue, printing load warnings on stderr.
// Throws mg::Error (file name, line:column or JSON path) when it cannot be used.
Graph loadGraphFile(const std::string& path);

// Parses an integer option value in [min, max]; UsageError naming the option otherwise.
long long parseIntOption(std::string_view option, const std::string& text, long long min,
                         long long max);

// Splits "KEY=VALUE" at the first '='; UsageError naming the option if there is none.
std::pair<std::string, std::string> splitAssignment(std::string_view option,
                                                    const std::string& text);

// A JSON value that keeps object keys in insertion order (QJsonObject sorts them), so reports
// and listings read in a sensible order. Numbers print in shortest round-trip form.
class Json {
public:
    Json() = default;  // null
    Json(bool b) : kind_(Kind::Bool), bool_(b) {}
    Json(int n) : kind_(Kind::Number), number_(n) {}
    Json(long long n) : kind_(Kind::Number), number_(double(n)) {}
    Json(size_t n) : kind_(Kind::Number), number_(double(n)) {}
    Json(double n) : kind_(Kind::Number), number_(n) {}
    Json(std::string s) : kind_(Kind::String), string_(std::move(s)) {}
    Json(std::string_view s) : kind_(Kind::String), string_(s) {}
    Json(const char* s) : kind_(Kind::String), string_(s) {}
    static Json array() { return Json(Kind::Array); }
    static Json object() { return Json(Kind::Object); }

    Json& push(Json value);                   // appends to an array
    Json& set(std::string key, Json value);   // adds to an object
    size_t size() const { return items_.size(); }

    // Pretty-printed with two-space indentation; a trailing newline is added by callers.
    std::string dump() const;

private:
    enum class Kind { Null, Bool, Number, String, Array, Object };
    explicit Json(Kind k) : kind_(k) {}
    void dumpTo(std::string& out, int indent) const;

    Kind kind_ = Kind::Null;
    bool bool_ = false;
    double number_ = 0.0;
    std::string string_;
    std::vector<std::pair<std::string, Json>> items_;  // array items have empty keys
};

std::string jsonQuote(std::string_view text);
// A parameter value as JSON: numbers, booleans, strings, [x, y] and [r, g, b, a].
Json paramValueJson(const ParamValue& value);
// An optional number as JSON (null when absent).
Json optionalNumberJson(const std::optional<double>& value);

}  // namespace mg::cli

#pragma once
// How a node type is declared. Every node is declared the same way: a NodeDef with its typed
// ports, its parameter schema and a compute function. Compute functions are stateless and may
// run on any thread; everything they read comes through the ComputeContext, and the engine's
// hash covers exactly that (parameters, connected inputs, and the graph settings the node
// says it uses), so "hash everything you read" holds by construction.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cancel.h"
#include "data.h"
#include "error.h"
#include "param.h"

namespace mg {

struct PortSpec {
    std::string name;
    PortType type = PortType::Image;
    bool optional = false;  // inputs only: the node computes without it
    std::string description = {};  // "= {}": {name, type} initialisers need not list it (-Wextra)
};

// Graph-wide settings a node may depend on (declared in NodeDef::uses so the hash includes them).
struct GraphSettings {
    int workingSize = 512;  // default resolution of generators ("--size")
    long long seed = 0;     // global seed, combined with per-node seeds ("--seed")
    // Directory that relative file parameters are resolved against (the graph file's folder).
    // Not saved in the file and not part of a graph's identity.
    std::string baseDir;
    bool operator==(const GraphSettings& o) const {
        return workingSize == o.workingSize && seed == o.seed;
    }
    // A file parameter's path as the compute should open it.
    std::string resolvePath(const std::string& path) const;
};

enum SettingUse : unsigned { UsesNothing = 0, UsesWorkingSize = 1, UsesSeed = 2 };

class ComputeContext;
using ComputeFn = std::function<void(ComputeContext&)>;

struct NodeDef {
    std::string type;      // dotted id, e.g. "height.blur"
    std::string label;     // "Blur"
    std::string category;  // "Heightfield edit"
    std::string description;
    int version = 1;  // bump when the compute changes its results: invalidates cached values
    std::vector<PortSpec> inputs;
    std::vector<PortSpec> outputs;
    std::vector<ParamSpec> params;
    unsigned uses = UsesNothing;  // SettingUse bits
    // An output node: drivers (CLI eval, the editor's export) write what it passes through to
    // the file its parameters describe. Computes stay free of side effects.
    bool isOutput = false;
    ComputeFn compute;

    const PortSpec* input(const std::string& name) const;
    const PortSpec* output(const std::string& name) const;
    const ParamSpec* param(const std::string& name) const;
};

// What a compute sees: its parameter values, its connected inputs, the graph settings,
// cancellation and progress. It fills its outputs with setOutput.
class ComputeContext {
public:
    ComputeContext(const NodeDef& def, std::string nodeId, const std::map<std::string, ParamValue>& params,
                   std::map<std::string, DataPtr> inputs, GraphSettings settings,
                   CancelToken cancel, ProgressFn progress);

    const NodeDef& def() const { return def_; }
    const std::string& nodeId() const { return nodeId_; }

    // Parameters (the schema guarantees the type; asking for the wrong one is a node bug).
    double getFloat(const std::string& name) const;
    long long getInt(const std::string& name) const;
    bool getBool(const std::string& name) const;
    const std::string& getString(const std::string& name) const;  // string, file and enum
    std::string getFile(const std::string& name) const;  // resolved against the graph's folder
    glm::dvec2 getVec2(const std::string& name) const;
    glm::dvec4 getColor(const std::string& name) const;
    const ParamValue& getParam(const std::string& name) const;

    // Inputs: null when an optional input is unconnected.
    DataPtr input(const std::string& name) const;
    template <typename T>
    std::shared_ptr<const T> input(const std::string& name) const {
        return dataAs<T>(input(name));
    }
    // Like input<T>, but a missing value is an error naming the port.
    template <typename T>
    std::shared_ptr<const T> require(const std::string& name) const {
        auto v = input<T>(name);
        if (!v) throw Error("input '" + name + "' is not connected");
        return v;
    }

    void setOutput(const std::string& name, DataPtr value);
    const std::map<std::string, DataPtr>& outputs() const { return outputs_; }

    const GraphSettings& settings() const { return settings_; }
    // A per-node seed combining the node's "seed" parameter (if any) with the graph seed.
    unsigned long long seed() const;

    const CancelToken& cancelToken() const { return cancel_; }
    void checkCancelled() const { cancel_.checkCancelled(); }
    void progress(float fraction) const {
        if (progress_) progress_(fraction);
    }

private:
    const NodeDef& def_;
    std::string nodeId_;
    const std::map<std::string, ParamValue>& params_;
    std::map<std::string, DataPtr> inputs_;
    std::map<std::string, DataPtr> outputs_;
    GraphSettings settings_;
    CancelToken cancel_;
    ProgressFn progress_;
};

}  // namespace mg

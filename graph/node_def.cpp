#include "node_def.h"

#include <filesystem>

#include "hash.h"

namespace mg {

const PortSpec* NodeDef::input(const std::string& name) const {
    for (const auto& p : inputs)
        if (p.name == name) return &p;
    return nullptr;
}
const PortSpec* NodeDef::output(const std::string& name) const {
    for (const auto& p : outputs)
        if (p.name == name) return &p;
    return nullptr;
}
const ParamSpec* NodeDef::param(const std::string& name) const {
    for (const auto& p : params)
        if (p.name == name) return &p;
    return nullptr;
}

ComputeContext::ComputeContext(const NodeDef& def, std::string nodeId,
                               const std::map<std::string, ParamValue>& params,
                               std::map<std::string, DataPtr> inputs, GraphSettings settings,
                               CancelToken cancel, ProgressFn progress)
    : def_(def),
      nodeId_(std::move(nodeId)),
      params_(params),
      inputs_(std::move(inputs)),
      settings_(settings),
      cancel_(std::move(cancel)),
      progress_(std::move(progress)) {}

const ParamValue& ComputeContext::getParam(const std::string& name) const {
    auto it = params_.find(name);
    if (it == params_.end())
        throw Error("node type '" + def_.type + "' has no parameter '" + name + "'");
    return it->second;
}

template <typename T>
static const T& getAs(const ComputeContext& ctx, const std::string& name) {
    const ParamValue& v = ctx.getParam(name);
    if (auto p = std::get_if<T>(&v)) return *p;
    throw Error("parameter '" + name + "' of node type '" + ctx.def().type +
                "' read with the wrong type");
}

double ComputeContext::getFloat(const std::string& name) const {
    const ParamValue& v = getParam(name);
    if (auto i = std::get_if<long long>(&v)) return double(*i);
    return getAs<double>(*this, name);
}
long long ComputeContext::getInt(const std::string& name) const {
    return getAs<long long>(*this, name);
}
bool ComputeContext::getBool(const std::string& name) const { return getAs<bool>(*this, name); }
const std::string& ComputeContext::getString(const std::string& name) const {
    return getAs<std::string>(*this, name);
}
std::string ComputeContext::getFile(const std::string& name) const {
    return settings_.resolvePath(getString(name));
}

std::string GraphSettings::resolvePath(const std::string& path) const {
    if (path.empty() || baseDir.empty() || std::filesystem::path(path).is_absolute()) return path;
    return (std::filesystem::path(baseDir) / path).lexically_normal().string();
}

glm::dvec2 ComputeContext::getVec2(const std::string& name) const {
    return getAs<glm::dvec2>(*this, name);
}
glm::dvec4 ComputeContext::getColor(const std::string& name) const {
    return getAs<glm::dvec4>(*this, name);
}

DataPtr ComputeContext::input(const std::string& name) const {
    auto it = inputs_.find(name);
    return it == inputs_.end() ? nullptr : it->second;
}

void ComputeContext::setOutput(const std::string& name, DataPtr value) {
    const PortSpec* port = def_.output(name);
    if (!port) throw Error("node type '" + def_.type + "' has no output '" + name + "'");
    if (!value || value->portType() != port->type)
        throw Error("node type '" + def_.type + "' produced a wrong value for output '" + name +
                    "'");
    outputs_[name] = std::move(value);
}

unsigned long long ComputeContext::seed() const {
    Hasher h;
    h.add("seed").add(settings_.seed);
    auto it = params_.find("seed");
    if (it != params_.end())
        if (auto i = std::get_if<long long>(&it->second)) h.add(*i);
    return h.value();
}

}  // namespace mg

#pragma once
// The values that flow along connections. Each is immutable once produced and shared by
// std::shared_ptr<const T>; the engine only needs to know its port type and memory size.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace mg {

enum class PortType { Image, SiteSet, CoordMap, Btf, BtfDatabase };

std::string_view portTypeName(PortType t);  // "image", "sites", "coords", "btf", "btfdb"
bool parsePortType(std::string_view name, PortType& out);

class Data {
public:
    virtual ~Data() = default;
    virtual PortType portType() const = 0;
    // Bytes this value keeps alive; the cache budget is measured in these.
    virtual size_t memoryBytes() const = 0;
    // A hash of the content (not of the recipe that made it), for on-disk caches and tests.
    virtual uint64_t contentHash() const = 0;
};

using DataPtr = std::shared_ptr<const Data>;

// Checked downcast of a port value; returns null for a null pointer or another type.
template <typename T>
std::shared_ptr<const T> dataAs(const DataPtr& d) {
    return std::dynamic_pointer_cast<const T>(d);
}

}  // namespace mg

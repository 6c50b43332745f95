#include "data.h"

namespace mg {

namespace {
struct Entry {
    PortType type;
    std::string_view name;
};
constexpr Entry kPortTypes[] = {{PortType::Image, "image"},
                                {PortType::SiteSet, "sites"},
                                {PortType::CoordMap, "coords"},
                                {PortType::Btf, "btf"},
                                {PortType::BtfDatabase, "btfdb"}};
}  // namespace

std::string_view portTypeName(PortType t) {
    for (const auto& e : kPortTypes)
        if (e.type == t) return e.name;
    return "unknown";
}

bool parsePortType(std::string_view name, PortType& out) {
    for (const auto& e : kPortTypes)
        if (e.name == name) {
            out = e.type;
            return true;
        }
    return false;
}

}  // namespace mg

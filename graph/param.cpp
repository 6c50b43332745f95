#include "param.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "error.h"

namespace mg {

std::string_view paramTypeName(ParamType t) {
    switch (t) {
        case ParamType::Float: return "float";
        case ParamType::Int: return "int";
        case ParamType::Bool: return "bool";
        case ParamType::Enum: return "enum";
        case ParamType::Color: return "color";
        case ParamType::Vec2: return "vec2";
        case ParamType::String: return "string";
        case ParamType::File: return "file";
    }
    return "unknown";
}

std::string_view uiHintName(UiHint h) {
    switch (h) {
        case UiHint::Default: return "default";
        case UiHint::Slider: return "slider";
        case UiHint::Angle: return "angle";
        case UiHint::Color: return "color";
        case UiHint::Map2D: return "map2d";
        case UiHint::File: return "file";
        case UiHint::Text: return "text";
        case UiHint::Seed: return "seed";
    }
    return "default";
}

ParamSpec ParamSpec::floatParam(std::string name, double def, std::optional<double> min,
                                std::optional<double> max) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Float;
    s.defaultValue = def;
    s.min = min;
    s.max = max;
    s.hint = UiHint::Slider;
    return s;
}
ParamSpec ParamSpec::intParam(std::string name, long long def, std::optional<double> min,
                              std::optional<double> max) {
    ParamSpec s = floatParam(std::move(name), 0.0, min, max);
    s.type = ParamType::Int;
    s.defaultValue = def;
    return s;
}
ParamSpec ParamSpec::boolParam(std::string name, bool def) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Bool;
    s.defaultValue = def;
    return s;
}
ParamSpec ParamSpec::enumParam(std::string name, std::vector<std::string> choices,
                               std::string def) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Enum;
    s.choices = std::move(choices);
    s.defaultValue = std::move(def);
    return s;
}
ParamSpec ParamSpec::colorParam(std::string name, glm::dvec4 def) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Color;
    s.defaultValue = def;
    s.hint = UiHint::Color;
    return s;
}
ParamSpec ParamSpec::vec2Param(std::string name, glm::dvec2 def) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::Vec2;
    s.defaultValue = def;
    return s;
}
ParamSpec ParamSpec::stringParam(std::string name, std::string def) {
    ParamSpec s;
    s.name = std::move(name);
    s.type = ParamType::String;
    s.defaultValue = std::move(def);
    s.hint = UiHint::Text;
    return s;
}
ParamSpec ParamSpec::fileParam(std::string name, std::string def) {
    ParamSpec s = stringParam(std::move(name), std::move(def));
    s.type = ParamType::File;
    s.hint = UiHint::File;
    return s;
}

bool paramValueMatches(ParamType type, const ParamValue& v) {
    switch (type) {
        case ParamType::Float: return std::holds_alternative<double>(v);
        case ParamType::Int: return std::holds_alternative<long long>(v);
        case ParamType::Bool: return std::holds_alternative<bool>(v);
        case ParamType::Enum:
        case ParamType::String:
        case ParamType::File: return std::holds_alternative<std::string>(v);
        case ParamType::Color: return std::holds_alternative<glm::dvec4>(v);
        case ParamType::Vec2: return std::holds_alternative<glm::dvec2>(v);
    }
    return false;
}

static std::string numberText(double d) {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, d);
    return std::string(buf, r.ptr);
}

std::string paramValueToString(const ParamValue& v) {
    if (auto b = std::get_if<bool>(&v)) return *b ? "true" : "false";
    if (auto i = std::get_if<long long>(&v)) return std::to_string(*i);
    if (auto d = std::get_if<double>(&v)) return numberText(*d);
    if (auto s = std::get_if<std::string>(&v)) return *s;
    if (auto p = std::get_if<glm::dvec2>(&v))
        return "[" + numberText(p->x) + ", " + numberText(p->y) + "]";
    const auto& c = std::get<glm::dvec4>(v);
    return "[" + numberText(c.r) + ", " + numberText(c.g) + ", " + numberText(c.b) + ", " +
           numberText(c.a) + "]";
}

std::string validateParam(const ParamSpec& spec, const ParamValue& value) {
    if (!paramValueMatches(spec.type, value))
        return "expected a value of type " + std::string(paramTypeName(spec.type));
    auto checkRange = [&](double x) -> std::string {
        if (!std::isfinite(x)) return "value must be finite";
        if ((spec.min && x < *spec.min) || (spec.max && x > *spec.max)) {
            std::string range = "[" + (spec.min ? numberText(*spec.min) : std::string("-inf")) +
                                ", " + (spec.max ? numberText(*spec.max) : std::string("inf")) +
                                "]";
            return "value " + numberText(x) + " is outside the allowed range " + range;
        }
        return {};
    };
    if (auto d = std::get_if<double>(&value)) return checkRange(*d);
    if (auto i = std::get_if<long long>(&value)) return checkRange(double(*i));
    if (spec.type == ParamType::Enum) {
        const auto& s = std::get<std::string>(value);
        for (const auto& c : spec.choices)
            if (c == s) return {};
        std::string list;
        for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
        return "unknown choice '" + s + "' (choices: " + list + ")";
    }
    if (auto p = std::get_if<glm::dvec2>(&value)) {
        if (!std::isfinite(p->x) || !std::isfinite(p->y)) return "value must be finite";
    }
    if (auto c = std::get_if<glm::dvec4>(&value)) {
        for (int k = 0; k < 4; ++k)
            if (!std::isfinite((*c)[k])) return "value must be finite";
    }
    return {};
}

static std::vector<double> parseNumberList(const std::string& text) {
    std::string t;
    for (char ch : text) t += (ch == ',' || ch == '[' || ch == ']') ? ' ' : ch;
    std::istringstream in(t);
    std::vector<double> out;
    std::string tok;
    while (in >> tok) {
        double d = 0;
        auto r = std::from_chars(tok.data(), tok.data() + tok.size(), d);
        if (r.ec != std::errc() || r.ptr != tok.data() + tok.size()) return {};
        out.push_back(d);
    }
    return out;
}

ParamValue parseParamText(const ParamSpec& spec, const std::string& text) {
    auto fail = [&](const std::string& what) -> Error {
        return Error("cannot read '" + text + "' as " + what);
    };
    switch (spec.type) {
        case ParamType::Float: {
            auto v = parseNumberList(text);
            if (v.size() != 1) throw fail("a number");
            return v[0];
        }
        case ParamType::Int: {
            long long i = 0;
            auto r = std::from_chars(text.data(), text.data() + text.size(), i);
            if (r.ec != std::errc() || r.ptr != text.data() + text.size())
                throw fail("an integer");
            return i;
        }
        case ParamType::Bool:
            if (text == "true" || text == "1" || text == "on" || text == "yes") return true;
            if (text == "false" || text == "0" || text == "off" || text == "no") return false;
            throw fail("a boolean (true/false)");
        case ParamType::Enum:
        case ParamType::String:
        case ParamType::File: return text;
        case ParamType::Vec2: {
            auto v = parseNumberList(text);
            if (v.size() != 2) throw fail("two numbers 'X,Y'");
            return glm::dvec2(v[0], v[1]);
        }
        case ParamType::Color: {
            auto v = parseNumberList(text);
            if (v.size() != 3 && v.size() != 4) throw fail("a colour 'R,G,B[,A]'");
            return glm::dvec4(v[0], v[1], v[2], v.size() == 4 ? v[3] : 1.0);
        }
    }
    throw fail("a parameter value");
}

}  // namespace mg

#pragma once
// Parameter schema and values. A node type declares its parameters once (type, default,
// hard range that validation enforces, soft range for sliders, UI hint, description); the
// graph stores values; nodes read them through ComputeContext.
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace mg {

enum class ParamType { Float, Int, Bool, Enum, Color, Vec2, String, File };

std::string_view paramTypeName(ParamType t);  // "float", "int", ...

// How an editor should present a parameter.
enum class UiHint { Default, Slider, Angle, Color, Map2D, File, Text, Seed };
std::string_view uiHintName(UiHint h);

// Float and Int are held as double / long long; Enum, String and File as std::string (an enum
// stores the choice's name, which keeps files readable and stable when choices are added);
// Color is linear RGBA.
using ParamValue = std::variant<bool, long long, double, std::string, glm::dvec2, glm::dvec4>;

struct ParamSpec {
    std::string name;         // identifier used in files and on the command line
    std::string label;        // shown in the editor
    ParamType type = ParamType::Float;
    ParamValue defaultValue = 0.0;
    std::optional<double> min, max;          // hard range: values outside are refused
    std::optional<double> softMin, softMax;  // slider range
    std::vector<std::string> choices;        // for Enum
    UiHint hint = UiHint::Default;
    std::string description;

    // Builders keep node declarations short and uniform.
    static ParamSpec floatParam(std::string name, double def, std::optional<double> min = {},
                                std::optional<double> max = {});
    static ParamSpec intParam(std::string name, long long def, std::optional<double> min = {},
                              std::optional<double> max = {});
    static ParamSpec boolParam(std::string name, bool def);
    static ParamSpec enumParam(std::string name, std::vector<std::string> choices,
                               std::string def);
    static ParamSpec colorParam(std::string name, glm::dvec4 def);
    static ParamSpec vec2Param(std::string name, glm::dvec2 def);
    static ParamSpec stringParam(std::string name, std::string def);
    static ParamSpec fileParam(std::string name, std::string def = {});
    ParamSpec& soft(double lo, double hi) {
        softMin = lo;
        softMax = hi;
        return *this;
    }
    ParamSpec& withHint(UiHint h) {
        hint = h;
        return *this;
    }
    ParamSpec& describe(std::string text) {
        description = std::move(text);
        return *this;
    }
    ParamSpec& withLabel(std::string text) {
        label = std::move(text);
        return *this;
    }
};

// Checks that `value` fits `spec` (type and hard range; enum membership). Returns an empty
// string when valid, else a message without the parameter's name (the caller adds context).
std::string validateParam(const ParamSpec& spec, const ParamValue& value);

// True if `value` holds the alternative that `type` uses.
bool paramValueMatches(ParamType type, const ParamValue& value);

// Human-readable value for messages, CLI listings and docs ("0.5", "true", "[1, 2]", "median").
std::string paramValueToString(const ParamValue& value);

// Parses a command-line text (`--set node.param=TEXT`) into a value of `spec`'s type.
// Throws mg::Error with a message naming the expected syntax.
ParamValue parseParamText(const ParamSpec& spec, const std::string& text);

}  // namespace mg

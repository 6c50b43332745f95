#pragma once
// The one error type of MesoGraph. Every failure a user can cause (bad file, bad parameter,
// bad connection, failed compute) is reported as an mg::Error whose message names the culprit:
// the file, the JSON path, the node or the parameter.
#include <stdexcept>
#include <string>

namespace mg {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Thrown by checkCancelled() when the work in progress was made stale; never a user error.
class Cancelled : public std::exception {
public:
    const char* what() const noexcept override { return "cancelled"; }
};

}  // namespace mg

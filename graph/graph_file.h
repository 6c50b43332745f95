#pragma once
// The .mgraph file format (docs/graph-format.md): versioned JSON. Loading validates everything
// and throws mg::Error whose message starts with the file name and the JSON path of the
// problem ("leather.mgraph: nodes[2].params.radius: value -1 is outside ..."). Unknown fields
// are kept (and reported as warnings) so that a newer file survives a round trip.
#include <filesystem>
#include <string>
#include <vector>

#include "graph.h"

namespace mg {

inline constexpr int kGraphFormatVersion = 1;

// Parses graph JSON. `source` names the input in messages (a file name, "clipboard").
Graph graphFromJson(const std::string& json, const NodeRegistry& registry,
                    const std::string& source, std::vector<std::string>* warnings = nullptr);
std::string graphToJson(const Graph& graph);

// Loads a file; relative file parameters then resolve against the file's folder.
Graph loadGraph(const std::filesystem::path& path, const NodeRegistry& registry,
                std::vector<std::string>* warnings = nullptr);
// Saves atomically (temporary file + rename).
void saveGraph(const Graph& graph, const std::filesystem::path& path);

}  // namespace mg

#pragma once
// Writing the files of output nodes (NodeDef::isOutput, e.g. io.image_write). Computes stay free
// of side effects; drivers — `mesograph-cli eval`, the editor's export — call this after (or
// instead of) evaluating, and it writes each output node's value to the file its `filename`
// pattern names inside the output folder.
#include <filesystem>
#include <string>
#include <vector>

#include "graph/evaluator.h"
#include "graph/graph.h"

namespace mg {

struct WrittenFile {
    std::string node;  // output node id
    std::string port;  // the output port whose value was written
    std::string file;  // the path written (output folder / expanded pattern)
};

// Expands a file name pattern: {graph} = graphName, {node} = the node id, {name} (or {output})
// = the node's display name, or its id when it has none. Substituted values have path
// separators and other unsafe characters replaced by '_'. The result must be a relative path
// that stays inside the output folder: absolute paths and ".." components are refused, as are
// unknown placeholders, with an mg::Error naming the node.
std::filesystem::path expandOutputPattern(const std::string& pattern, const std::string& graphName,
                                          const NodeInstance& node);

// For every output node of `graph` (in graph order): evaluate it, expand its `filename`
// pattern, create the folders needed under `dir` and write the value of its output port
// (images with the node's `depth` choice, if it has one). All patterns are checked (and two
// nodes writing one file refused) before anything is evaluated. Throws mg::Error with the
// evaluator's message when a node fails; mg::Cancelled passes through.
std::vector<WrittenFile> writeOutputNodes(Evaluator& eval, const Graph& graph,
                                          const std::filesystem::path& dir,
                                          const std::string& graphName);

}  // namespace mg

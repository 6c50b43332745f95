// mesograph-cli: evaluate graphs and inspect the node catalogue without a display.
// Each command lives in its own cmd_<name>.cpp and defines one `const Command`; to add a
// command, declare it below and append it to kCommands.
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli_common.h"
#include "graph/allocator.h"
#include "graph/error.h"
#include "graph/graph_file.h"

#ifndef MG_VERSION
#define MG_VERSION "unknown"
#endif

namespace mg::cli {

extern const Command kEvalCommand;   // cmd_eval.cpp
extern const Command kInfoCommand;   // cmd_info.cpp
extern const Command kNodesCommand;  // cmd_nodes.cpp
extern const Command kBtfCommand;    // cmd_btf.cpp
extern const Command kDbCommand;     // cmd_db.cpp
extern const Command kRenderCommand;  // cmd_render.cpp
extern const Command kExportCommand;  // cmd_export.cpp
extern const Command kSynthCommand;   // cmd_synth.cpp
extern const Command kExperimentCommand;  // cmd_experiment.cpp

namespace {

const Command* const kCommands[] = {
    &kEvalCommand,
    &kInfoCommand,
    &kNodesCommand,
    &kBtfCommand,
    &kDbCommand,
    &kRenderCommand,
    &kExportCommand,
    &kSynthCommand,
    &kExperimentCommand,
};

const Command* findCommand(const std::string& name) {
    for (const Command* c : kCommands)
        if (name == c->name) return c;
    return nullptr;
}

void printUsage(std::ostream& out) {
    out << "usage: " << kProgram << " COMMAND [ARGS...]\n"
        << "       " << kProgram << " help COMMAND | --help | --version\n\n"
        << "Procedural editing of measured BTFs, headless.\n\ncommands:\n";
    for (const Command* c : kCommands) {
        std::string name = c->name;
        out << "  " << name << std::string(name.size() < 12 ? 12 - name.size() : 1, ' ')
            << c->summary << "\n";
    }
    out << "\nexit codes: 0 success, 1 evaluation failed, 2 bad usage or bad input file\n"
        << "Run '" << kProgram << " COMMAND --help' for a command's options.\n";
}

int run(const std::vector<std::string>& args) {
    if (args.empty()) {
        printUsage(std::cerr);
        return kExitUsage;
    }
    const std::string& first = args[0];
    if (first == "--help" || first == "-h") {
        printUsage(std::cout);
        return kExitOk;
    }
    if (first == "--version") {
        std::cout << kProgram << " " << MG_VERSION << " (graph format " << kGraphFormatVersion
                  << ")\n";
        return kExitOk;
    }
    if (first == "help") {
        if (args.size() == 1) {
            printUsage(std::cout);
            return kExitOk;
        }
        const Command* c = findCommand(args[1]);
        if (!c) {
            printError("unknown command '" + args[1] + "' (see '" + kProgram + " --help')");
            return kExitUsage;
        }
        std::cout << c->usage;
        return kExitOk;
    }
    const Command* command = findCommand(first);
    if (!command) {
        printError("unknown command '" + first + "' (see '" + kProgram + " --help')");
        return kExitUsage;
    }
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    for (const auto& a : rest)
        if (a == "--help" || a == "-h") {
            std::cout << command->usage;
            return kExitOk;
        }
    try {
        return command->run(rest);
    } catch (const UsageError& e) {
        printError(std::string(command->name) + ": " + e.what() + " (see '" + kProgram + " " +
                   command->name + " --help')");
        return kExitUsage;
    } catch (const Error& e) {
        printError(e.what());  // bad input: the message names the file and the problem
        return kExitUsage;
    }
}

}  // namespace
}  // namespace mg::cli

int main(int argc, char** argv) {
    mg::configureAllocator();
    try {
        return mg::cli::run(std::vector<std::string>(argv + 1, argv + argc));
    } catch (const std::exception& e) {
        mg::cli::printError(std::string("internal error: ") + e.what());
        return mg::cli::kExitEvalFailed;
    }
}

// `mesograph-cli experiment transfer`: the transfer experiment of issue 5 (constraint synthesis
// against its baselines, nodes/synthesis/transfer_experiment.h).
#include <iostream>

#include "cli_common.h"
#include "graph/atomic_file.h"
#include "graph/parallel.h"
#include "nodes/synthesis/transfer_experiment.h"

namespace mg::cli {
namespace {

const char* const kUsage =
    R"(usage: mesograph-cli experiment transfer [--config FILE.json] [-o DIR] [--threads N]

  experiment transfer
      Acquires a source BTF from procedural crack pattern A for each material, the ground
      truth of target pattern B, synthesizes B from A with full features, height-only
      features, average BRDF + normal mapping and unconstrained synthesis, and measures the
      error to the ground truth (RMSE in linear RGB and a shift-tolerant local-statistics
      error). Writes DIR/results.md (Markdown table), DIR/results.csv,
      DIR/transfer_<material>.png (rows: lights; columns: ground truth, then the methods)
      and DIR/transfer_heights.png. Prints the table on stdout, progress on stderr.

  --config FILE.json   the experiment's configuration; every key is optional (built-in
                       defaults: 128², 3 materials). Schema: docs/cli.md, "experiment".
  -o, --output DIR     where to write (default: transfer-experiment)
  --threads N          worker threads (default: all cores)
)";

int runExperiment(const std::vector<std::string>& args) {
    ArgReader r(args);
    if (r.atEnd()) throw UsageError("missing SUBCOMMAND (transfer)");
    const std::string sub = r.take();
    if (sub != "transfer") throw UsageError("unknown subcommand '" + sub + "' (expected transfer)");
    std::string configFile, outDir = "transfer-experiment", v;
    while (!r.atEnd()) {
        if (r.option("--config", v))
            configFile = v;
        else if (r.option("-o", v) || r.option("--output", v))
            outDir = v;
        else if (r.option("--threads", v))
            setThreadCount(int(parseIntOption("--threads", v, 1, 256)));
        else
            throw UsageError("unexpected argument '" + r.peek() + "'");
    }
    const TransferConfig config = configFile.empty()
                                      ? defaultTransferConfig()
                                      : parseTransferConfig(readFile(configFile), configFile);
    TransferResult result;
    try {
        result = runTransferExperiment(config, outDir,
                                       [](const std::string& m) { std::cerr << m << "\n"; });
    } catch (const Error& e) {
        printError(std::string("experiment transfer: ") + e.what());
        return kExitEvalFailed;
    }
    std::cout << transferResultsMarkdown(config, result);
    std::cerr << "wrote " << outDir << "/results.md, results.csv and transfer_*.png\n";
    return kExitOk;
}

}  // namespace

extern const Command kExperimentCommand;
const Command kExperimentCommand{"experiment",
                                 "reproducible experiments (transfer: synthesis vs baselines)",
                                 kUsage, runExperiment};

}  // namespace mg::cli

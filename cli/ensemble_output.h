// cli/ensemble_output.h — the files and statistics of a finished ensemble,
// made from its journal in bounded memory.
//
// The journal (samples.jsonl) holds one record per sample in the order the
// samples finished. The outputs are in sample index order, so that they are
// the same for any thread count and after any resume:
//   pass 1  reads the journal once and notes where each index's record is
//           (8 bytes per sample);
//   pass 2  reads the records in index order, writing samples.csv and
//           episodes.csv as it goes, updating the streaming moments and the
//           convergence trace, and appending each output to a binary column
//           file (8 bytes a value, in the staging directory);
//   pass 3  computes exact quantiles and the histograms from the column
//           files (uq::ExactQuantiles: eight passes of radix selection),
//           then removes them.
// Nothing holds all samples: memory is the 8 bytes per sample of pass 1 plus
// a constant.
#ifndef STICKSLIP_CLI_ENSEMBLE_OUTPUT_H_
#define STICKSLIP_CLI_ENSEMBLE_OUTPUT_H_

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "json_reader.h"
#include "stickslip/uq/ensemble.h"

namespace stickslip::cli {

struct EnsembleOutputOptions {
  std::vector<double> quantiles{0.01, 0.05, 0.1, 0.25, 0.5,
                                0.75, 0.9,  0.95, 0.99};  // probabilities in [0, 1]
  bool plot{true};                // stick_time.png, convergence.png, episodes.png
  bool episodes_csv{true};        // episodes.csv (one row per stick episode)
};

struct EnsembleSummary {
  long samples{0};
  long failed{0};
  Json statistics = Json::object();  // result.json "statistics"
  Json failures = Json::array();     // the first failed samples: index, message
  Json files = Json::array();        // the files written, by name
  double stick_time_mean{0.0};
  double stick_time_half_width{0.0};
};

// Writes samples.csv, episodes.csv (if asked), convergence.csv and the
// plots into `staging` from the complete journal at `journal` (every index
// of the problem recorded). Throws RuntimeError if a file cannot be
// written or a record is missing or unreadable. Plot warnings go to `warn`.
EnsembleSummary WriteEnsembleOutputs(const std::filesystem::path& staging,
                                     const std::filesystem::path& journal,
                                     const uq::EnsembleProblem& problem,
                                     const EnsembleOutputOptions& options, std::ostream& warn);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_ENSEMBLE_OUTPUT_H_

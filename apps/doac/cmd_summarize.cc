// `doac summarize DIR...`: the paper's Table 1 and aggregate lines for one
// or more replay outputs (or shard summaries), merged. Works on any folder
// holding finished sources (eval/summary.h ListFinishedSources), whatever
// happened to the run that wrote it.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "batch/batch.h"
#include "core/atomic_file.h"
#include "eval/summary.h"

namespace doac::app {
namespace cmd_summarize {

void Setup(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "summarize", "Print the summary table and success rates of replay outputs (merges shards)");
  auto paths = std::make_shared<std::vector<std::string>>();
  auto csv = std::make_shared<std::string>();
  sub->add_option("DIR", *paths, "replay --out folders or summary CSV files")->required();
  sub->add_option("--csv", *csv, "also write the merged summary.csv here");
  sub->callback([paths, csv] {
    std::string batch_status;  // done/failed/missing of `doac batch` run folders
    const std::vector<std::string> inputs = ExpandBatchRuns(*paths, &batch_status);
    if (!csv->empty()) RefuseOverwritingInput(*csv, SummaryInputs(inputs), "--csv");
    const std::vector<SummaryRow> rows = CollectSummaries(inputs);
    std::fputs(FormatSummary(rows).c_str(), stdout);
    std::fputs(batch_status.c_str(), stdout);
    if (!csv->empty()) WriteSummaryCsv(*csv, rows);
  });
}

}  // namespace cmd_summarize

DOAC_COMMAND(summarize, cmd_summarize::Setup);

}  // namespace doac::app

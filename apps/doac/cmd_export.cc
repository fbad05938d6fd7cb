// `doac export RUN... --to FORMAT --out DIR`: the captures of replay, sim
// and fly runs as Wildbook submission rows, a Wildbook Bulk Import
// spreadsheet, COCO or an LCA table (docs/export.md).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/doac/command.h"
#include "apps/doac/config_flags.h"
#include "core/config.h"
#include "core/flag_checks.h"
#include "export/export.h"

namespace doac::app {
namespace cmd_export {

struct Args {
  std::vector<std::string> runs;
  std::string to, out, config, location_id, species, individuals;
  std::vector<std::string> sets;
  int best = 0;
};

void Setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "export", "Export the captures of runs for re-identification (Wildbook, COCO, LCA)");
  sub->add_option("RUN", a->runs, "run folders (replay, sim, fly --out) or capture records")
      ->required();
  sub->add_option("--to", a->to, "wildbook, wildbook-xlsx, coco or lca")->required();
  sub->add_option("--out", a->out, "output folder (created; must not hold anything)")->required();
  sub->add_option("--location-id", a->location_id, "Encounter.locationID (export.location_id)");
  sub->add_option("--species", a->species,
                  "an export.species entry for every capture (else by detector class)");
  // 1..1000 as export.frames_per_flank; 0 is refused, not taken as "the default".
  auto* best = sub->add_option("--best", a->best,
                               "frames kept per individual and flank (export.frames_per_flank)")
                   ->check(Within(1, 1000));
  sub->add_option("--individuals", a->individuals,
                  "individuals.csv of doac identify: export its merged individuals (default: "
                  "RUN/identify/individuals.csv where a run has one)");
  AddConfigFlags(sub, &a->config, &a->sets);
  sub->callback([a, best] {
    const ExportFormat format = ParseExportFormat(a->to);
    Json cfg = a->config.empty() ? Json::object() : LoadConfigFile(a->config);
    for (const std::string& s : a->sets) ApplyOverride(&cfg, s);
    if (!a->location_id.empty()) cfg["export"]["location_id"] = a->location_id;
    if (!a->species.empty()) cfg["export"]["species_override"] = a->species;
    if (best->count() > 0) cfg["export"]["frames_per_flank"] = a->best;
    ExportConfig ec = ExportConfigFromConfig(cfg);
    ec.individuals_csv = a->individuals;
    const ExportSummary s = Export(a->runs, format, ec, a->out);
    std::printf("export: %d captures read, %d exported (best %d per individual and flank)",
                s.captures_read, s.captures_exported, ec.frames_per_flank);
    if (s.encounters > 0) std::printf(", %d encounters", s.encounters);
    std::printf("\n");
    if (s.skipped_without_image > 0) {
      std::printf("export: %d captures have no image (record only) and were left out\n",
                  s.skipped_without_image);
    }
    for (const std::string& f : s.files) std::printf("  %s/%s\n", a->out.c_str(), f.c_str());
  });
}

}  // namespace cmd_export

DOAC_COMMAND(export, cmd_export::Setup);

}  // namespace doac::app

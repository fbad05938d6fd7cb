// `doac export`: the captures of one or more runs (replay, sim, fly: any
// folder holding captures/*.json) in the formats re-identification
// pipelines read directly. docs/export.md describes every field.
//
//   wildbook       Wildbook submission rows, {"rows": [{"clientRowId", "fields"}]},
//                  at most 200 rows per file, images beside them
//   wildbook-xlsx  the same columns as a Bulk Import spreadsheet, at most 200
//                  encounters per .xlsx
//   coco           annotations.json + images/, Wildbook's COCO export schema
//   lca            annotations.csv + images/ for tracking-id-aware clustering
//
// Per individual (mission id + track id) and flank only the best
// frames_per_flank captures by quality score are exported. Every id is a
// UUIDv5 of the run and capture, so exporting twice gives the same ids.
// The output folder is assembled aside and renamed into place: it is
// complete or absent.
#ifndef DOAC_EXPORT_EXPORT_H_
#define DOAC_EXPORT_EXPORT_H_

#include <map>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/types.h"
#include "media/capture_writer.h"

namespace doac {

// What Wildbook calls a species.
struct SpeciesNames {
  std::string genus;             // Encounter.genus, "Equus"
  std::string specific_epithet;  // Encounter.specificEpithet, "quagga"
  std::string animal_type;       // iaClass and COCO category, "zebra_plains"
};

// Section "export" (flags override).
struct ExportConfig {
  std::string location_id;   // Encounter.locationID (--location-id)
  int frames_per_flank = 3;  // best K per individual and flank (--best)
  // Force this entry of `species` for every capture (--species); "" = look
  // the detector class up.
  std::string species;
  // By detector class name, normalised (lower case, ' ' and '-' as '_').
  std::map<std::string, SpeciesNames> species_table;
  std::string bbox_source = "doac";  // bboxSource when a record names no detector
  int rows_per_file = 200;           // Wildbook's limit per submission / sheet
  // `doac identify`'s individuals.csv (--individuals): each capture's
  // individual becomes its merged individual, named by the gallery
  // individual identify tied it to where it did. "" = each run folder's
  // identify/individuals.csv when it has one (`doac identify RUN --out
  // RUN/identify`), else the tracker's individuals.
  std::string individuals_csv;
};
// Built-in species (zebra, plains_zebra, grevys_zebra, giraffe,
// reticulated_giraffe, masai_giraffe, wild_dog, onager) with the config's
// export.species merged on top. Throws doac::Error naming the key.
ExportConfig ExportConfigFromConfig(const Json& config);

enum class ExportFormat { kWildbook, kWildbookXlsx, kCoco, kLca };
// "wildbook", "wildbook-xlsx", "coco", "lca"; throws doac::Error otherwise.
ExportFormat ParseExportFormat(const std::string& name);

// One capture read back from its record.
struct ExportCapture {
  CaptureRecord rec;
  std::string json_path;
  std::string image_path;  // the full frame; "" when the record has none
  std::string stem;        // "capture_000045_id3"
  std::string key;         // stable name: (mission id or source) + "/" + stem
  std::string individual;  // rec.IndividualKey(), or `key` without one; merged (see above)
  // The tracker's individual when `individual` is a merged one from
  // individuals.csv; "" otherwise.
  std::string track_individual;
  Pose flank = Pose::kFront;  // rec.flank, else rec.pose
  double score = -1;          // rec.quality->score; -1 when unscored
};

// individuals.csv of `doac identify` read as: query individual key (a
// member) -> the name it is exported under (the gallery individual where
// identify tied one, else the merged individual's id). Throws doac::Error
// naming the file (and line) when it cannot be read, lacks the columns
// individual, members and gallery_individual, or lists a member twice.
std::map<std::string, std::string> ReadMergedIndividuals(const std::string& path);

// Renames every capture's individual to its merged one: from
// cfg.individuals_csv, else from each run folder's identify/individuals.csv
// (throws doac::Error naming a file that is bad, or two files that name one
// member differently). Captures no file lists keep their individual.
void ApplyMergedIndividuals(const std::vector<std::string>& runs, const ExportConfig& cfg,
                            std::vector<ExportCapture>* caps);

// Every capture record under `runs` (a record file, or a folder searched
// recursively for captures/*.json), each capture once, sorted by key.
// Throws doac::Error "file: key: what is wrong" for a corrupt record.
std::vector<ExportCapture> ReadCaptures(const std::vector<std::string>& runs);

// The best `k` captures (score, then detector confidence, then key) of
// every individual and flank, sorted by key.
std::vector<ExportCapture> BestPerFlank(std::vector<ExportCapture> caps, int k);

// Wildbook's viewpoint words: "front", "frontright", "right", "backright",
// "back", "backleft", "left", "frontleft".
std::string WildbookViewpoint(Pose p);

// A box in whole pixels of a w x h image: left and top rounded down, right
// and bottom rounded up, all clamped to the image. Empty when nothing is left.
struct PixelBox {
  int x = 0, y = 0, w = 0, h = 0;
  bool empty() const { return w <= 0 || h <= 0; }
  std::string Text() const;  // "x,y,width,height"
};
PixelBox WholePixels(const Box& b, int image_w, int image_h);

// The exported image name of a capture: 1-128 characters of ASCII letters,
// digits, '.', '_' and '-', starting with a letter or digit, ending in .jpg.
std::string ExportFileName(const ExportCapture& c);
// True for a name that follows those rules.
bool IsValidExportFileName(const std::string& name);

struct ExportSummary {
  int captures_read = 0;
  int captures_exported = 0;
  int skipped_without_image = 0;
  int encounters = 0;
  std::vector<std::string> files;  // what was written, relative to the folder
};

// Writes `format` for the captures of `runs` into `out_dir` (created; an
// existing non-empty folder is an error). Throws doac::Error.
ExportSummary Export(const std::vector<std::string>& runs, ExportFormat format,
                     const ExportConfig& cfg, const std::string& out_dir);

}  // namespace doac

#endif  // DOAC_EXPORT_EXPORT_H_

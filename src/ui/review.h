// The mission review page (`doac review RUN --out review.html`): one HTML
// file that opens from disk with no server, for any replay, simulator or
// flight folder. It holds, per mission, the timeline of states, commands,
// captures and failsafe events (events.csv, safety.csv) with the same event
// lines the live page and the ground station got (ui/mission_events.h); the
// plan view; the capture gallery by individual and flank with each
// capture's pose probabilities, quality and reason (captures/*.json); and
// the summary table (summary.csv, fly_summary.json and counts per mission).
//
// Crops are embedded in the file; full frames are linked relatively, so the
// page keeps working when RUN and the page move together.
#ifndef DOAC_UI_REVIEW_H_
#define DOAC_UI_REVIEW_H_

#include <string>

#include "core/config.h"

namespace doac::ui {

// What the page shows, as the JSON the page embeds. `run_dir` is a mission
// folder (events.csv and/or captures/) or a folder of them (a replay of
// several sources); links are made relative to `page_dir`. Throws
// doac::Error naming the folder or file for anything that is not a run or
// is malformed. Torn rows of events.csv, safety.csv and track.csv (a
// crashed flight's last line, a row with another field count than the
// header) are left out instead, each torn log adding a line to "warnings".
Json ReviewData(const std::string& run_dir, const std::string& page_dir);

// The whole page for `data`.
std::string ReviewHtml(const Json& data);

// Reads `run_dir` and writes the page to `out_path` atomically; prints each
// warning to stderr ("review: warning: RUN/events.csv:57: torn row ...").
// Refuses an `out_path` that is one of the run's files.
void WriteReview(const std::string& run_dir, const std::string& out_path);

}  // namespace doac::ui

#endif  // DOAC_UI_REVIEW_H_

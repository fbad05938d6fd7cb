// summary.csv, the paper's Table 1: one row per replayed source,
//   video,frame,capture_type,bbox_w,bbox_h,det_conf,frames_decoded,frames_expected
// capture_type is the first capture's reason ("ratio_threshold",
// "abs_500x500", "timeout_best_effort", ...) or "none" when the source never
// captured (then frame is the number of frames processed, the box 0x0 and
// det_conf 0). frames_decoded / frames_expected are a video's frames decoded
// and the frame count its container declares, when the video was read to its
// end (empty otherwise); fewer decoded than expected is a damaged video.
// Files with only the first six columns (older doac) read as well.
//
// Each finished source also leaves its own row in OUT/<name>/summary-row.csv,
// written atomically as the very last step of that source, so the finished
// sources of any run folder can be listed whatever happened to the run
// (ListFinishedSources). `doac summarize` merges the summaries of several
// runs or shards and prints the aggregate lines the paper reports.
#ifndef DOAC_EVAL_SUMMARY_H_
#define DOAC_EVAL_SUMMARY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "media/video_source.h"

namespace doac {

struct SummaryRow {
  std::string video;
  int64_t frame = 0;
  std::string capture_type = "none";
  double bbox_w = 0, bbox_h = 0;
  double det_conf = 0;
  int64_t frames_decoded = -1;   // -1: not known
  int64_t frames_expected = -1;  // -1: not known
};

// True when a video's container declared more frames than were decoded.
bool IsDamaged(const SummaryRow& row);

// Copies a video source's counts into its row: only when the video was read
// to its end (a mission that stops early says nothing about damage).
void RecordDecodeStats(const DecodeStats& stats, SummaryRow* row);

// True for the capture types that count as success (the box criteria were met).
bool IsSuccess(const std::string& capture_type);
bool IsTimeout(const std::string& capture_type);

// Why `capture_type` is not one doac writes ("none", "ratio_threshold",
// "abs_<w>x<h>", "timeout_best_effort"), with the closest valid name; "" when
// it is one.
std::string CaptureTypeError(const std::string& capture_type);

std::string SummaryCsv(const std::vector<SummaryRow>& rows);  // header + rows
void WriteSummaryCsv(const std::string& path, const std::vector<SummaryRow>& rows);  // atomic
// Throws doac::Error "path:line: field: ..." for a malformed file or a value
// out of range: frame not an integer >= 0, bbox_w/bbox_h not finite in
// [0, 1e6], det_conf not in [0, 1], an unknown capture_type (CaptureTypeError).
std::vector<SummaryRow> ReadSummaryCsv(const std::string& path);

// The name of a source's own summary row inside its folder.
inline constexpr const char* kSourceRowFile = "summary-row.csv";

// Records that the source whose outputs are in `source_dir` finished, with
// its row (atomically; call it after everything else of the source is on
// disk). ForgetFinishedSource removes the record before a source is redone.
void MarkSourceFinished(const std::string& source_dir, const SummaryRow& row);
void ForgetFinishedSource(const std::string& source_dir);

struct FinishedSource {
  std::string dir;  // OUT/<name>
  SummaryRow row;
};
// The finished sources of a run folder (every OUT/*/summary-row.csv), sorted
// by video name. Throws doac::Error naming a record that cannot be read.
std::vector<FinishedSource> ListFinishedSources(const std::string& out_dir);

// Every summary under each of `paths`: a summary CSV file itself, or a
// folder's summary.csv, summary-shard-*.csv and finished sources (whose own
// rows win over a summary file's, as they are written last). Rows are merged
// by video (a video in two inputs is an error naming both), sorted by video
// name. A folder with none of these is an error.
std::vector<SummaryRow> CollectSummaries(const std::vector<std::string>& paths);

// The files CollectSummaries(paths) reads (summary CSVs and finished-source
// records), e.g. to refuse an output path that is one of them.
std::vector<std::string> SummaryInputs(const std::vector<std::string>& paths);

// The paper's aggregates, split by success (ratio/abs capture) and timeout.
struct SummaryStats {
  int sources = 0, success = 0, timeout = 0, none = 0;
  double success_rate = 0;  // success / sources
  double mean_frame_success = 0, mean_frame_timeout = 0;
  double mean_w_success = 0, mean_h_success = 0, mean_w_timeout = 0, mean_h_timeout = 0;
  double mean_conf_success = 0, mean_conf_timeout = 0;
};
SummaryStats ComputeStats(const std::vector<SummaryRow>& rows);

// The table and the aggregate lines, as `doac summarize` prints them.
std::string FormatSummary(const std::vector<SummaryRow>& rows);

}  // namespace doac

#endif  // DOAC_EVAL_SUMMARY_H_

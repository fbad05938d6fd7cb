// Offline replay: runs the mission controller over recorded video (with the
// models) or over perception traces (no models; thousands of frames a
// second), and writes what the drone would have done:
//
//   OUT/<source name>/events.csv     one row per processed frame
//   OUT/<source name>/captures/      capture JPEGs + JSON records
//   OUT/summary.csv                  one row per source (summary.h); with
//                                    --shard K/N: OUT/summary-shard-K-of-N.csv
#ifndef DOAC_EVAL_REPLAY_H_
#define DOAC_EVAL_REPLAY_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/config.h"
#include "eval/summary.h"
#include "perception/perceiver.h"
#include "run/recorded_source.h"  // IsTraceSource

namespace doac {

struct ReplayOptions {
  std::string out_dir;
  std::string profile = "paper";  // mission profile: paper | orbit
  Json config = Json::object();   // full configuration tree (after --set)
  PerceptionOptions perception;   // detector_path / pose_path for video sources
  int jobs = 1;                   // sources replayed in parallel
  int shard_k = 0, shard_n = 1;   // take sources k, k+n, k+2n, ...
  bool write_images = true;       // capture JPEGs when frames are available
  // Called with one-line progress and warnings ("x.jsonl: no video; captures
  // are JSON records only"). Default: stderr.
  std::function<void(const std::string&)> log;
};

struct ReplayResult {
  std::string source;  // as given
  std::string name;    // output folder name under out_dir
  int64_t frames = 0;  // frames processed
  int64_t captures = 0;
  double seconds = 0;  // wall time of this source
  SummaryRow summary;
};

// Sources k, k+n, ... of `sources` (k from 0). Throws doac::Error for k >= n or n < 1.
std::vector<std::string> SelectShard(const std::vector<std::string>& sources, int k, int n);
// Parses "K/N"; throws doac::Error naming --shard.
void ParseShard(const std::string& text, int* k, int* n);

// Replays one source into `out_dir/name` through the mission loop
// (run/mission_loop.h) with no vehicle. Throws doac::Error for bad input.
ReplayResult ReplayOne(const std::string& source, const std::string& name,
                       const ReplayOptions& opts);

// `sources` with each folder of traces (*.jsonl) replaced by its traces, in
// name order; other folders (images) stay. Throws doac::Error for a folder
// holding both.
std::vector<std::string> ExpandSources(const std::vector<std::string>& sources);

// Replays the shard's sources (in parallel with opts.jobs) into the run
// folder opts.out_dir (eval/run_folder.h: one writer at a time, the summary
// updated atomically after every finished source, merged with the rows of
// earlier runs). Distinct output names are derived from the file stems.
// Results are in source order. What would fail every source (an unknown
// profile, a bad config or model, --out naming an input) throws before the
// folder is touched; a source that fails throws after the others finish.
std::vector<ReplayResult> Replay(const std::vector<std::string>& sources,
                                 const ReplayOptions& opts);

}  // namespace doac

#endif  // DOAC_EVAL_REPLAY_H_

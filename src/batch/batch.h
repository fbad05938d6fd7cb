// `doac batch`: a video archive processed on a cluster. Every video is one
// task: its perception trace, the mission replayed over it, and the captures,
// exactly what `doac replay` writes (eval/replay.h), into its own folder:
//
//   RUN/batch.json             the task list (videos, sizes, durations, shard
//                              of each); every shard computes the same one
//   RUN/<name>/trace.jsonl     what the models saw (media/trace.h)
//   RUN/<name>/events.csv      }
//   RUN/<name>/captures/       } as `doac replay` writes them
//   RUN/<name>/summary.csv     the video's row of the paper's Table 1
//   RUN/<name>/done.json       written last and atomically: the video is done
//   RUN/<name>/failed.json     instead of done.json: the video failed, and why
//   RUN/.locks/<name>          flock held while a process works on the video
//
// Videos go to shards longest first (duration, else file size), each to the
// least-loaded shard, so every shard computes the same split on its own.
// A rerun skips done videos and redoes any other from scratch, so a task
// killed at any moment (scancel, node failure, kill -9) loses only the video
// it was on. `doac summarize RUN` merges the done videos (ExpandBatchRuns).
#ifndef DOAC_BATCH_BATCH_H_
#define DOAC_BATCH_BATCH_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/config.h"
#include "eval/replay.h"

namespace doac {

struct BatchTask {
  std::string video;       // absolute path
  std::string srt;         // its sidecar, or empty when it has none
  std::string name;        // its folder under RUN: the file stem, made unique
  int64_t bytes = 0;       // file size
  double duration_s = -1;  // frames / fps; -1 when the video can't be probed
  double weight = 0;       // expected work: seconds of video (from size when unknown)
  int shard = 0;           // 0-based
};

// The videos of `input`: a folder searched recursively for video files
// (hidden files and folders left out), one
// video file, or a manifest (a text file with one video path per line; blank
// lines and lines starting with '#' are skipped; relative paths are taken
// from the manifest's folder). Sorted by path, names unique. Throws
// doac::Error naming the input (or "manifest:line") when it is unusable or
// holds no video.
std::vector<BatchTask> ListBatchTasks(const std::string& input);

// True for the file extensions ListBatchTasks takes as video (.mp4, .mov, ...).
bool IsVideoPath(const std::string& path);

// Fills duration_s (probing each video) and weight: the duration, or for a
// video that can't be probed, its size at the mean bytes per second of the
// others (its size alone when none can be probed).
void MeasureBatchTasks(std::vector<BatchTask>* tasks);

// Longest-first assignment to the least-loaded of `n` shards (ties: the
// lower name first, the lower shard). Deterministic. Throws for n < 1.
void AssignShards(std::vector<BatchTask>* tasks, int n);

// Which shard this process is, and where that came from.
struct BatchShard {
  int k = 0, n = 1;
  std::string from = "default";  // "SLURM_ARRAY_TASK_ID", "SLURM_PROCID", "--shard" or "default"
};

// SLURM_ARRAY_TASK_ID with SLURM_ARRAY_TASK_COUNT (or the array's
// SLURM_ARRAY_TASK_MIN/MAX/STEP), else SLURM_PROCID with SLURM_NTASKS (when
// more than one task), else `shard_flag` ("K/N"), else 0/1. `getenv` is
// injectable for tests. Throws doac::Error naming the variable or flag.
BatchShard ResolveShard(const std::function<const char*(const char*)>& getenv,
                        const std::string& shard_flag);

struct BatchOptions {
  std::string input;
  std::string out_dir;
  ReplayOptions replay;  // profile, config, perception, write_images (out_dir is set here)
  int every_n = 1;       // the models see frames 1, 1+N, ... (real timestamps)
  BatchShard shard;
  // What decides the results (models, profile, config, every_n, ...): a run
  // folder made with other options is refused, so results never mix.
  Json options = Json::object();
  std::function<void(const std::string&)> log;  // default: stderr
};

struct BatchReport {
  int videos = 0;   // in the whole batch
  int mine = 0;     // assigned to this shard
  int skipped = 0;  // done before (or being done by another process)
  int done = 0;     // finished now
  int failed = 0;   // failed now (each has a failed.json)
  double my_weight = 0, total_weight = 0;
};

// Runs this shard's videos. Throws doac::Error for bad input or options (and
// before any video when the models can't load); a video that fails is
// recorded and the others go on.
BatchReport RunBatch(const BatchOptions& opts);

// --- merging ------------------------------------------------------------

struct BatchStatus {
  std::string run_dir;
  int videos = 0;
  std::vector<std::string> done;                            // names
  std::vector<std::pair<std::string, std::string>> failed;  // name, error
  std::vector<std::string> missing;                         // not (yet) done or failed
  int running = 0;  // of the missing: being worked on right now (lock held)
};

// True when `dir` holds a batch.json.
bool IsBatchRun(const std::string& dir);
// Reads RUN/batch.json and the state of each video. Throws doac::Error naming
// the file when batch.json is unreadable.
BatchStatus ReadBatchStatus(const std::string& run_dir);
// Lines for `doac summarize`: "RUN: 7 videos: 5 done, 1 failed, 1 missing"
// and one line per failed or missing video.
std::string FormatBatchStatus(const BatchStatus& status);

// For `doac summarize`: every batch run folder in `paths` replaced by the
// summary.csv files of its done videos (other paths are kept), with the
// status of each batch run appended to `*report`.
std::vector<std::string> ExpandBatchRuns(const std::vector<std::string>& paths,
                                         std::string* report);

// --- submitting ---------------------------------------------------------

struct SbatchOptions {
  int array = 1;  // array tasks (shards)
  int cpus_per_task = 4;
  std::string mem = "16G";        // Slurm --mem, e.g. 8000M, 16G
  std::string time = "04:00:00";  // Slurm --time, e.g. 90, 4:00:00, 1-00:00:00
  std::string partition;          // empty: the cluster's default
  bool gpu = false;               // --gres=gpu:1
  std::string job_name = "doac-batch";
  std::string log_dir;               // where each task's output goes (%A_%a.out)
  std::vector<std::string> command;  // argv of the doac command each task runs
};

// The array job script. Throws doac::Error naming the flag of a bad value.
std::string SbatchScript(const SbatchOptions& opts);

// `arg` quoted for a POSIX shell (as is when it needs no quoting).
std::string ShellQuote(const std::string& arg);

}  // namespace doac

#endif  // DOAC_BATCH_BATCH_H_

// A run folder (`doac replay --out DIR`) is owned by one writer at a time and
// its summary is kept up to date source by source, so nothing finished is
// lost and nothing of two runs is mixed:
//
//   DIR/.doac.lock                 held (flock) while a run writes DIR; a
//                                  second writer is refused with one line
//   DIR/.doac-shard-K-of-N.lock    with --shard K/N: shards K of one split
//                                  share DIR, each K has one writer
//   DIR/summary.csv                (or summary-shard-K-of-N.csv) rewritten
//                                  atomically after every finished source:
//                                  the previous rows, with this run's sources
//                                  added or replaced, never dropped
//   DIR/<name>/summary-row.csv     the source's own row, written last
//
// Locks are released by the kernel when a process dies (kill -9 included).
// On start the temp files of dead processes are removed. A run that finishes
// no source leaves the folder as it found it (a folder it had to create is
// removed again).
#ifndef DOAC_EVAL_RUN_FOLDER_H_
#define DOAC_EVAL_RUN_FOLDER_H_

#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "eval/summary.h"

namespace doac {

struct RunFolderOptions {
  std::string dir;
  std::string flag = "--out";    // names the folder in errors
  int shard_k = 0, shard_n = 1;  // --shard K/N (n = 1: not sharded)
  // Progress and warnings ("DIR: removed 3 temp files of dead processes").
  std::function<void(const std::string&)> log;
};

class RunFolder {
 public:
  // Creates the folder when needed and takes its lock. Throws doac::Error
  //   "--out DIR: another doac process (pid 123 on host) is writing this
  //   folder; wait for it to finish or choose another --out"
  // when it is taken, and for a summary file that cannot be read.
  explicit RunFolder(RunFolderOptions opts);
  // Releases the lock; see the class comment for a run that finished nothing.
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  const std::string& dir() const { return opts_.dir; }
  // summary.csv, or summary-shard-K-of-N.csv.
  const std::string& summary_path() const { return summary_path_; }

  // Thread-safe. Call BeginSource before a source writes into DIR/<name>
  // (it stops counting the source's previous result as finished), then
  // exactly one of FinishSource (its row goes to DIR/<name>/summary-row.csv
  // and the summary) or FailSource (a source that failed before it wrote
  // anything keeps its previous result; one that had started loses it).
  void BeginSource(const std::string& name);
  void FinishSource(const std::string& name, const SummaryRow& row);
  void FailSource(const std::string& name);
  int finished() const;

 private:
  struct Previous {
    bool had_row = false, had_record = false;
    SummaryRow row;
    bool had_events = false;
    int64_t events_size = 0, events_mtime_ns = 0;
  };
  void Release();  // the locks; the folder when it was created for nothing
  std::string SourceDir(const std::string& name) const;
  void WriteSummaryLocked();
  void Log(const std::string& line) const;

  RunFolderOptions opts_;
  std::string summary_path_;
  bool created_dir_ = false;
  int main_fd_ = -1, shard_fd_ = -1;
  std::string main_lock_, shard_lock_;
  mutable std::mutex mu_;
  std::map<std::string, SummaryRow> rows_;    // by video: what the summary holds
  std::map<std::string, Previous> previous_;  // by name: before this run redid it
  int finished_ = 0;
};

}  // namespace doac

#endif  // DOAC_EVAL_RUN_FOLDER_H_

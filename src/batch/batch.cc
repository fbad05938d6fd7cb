#include "batch/batch.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>

#include "batch/trace_video.h"
#include "core/atomic_file.h"
#include "core/clock.h"
#include "core/error.h"
#include "core/text.h"
#include "eval/summary.h"
#include "media/srt.h"
#include "media/video_source.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

constexpr const char* kBatchFile = "batch.json";
constexpr const char* kDoneFile = "done.json";
constexpr const char* kFailedFile = "failed.json";
constexpr const char* kLockDir = ".locks";
// Folder names a video may not take (the job's own folders under RUN).
const std::set<std::string> kReserved = {"slurm-logs", ".locks"};

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

void DefaultLog(const std::string& line) {
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  std::fprintf(stderr, "%s\n", line.c_str());
}

std::string Absolute(const fs::path& p) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(fs::absolute(p), ec);
  return (ec ? fs::absolute(p) : a).lexically_normal().string();
}

BatchTask TaskFor(const fs::path& p) {
  BatchTask t;
  t.video = Absolute(p);
  std::error_code ec;
  t.bytes = static_cast<int64_t>(fs::file_size(t.video, ec));
  if (ec) t.bytes = 0;
  t.srt = FindSrtFor(t.video).value_or("");
  return t;
}

std::string HostName() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string SlurmJob() {
  const char* array_job = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* array_task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (array_job && array_task) return std::string(array_job) + "_" + array_task;
  const char* job = std::getenv("SLURM_JOB_ID");
  return job ? job : "";
}

std::string Fmt(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// An exclusive flock on RUN/.locks/<name>, released when this goes away
// (also when the process dies, however it dies).
class VideoLock {
 public:
  explicit VideoLock(const std::string& path) {
    fd_ = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error(path + ": cannot open lock file: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~VideoLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  VideoLock(const VideoLock&) = delete;
  VideoLock& operator=(const VideoLock&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

// True when another process holds the lock of `name` right now.
bool LockedElsewhere(const std::string& run_dir, const std::string& name) {
  const std::string path = (fs::path(run_dir) / kLockDir / name).string();
  std::error_code ec;
  if (!fs::exists(path, ec)) return false;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool busy = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  ::close(fd);
  return busy;
}

Json TaskJson(const BatchTask& t) {
  Json j = {{"name", t.name},     {"video", t.video},
            {"bytes", t.bytes},   {"duration_s", t.duration_s},
            {"weight", t.weight}, {"shard", t.shard}};
  if (!t.srt.empty()) j["srt"] = t.srt;
  return j;
}

// The first key whose value differs between two option objects.
std::string FirstDifference(const Json& a, const Json& b) {
  std::set<std::string> keys;
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
  }
  if (b.is_object()) {
    for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
  }
  for (const std::string& k : keys) {
    const Json va = a.is_object() && a.contains(k) ? a[k] : Json();
    const Json vb = b.is_object() && b.contains(k) ? b[k] : Json();
    if (va != vb) return k + " was " + va.dump() + ", now " + vb.dump();
  }
  return "";
}

Json ReadJsonFile(const std::string& path) {
  try {
    return Json::parse(ReadFile(path));
  } catch (const Json::exception& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
}

void CheckSameOptions(const std::string& batch_file, const Json& options) {
  std::error_code ec;
  if (!fs::exists(batch_file, ec)) return;
  const Json old = ReadJsonFile(batch_file);
  if (!old.is_object() || !old.contains("options")) {
    throw Error(batch_file + ": not a doac batch file (no \"options\")");
  }
  const std::string diff = FirstDifference(old["options"], options);
  if (!diff.empty()) {
    throw Error(batch_file + ": this run folder was made with other options (" + diff +
                "); use a new --out folder");
  }
}

}  // namespace

bool IsVideoPath(const std::string& path) {
  // Not .LRV/.LRF: cameras' low-resolution proxies of the same footage.
  static const std::set<std::string> kExt = {".mp4",  ".mov",  ".avi", ".mkv",  ".m4v", ".mts",
                                             ".m2ts", ".webm", ".mpg", ".mpeg", ".wmv", ".3gp"};
  return kExt.count(Lower(fs::path(path).extension().string())) > 0;
}

std::vector<BatchTask> ListBatchTasks(const std::string& input) {
  if (input.empty()) throw Error("batch: no INPUT given");
  std::error_code ec;
  std::vector<BatchTask> tasks;
  if (fs::is_directory(input, ec)) {
    fs::recursive_directory_iterator it(input,
                                        fs::directory_options::follow_directory_symlink |
                                            fs::directory_options::skip_permission_denied,
                                        ec);
    if (ec) throw Error(input + ": cannot list folder: " + ec.message());
    for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) throw Error(input + ": cannot list folder: " + ec.message());
      const std::string file = it->path().filename().string();
      if (!file.empty() && file[0] == '.') {  // hidden, e.g. macOS "._DJI_0001.MP4" forks
        if (it->is_directory(ec)) it.disable_recursion_pending();
        continue;
      }
      if (it->is_regular_file(ec) && IsVideoPath(it->path().string())) {
        tasks.push_back(TaskFor(it->path()));
      }
    }
    if (tasks.empty()) throw Error(input + ": folder holds no video files");
  } else if (fs::is_regular_file(input, ec) && IsVideoPath(input)) {
    tasks.push_back(TaskFor(input));
  } else if (fs::is_regular_file(input, ec)) {
    std::istringstream in(ReadFile(input));
    const fs::path base = fs::path(input).parent_path();
    std::set<std::string> seen;
    std::string line;
    for (int no = 1; std::getline(in, line); ++no) {
      // Never print a binary file's bytes as a video name.
      const std::string not_text = NotTextReason(line);
      if (!not_text.empty()) {
        throw Error(input + ":" + std::to_string(no) + ": not a text manifest (" + not_text +
                    "); INPUT is a folder, a video, or a text file with one video path per line");
      }
      const std::string entry = Trim(line);
      if (entry.empty() || entry[0] == '#') continue;
      const std::string where = input + ":" + std::to_string(no) + ": " + entry;
      fs::path p(entry);
      if (p.is_relative()) p = base / p;
      if (!fs::is_regular_file(p, ec)) throw Error(where + ": no such video file");
      BatchTask t = TaskFor(p);
      if (!seen.insert(t.video).second) continue;  // listed twice: one task
      tasks.push_back(std::move(t));
    }
    if (tasks.empty()) throw Error(input + ": manifest lists no video");
  } else {
    throw Error(input + ": no such folder, video or manifest file");
  }
  std::sort(tasks.begin(), tasks.end(),
            [](const BatchTask& a, const BatchTask& b) { return a.video < b.video; });
  tasks.erase(
      std::unique(tasks.begin(), tasks.end(),
                  [](const BatchTask& a, const BatchTask& b) { return a.video == b.video; }),
      tasks.end());
  // Names: the stem, and stem_2, stem_3, ... for later videos of the same stem.
  std::set<std::string> used(kReserved.begin(), kReserved.end());
  for (BatchTask& t : tasks) {
    std::string base = fs::path(t.video).stem().string();
    if (base.empty() || base[0] == '.') base = "video" + base;
    std::string name = base;
    for (int k = 2; used.count(name); ++k) name = base + "_" + std::to_string(k);
    used.insert(name);
    t.name = name;
  }
  return tasks;
}

void MeasureBatchTasks(std::vector<BatchTask>* tasks) {
  double known_s = 0, known_bytes = 0;
  for (BatchTask& t : *tasks) {
    t.duration_s = -1;
    try {
      const std::unique_ptr<VideoSource> src = OpenVideoSource(t.video);
      if (src->frame_count() > 0 && src->fps() > 0) {
        t.duration_s = static_cast<double>(src->frame_count()) / src->fps();
        known_s += t.duration_s;
        known_bytes += static_cast<double>(t.bytes);
      }
    } catch (const std::exception&) {
      // Unprobeable (corrupt): weighed by size; its task records the error.
    }
  }
  const double s_per_byte = known_bytes > 0 ? known_s / known_bytes : 0;
  for (BatchTask& t : *tasks) {
    if (t.duration_s >= 0) {
      t.weight = t.duration_s;
    } else {
      t.weight = static_cast<double>(t.bytes) * (s_per_byte > 0 ? s_per_byte : 1.0);
    }
  }
}

void AssignShards(std::vector<BatchTask>* tasks, int n) {
  if (n < 1) throw Error("shards: " + std::to_string(n) + ": must be at least 1");
  std::vector<size_t> order(tasks->size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const BatchTask& x = (*tasks)[a];
    const BatchTask& y = (*tasks)[b];
    if (x.weight != y.weight) return x.weight > y.weight;
    return x.name < y.name;
  });
  std::vector<double> load(static_cast<size_t>(n), 0.0);
  for (size_t i : order) {
    const size_t k = static_cast<size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    (*tasks)[i].shard = static_cast<int>(k);
    load[k] += (*tasks)[i].weight;
  }
}

BatchShard ResolveShard(const std::function<const char*(const char*)>& getenv,
                        const std::string& shard_flag) {
  auto number = [&](const char* var, bool required, long long def) -> long long {
    const char* v = getenv(var);
    if (v == nullptr || *v == '\0') {
      if (required) throw Error(std::string(var) + ": not set");
      return def;
    }
    char* end = nullptr;
    errno = 0;
    const long long x = std::strtoll(v, &end, 10);
    if (errno != 0 || end == v || *end != '\0') {
      throw Error(std::string(var) + "=" + v + ": not a whole number");
    }
    return x;
  };
  BatchShard s;
  const char* array_id = getenv("SLURM_ARRAY_TASK_ID");
  if (array_id != nullptr && *array_id != '\0') {
    const long long id = number("SLURM_ARRAY_TASK_ID", true, 0);
    const long long min = number("SLURM_ARRAY_TASK_MIN", false, 0);
    const long long step = number("SLURM_ARRAY_TASK_STEP", false, 1);
    long long count = number("SLURM_ARRAY_TASK_COUNT", false, -1);
    if (step < 1) throw Error("SLURM_ARRAY_TASK_STEP=" + std::to_string(step) + ": must be >= 1");
    if (count < 0) {
      const char* max = getenv("SLURM_ARRAY_TASK_MAX");
      if (max == nullptr || *max == '\0') {
        throw Error(
            "SLURM_ARRAY_TASK_ID is set but neither SLURM_ARRAY_TASK_COUNT nor "
            "SLURM_ARRAY_TASK_MAX is");
      }
      count = (number("SLURM_ARRAY_TASK_MAX", true, 0) - min) / step + 1;
    }
    const long long k = (id - min) / step;
    if ((id - min) % step != 0 || k < 0 || k >= count) {
      throw Error("SLURM_ARRAY_TASK_ID=" + std::to_string(id) + ": not one of " +
                  std::to_string(count) + " evenly spaced array tasks from " + std::to_string(min) +
                  " (step " + std::to_string(step) + "); submit the whole array, e.g. --array=0-" +
                  std::to_string(count - 1));
    }
    s.k = static_cast<int>(k);
    s.n = static_cast<int>(count);
    s.from = "SLURM_ARRAY_TASK_ID";
    return s;
  }
  const long long ntasks = number("SLURM_NTASKS", false, 1);
  if (ntasks > 1) {
    const long long procid = number("SLURM_PROCID", true, 0);
    if (procid < 0 || procid >= ntasks) {
      throw Error("SLURM_PROCID=" + std::to_string(procid) +
                  ": must be below SLURM_NTASKS=" + std::to_string(ntasks));
    }
    s.k = static_cast<int>(procid);
    s.n = static_cast<int>(ntasks);
    s.from = "SLURM_PROCID";
    return s;
  }
  if (!shard_flag.empty()) {
    ParseShard(shard_flag, &s.k, &s.n);
    s.from = "--shard";
  }
  return s;
}

BatchReport RunBatch(const BatchOptions& opts_in) {
  BatchOptions opts = opts_in;
  if (!opts.log) opts.log = DefaultLog;
  if (opts.out_dir.empty()) throw Error("--out: no output folder given");
  if (opts.every_n < 1) {
    throw Error("--every-n " + std::to_string(opts.every_n) + ": must be at least 1");
  }
  const BatchShard& sh = opts.shard;
  if (sh.n < 1 || sh.k < 0 || sh.k >= sh.n) {
    throw Error("shard " + std::to_string(sh.k) + "/" + std::to_string(sh.n) + ": need 0 <= K < N");
  }

  std::vector<BatchTask> tasks = ListBatchTasks(opts.input);
  MeasureBatchTasks(&tasks);
  AssignShards(&tasks, sh.n);

  const std::string run = opts.out_dir;
  const std::string batch_file = (fs::path(run) / kBatchFile).string();
  CheckSameOptions(batch_file, opts.options);

  BatchReport rep;
  rep.videos = static_cast<int>(tasks.size());
  std::vector<const BatchTask*> mine;
  bool work_left = false;
  for (const BatchTask& t : tasks) {
    rep.total_weight += t.weight;
    if (t.shard != sh.k) continue;
    mine.push_back(&t);
    rep.my_weight += t.weight;
    std::error_code ec;
    work_left |= !fs::exists(fs::path(run) / t.name / kDoneFile, ec);
  }
  // The models load before anything is written: a run that fails on them
  // leaves the run folder as it was.
  ReplayOptions ro = opts.replay;
  std::unique_ptr<Perceiver> perceiver;
  if (work_left) {
    if (ro.perception.detector_path.empty()) {
      throw Error("--detector: batch runs the models on every video; give a detector");
    }
    perceiver = MakePerceiver(ro.perception);
  }

  MakeDirs(run);
  MakeDirs((fs::path(run) / kLockDir).string());
  {
    // Every shard writes the same file; the rename makes that safe.
    Json j = {{"doac_batch", 1},
              {"input", Absolute(opts.input)},
              {"shards", sh.n},
              {"options", opts.options},
              {"tasks", Json::array()}};
    for (const BatchTask& t : tasks) j["tasks"].push_back(TaskJson(t));
    WriteFileAtomic(batch_file, j.dump(2) + "\n");
  }

  // Longest first within the shard too.
  std::stable_sort(mine.begin(), mine.end(),
                   [](const BatchTask* a, const BatchTask* b) { return a->weight > b->weight; });
  rep.mine = static_cast<int>(mine.size());
  opts.log("batch: shard " + std::to_string(sh.k) + "/" + std::to_string(sh.n) + " (from " +
           sh.from + "): " + std::to_string(rep.mine) + " of " + std::to_string(rep.videos) +
           " videos, " + Fmt("%.1f", rep.my_weight) + " of " + Fmt("%.1f", rep.total_weight) +
           " s of video (" +
           Fmt("%.0f", rep.total_weight > 0 ? 100 * rep.my_weight / rep.total_weight : 0) + "%)");

  ro.out_dir = run;
  ro.jobs = 1;
  ro.shard_k = 0;
  ro.shard_n = 1;
  if (!ro.log) ro.log = opts.log;
  const std::string shard_text = std::to_string(sh.k) + "/" + std::to_string(sh.n);

  for (const BatchTask* t : mine) {
    const fs::path dir = fs::path(run) / t->name;
    const std::string done_file = (dir / kDoneFile).string();
    std::error_code ec;
    if (fs::exists(done_file, ec)) {
      opts.log("batch: " + t->name + ": done before; skipped");
      ++rep.skipped;
      continue;
    }
    VideoLock lock((fs::path(run) / kLockDir / t->name).string());
    if (!lock.held()) {
      opts.log("batch: " + t->name + ": another process is on it; skipped");
      ++rep.skipped;
      continue;
    }
    if (fs::exists(done_file, ec)) {  // finished while we took the lock
      ++rep.skipped;
      continue;
    }
    if (fs::exists(dir, ec)) {
      opts.log("batch: " + t->name + ": left unfinished (or failed) before; redoing it");
      fs::remove_all(dir, ec);
      if (ec) throw Error(dir.string() + ": cannot remove: " + ec.message());
    }
    if (!perceiver) perceiver = MakePerceiver(ro.perception);  // done.json went away since
    const auto t0 = std::chrono::steady_clock::now();
    try {
      MakeDirs(dir.string());
      const std::string trace = (dir / "trace.jsonl").string();
      TraceVideoOptions tvo;
      tvo.every_n = opts.every_n;
      tvo.pipeline = PipelineFor(ro.perception);
      tvo.model_files = {ro.perception.detector_path, ro.perception.pose_path};
      const TraceVideoStats ts = TraceVideo(OpenVideoSource(t->video), *perceiver, trace, tvo);
      ReplayResult r = ReplayOne(trace, t->name, ro);
      RecordDecodeStats(ts.decode, &r.summary);  // the video's, not the trace's
      WriteSummaryCsv((dir / "summary.csv").string(), {r.summary});
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const Json done = {{"doac_batch_done", 1},
                         {"name", t->name},
                         {"video", t->video},
                         {"frames_read", ts.frames_read},
                         {"frames_processed", ts.processed},
                         {"every_n", opts.every_n},
                         {"detections", ts.detections},
                         {"captures", r.captures},
                         {"capture_type", r.summary.capture_type},
                         {"precision", PrecisionJsonIfKnown(perceiver->precision_report())},
                         {"seconds", secs},
                         {"shard", shard_text},
                         {"host", HostName()},
                         {"slurm_job", SlurmJob()},
                         {"finished", UtcNowIso()}};
      WriteFileAtomic(done_file, done.dump(2) + "\n");  // last: now the video is done
      ++rep.done;
      opts.log("batch: " + t->name + ": done: " + std::to_string(ts.processed) + " of " +
               std::to_string(ts.frames_read) + " frames, " + r.summary.capture_type +
               " at frame " + std::to_string(r.summary.frame) + " (" + Fmt("%.1f", secs) + " s)");
    } catch (const std::exception& e) {
      // Nothing half-made stays: only the record of what went wrong.
      fs::remove_all(dir, ec);
      const Json failed = {{"doac_batch_failed", 1},  {"name", t->name},
                           {"video", t->video},       {"error", e.what()},
                           {"shard", shard_text},     {"host", HostName()},
                           {"slurm_job", SlurmJob()}, {"finished", UtcNowIso()}};
      WriteFileAtomic((dir / kFailedFile).string(), failed.dump(2) + "\n");
      ++rep.failed;
      opts.log("batch: " + t->name + ": failed: " + e.what());
    }
  }
  return rep;
}

// --- merging ------------------------------------------------------------

bool IsBatchRun(const std::string& dir) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(dir) / kBatchFile, ec);
}

BatchStatus ReadBatchStatus(const std::string& run_dir) {
  const std::string path = (fs::path(run_dir) / kBatchFile).string();
  const Json j = ReadJsonFile(path);
  if (!j.is_object() || !j.contains("tasks") || !j["tasks"].is_array()) {
    throw Error(path + ": not a doac batch file (no \"tasks\" list)");
  }
  BatchStatus s;
  s.run_dir = run_dir;
  for (const Json& t : j["tasks"]) {
    if (!t.is_object() || !t.contains("name") || !t["name"].is_string()) {
      throw Error(path + ": a task has no \"name\"");
    }
    const std::string name = t["name"].get<std::string>();
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
      throw Error(path + ": task name \"" + name + "\" is not a folder name");
    }
    ++s.videos;
    const fs::path dir = fs::path(run_dir) / name;
    std::error_code ec;
    if (fs::exists(dir / kDoneFile, ec)) {
      s.done.push_back(name);
    } else if (fs::exists(dir / kFailedFile, ec)) {
      std::string error = "unknown error";
      try {
        const Json f = ReadJsonFile((dir / kFailedFile).string());
        if (f.is_object() && f.contains("error") && f["error"].is_string()) {
          error = f["error"].get<std::string>();
        }
      } catch (const Error& e) {
        error = e.what();
      }
      s.failed.emplace_back(name, error);
    } else {
      s.missing.push_back(name);
      if (LockedElsewhere(run_dir, name)) ++s.running;
    }
  }
  return s;
}

std::string FormatBatchStatus(const BatchStatus& s) {
  std::string out = s.run_dir + ": " + std::to_string(s.videos) +
                    " videos: " + std::to_string(s.done.size()) + " done, " +
                    std::to_string(s.failed.size()) + " failed, " +
                    std::to_string(s.missing.size()) + " missing";
  if (s.running > 0) out += " (" + std::to_string(s.running) + " being worked on)";
  out += "\n";
  for (const auto& [name, error] : s.failed) out += "  failed  " + name + ": " + error + "\n";
  for (const std::string& name : s.missing) out += "  missing " + name + "\n";
  return out;
}

std::vector<std::string> ExpandBatchRuns(const std::vector<std::string>& paths,
                                         std::string* report) {
  std::vector<std::string> out;
  for (const std::string& p : paths) {
    if (!IsBatchRun(p)) {
      out.push_back(p);
      continue;
    }
    const BatchStatus s = ReadBatchStatus(p);
    for (const std::string& name : s.done) {
      out.push_back((fs::path(p) / name / "summary.csv").string());
    }
    if (report) *report += FormatBatchStatus(s);
  }
  return out;
}

// --- submitting ---------------------------------------------------------

std::string ShellQuote(const std::string& arg) {
  static const std::regex kSafe("[A-Za-z0-9_./:=,+@%^-]+");
  if (!arg.empty() && std::regex_match(arg, kSafe)) return arg;
  std::string q = "'";
  for (char c : arg) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

std::string SbatchScript(const SbatchOptions& o) {
  if (o.array < 1) throw Error("--array " + std::to_string(o.array) + ": must be at least 1");
  if (o.cpus_per_task < 1) {
    throw Error("--cpus-per-task " + std::to_string(o.cpus_per_task) + ": must be at least 1");
  }
  if (!std::regex_match(o.mem, std::regex("[0-9]+[KMGT]?"))) {
    throw Error("--mem " + o.mem + ": expected a size such as 8000M or 16G");
  }
  // Slurm's forms: minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS.
  if (!std::regex_match(o.time, std::regex("([0-9]+-)?[0-9]+(:[0-9]+){0,2}"))) {
    throw Error("--time " + o.time + ": expected minutes, HH:MM:SS or D-HH:MM:SS");
  }
  if (!o.partition.empty() && !std::regex_match(o.partition, std::regex("[A-Za-z0-9_.,-]+"))) {
    throw Error("--partition " + o.partition + ": not a partition name");
  }
  if (!std::regex_match(o.job_name, std::regex("[A-Za-z0-9_.-]+"))) {
    throw Error("--job-name " + o.job_name + ": use letters, digits, '_', '.', '-'");
  }
  if (o.command.empty()) throw Error("sbatch: no command to run");
  std::string s = "#!/bin/bash\n";
  s += "# Written by `doac batch --emit-sbatch`. Submit it with sbatch.\n";
  s += "# Each array task takes its share of the videos (SLURM_ARRAY_TASK_ID);\n";
  s += "# resubmitting skips finished videos. Then: doac summarize <RUN>\n";
  s += "#SBATCH --job-name=" + o.job_name + "\n";
  s += "#SBATCH --array=0-" + std::to_string(o.array - 1) + "\n";
  s += "#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(o.cpus_per_task) + "\n";
  s += "#SBATCH --mem=" + o.mem + "\n";
  s += "#SBATCH --time=" + o.time + "\n";
  if (!o.partition.empty()) s += "#SBATCH --partition=" + o.partition + "\n";
  if (o.gpu) s += "#SBATCH --gres=gpu:1\n";
  if (!o.log_dir.empty()) {
    s += "#SBATCH --output=" + (fs::path(o.log_dir) / "%A_%a.out").string() + "\n";
  }
  s += "set -euo pipefail\n";
  s += "exec";
  for (const std::string& a : o.command) s += " " + ShellQuote(a);
  s += "\n";
  return s;
}

}  // namespace doac

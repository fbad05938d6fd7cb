#include "eval/replay.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <opencv2/core.hpp>
#include <set>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "eval/run_folder.h"
#include "media/trace.h"
#include "mission/controller.h"
#include "run/mission_loop.h"
#include "run/recorded_source.h"

namespace doac {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

void DefaultLog(const std::string& line) {
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  std::fprintf(stderr, "%s\n", line.c_str());
}

std::string StemName(const std::string& path) {
  std::string s = fs::path(path).filename().string();
  for (const char* ext : {".jsonl", ".trace"}) {
    const std::string e = ext;
    if (s.size() > e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0) {
      s.resize(s.size() - e.size());
    }
  }
  if (!IsTraceSource(path)) s = fs::path(s).stem().string();
  return s.empty() ? "source" : s;
}

// The summary name of a source: the video's stem (for a trace, the video its
// header names), made unique over the whole source list.
std::vector<std::string> UniqueNames(const std::vector<std::string>& sources) {
  std::vector<std::string> names;
  std::map<std::string, int> used;
  for (const std::string& s : sources) {
    std::string base = StemName(s);
    if (IsTraceSource(s)) {
      try {
        const TraceReader r(s, [](const std::string&) {});  // ReplayOne warns
        if (!r.header().source.empty()) base = StemName(r.header().source);
      } catch (const Error&) {
        // ReplayOne reports it.
      }
    }
    std::string name = base;
    for (int k = 2; used.count(name); ++k) name = base + "_" + std::to_string(k);
    used[name] = 1;
    names.push_back(name);
  }
  return names;
}

}  // namespace

std::vector<std::string> SelectShard(const std::vector<std::string>& sources, int k, int n) {
  if (n < 1 || k < 0 || k >= n) {
    throw Error("--shard " + std::to_string(k) + "/" + std::to_string(n) +
                ": expected K/N with 0 <= K < N");
  }
  std::vector<std::string> out;
  for (size_t i = static_cast<size_t>(k); i < sources.size(); i += static_cast<size_t>(n)) {
    out.push_back(sources[i]);
  }
  return out;
}

void ParseShard(const std::string& text, int* k, int* n) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument(text);
    size_t a = 0, b = 0;
    *k = std::stoi(text.substr(0, slash), &a);
    *n = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw std::invalid_argument(text);
  } catch (const std::logic_error&) {
    throw Error("--shard " + text + ": expected K/N, e.g. 0/4");
  }
  if (*n < 1 || *k < 0 || *k >= *n) throw Error("--shard " + text + ": need 0 <= K < N");
}

ReplayResult ReplayOne(const std::string& source, const std::string& name,
                       const ReplayOptions& opts_in) {
  ReplayOptions opts = opts_in;
  if (!opts.log) opts.log = DefaultLog;
  const auto t_start = Clock::now();
  ReplayResult res;
  res.source = source;
  res.name = name;
  res.summary.video = name;

  RecordedSourceOptions ro;
  ro.want_images = opts.write_images;
  ro.perception = opts.perception;
  ro.log = opts.log;
  std::unique_ptr<FrameSource> feed = OpenRecordedSource(source, ro);

  // Class names let mission.classes name classes ("zebra").
  Json cfg = opts.config.is_object() ? opts.config : Json::object();
  const std::vector<std::string> names = feed->ClassNames();
  if (!names.empty() && !(cfg.contains("mission") && cfg["mission"].contains("class_names"))) {
    cfg["mission"]["class_names"] = names;
  }
  // Recorded video does not move when the controller commands, so the
  // tracker must not subtract the commanded ego-motion from what it sees.
  if (!(cfg.contains("mission") && cfg["mission"].contains("ego_motion"))) {
    cfg["mission"]["ego_motion"] = "none";
  }

  MissionLoopOptions lo;
  lo.make_controller = [&] { return MakeController(opts.profile, cfg); };
  lo.out_dir = (fs::path(opts.out_dir) / name).string();
  lo.write_images = opts.write_images;
  lo.capture.source = source;
  lo.capture.class_names = names;
  lo.capture.config_digest = ConfigDigest(cfg);
  lo.capture.precision = feed->Precision();
  lo.capture.reid = ReidContextFromConfig(
      cfg, "",
      IsTraceSource(source) ? "" : fs::path(opts.perception.detector_path).filename().string());
  lo.log = opts.log;
  const MissionResult m = RunMission(feed.get(), lo);

  res.frames = m.frames;
  res.captures = static_cast<int64_t>(m.captures.size());
  if (!m.captures.empty()) {
    // Table 1: the frame the capture fired at, with the captured box.
    const MissionCapture& c = m.captures.front();
    res.summary.frame = c.fired_at;
    res.summary.capture_type = c.decision.reason;
    res.summary.bbox_w = c.decision.box.w();
    res.summary.bbox_h = c.decision.box.h();
    res.summary.det_conf = c.decision.conf;
  } else {
    res.summary.frame = m.last_frame_idx;
  }
  RecordDecodeStats(feed->decode_stats(), &res.summary);
  res.seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
  return res;
}

std::vector<std::string> ExpandSources(const std::vector<std::string>& sources) {
  std::vector<std::string> out;
  for (const std::string& s : sources) {
    std::error_code ec;
    if (!fs::is_directory(s, ec)) {
      out.push_back(s);
      continue;
    }
    std::vector<std::string> traces;
    bool images = false;
    for (const auto& e : fs::directory_iterator(s, ec)) {
      if (!e.is_regular_file(ec)) continue;
      if (IsTraceSource(e.path().string())) traces.push_back(e.path().string());
      if (IsImagePath(e.path().string())) images = true;
    }
    if (traces.empty()) {
      out.push_back(s);  // an image folder (the video source says when it holds none)
    } else if (images) {
      throw Error(s + ": holds both images and traces (*.jsonl); give the traces as sources, or " +
                  "a folder of images only");
    } else {
      std::sort(traces.begin(), traces.end());
      out.insert(out.end(), traces.begin(), traces.end());
    }
  }
  return out;
}

std::vector<ReplayResult> Replay(const std::vector<std::string>& given_sources,
                                 const ReplayOptions& opts_in) {
  ReplayOptions opts = opts_in;
  if (!opts.log) opts.log = DefaultLog;
  if (given_sources.empty()) throw Error("replay: no SOURCE given");
  if (opts.out_dir.empty()) throw Error("--out: no output folder given");
  if (opts.jobs < 1) throw Error("--jobs " + std::to_string(opts.jobs) + ": must be at least 1");
  const std::vector<std::string> all_sources = ExpandSources(given_sources);
  // Names over the whole list, so every shard names a source the same way.
  const std::vector<std::string> all_names = UniqueNames(all_sources);
  std::vector<size_t> picked;
  {
    SelectShard(all_sources, opts.shard_k, opts.shard_n);  // validates K/N
    for (size_t i = static_cast<size_t>(opts.shard_k); i < all_sources.size();
         i += static_cast<size_t>(opts.shard_n)) {
      picked.push_back(i);
    }
  }
  std::vector<std::string> inputs = given_sources;  // folders of traces too
  inputs.insert(inputs.end(), all_sources.begin(), all_sources.end());
  RefuseOverwritingInput(opts.out_dir, inputs, "--out");
  // What would fail every source fails once, before the folder is touched.
  {
    Json cfg = opts.config.is_object() ? opts.config : Json::object();
    if (!cfg.contains("mission") || !cfg["mission"].contains("class_names")) {
      cfg["mission"]["class_names"] = Json::array();  // names come with each source
      if (cfg["mission"].contains("classes")) cfg["mission"].erase("classes");
    }
    MakeController(opts.profile, cfg);
    for (size_t i : picked) {
      if (IsTraceSource(all_sources[i])) continue;
      if (opts.perception.detector_path.empty()) {
        throw Error(all_sources[i] + ": replaying a video needs --detector (and --pose for " +
                    "poses); traces (*.jsonl) need neither");
      }
      MakePerceiver(opts.perception);  // a bad model file is named once
      break;
    }
  }
  RunFolderOptions rfo;
  rfo.dir = opts.out_dir;
  rfo.shard_k = opts.shard_k;
  rfo.shard_n = opts.shard_n;
  rfo.log = opts.log;
  RunFolder folder(rfo);

  std::vector<ReplayResult> results(picked.size());
  std::vector<std::string> errors(picked.size());
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t j = next++; j < picked.size(); j = next++) {
      const size_t i = picked[j];
      try {
        folder.BeginSource(all_names[i]);
        results[j] = ReplayOne(all_sources[i], all_names[i], opts);
        const ReplayResult& r = results[j];
        folder.FinishSource(r.name, r.summary);
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "replay: %s: %lld frames, %s at frame %lld (%.2f s, %.0f fps)",
                      r.name.c_str(), static_cast<long long>(r.frames),
                      r.summary.capture_type.c_str(), static_cast<long long>(r.summary.frame),
                      r.seconds, r.seconds > 0 ? r.frames / r.seconds : 0.0);
        opts.log(buf);
      } catch (const std::exception& e) {
        errors[j] = e.what();
        try {
          folder.FailSource(all_names[i]);
        } catch (const std::exception& e2) {
          opts.log(std::string("replay: ") + e2.what());
        }
        opts.log(std::string("replay: ") + all_sources[i] + ": failed: " + e.what());
      }
    }
  };
  const int threads = std::min<int>(opts.jobs, static_cast<int>(picked.size()));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();

  int failed = 0;
  std::string first_error;
  for (size_t j = 0; j < picked.size(); ++j) {
    if (!errors[j].empty() && failed++ == 0) first_error = errors[j];
  }
  if (failed) {
    throw Error(first_error + (failed > 1
                                   ? " (and " + std::to_string(failed - 1) + " more failed sources)"
                                   : ""));
  }
  return results;
}

}  // namespace doac

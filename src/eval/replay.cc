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
#include "eval/events_log.h"
#include "eval/run_folder.h"
#include "media/capture_writer.h"
#include "media/srt.h"
#include "media/trace.h"
#include "media/video_source.h"
#include "mission/controller.h"

namespace doac {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void DefaultLog(const std::string& line) {
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  std::fprintf(stderr, "%s\n", line.c_str());
}

// Where the frames of one source come from: a trace or a video + perceiver.
class FrameFeed {
 public:
  virtual ~FrameFeed() = default;
  // Fills detections, index, time; false at the end.
  virtual bool Next(FrameInput* in) = 0;
  // The image of frame `idx` for a capture, or an empty Mat when there is none.
  virtual cv::Mat ImageOf(int64_t idx) = 0;
  virtual double fps() const = 0;
  virtual std::vector<std::string> class_names() const = 0;
  // The video whose sidecar carries telemetry (may be empty).
  virtual std::string video_path() const = 0;
};

// A trace, plus (optionally) the video it names, for capture images.
class TraceFeed : public FrameFeed {
 public:
  TraceFeed(const std::string& path, const ReplayOptions& opts) : reader_(path) {
    const TraceHeader& h = reader_.header();
    width_ = h.width;
    height_ = h.height;
    if (!h.source.empty()) {
      video_ = h.source;
      std::error_code ec;
      if (!fs::exists(video_, ec) && fs::path(video_).is_relative()) {
        // A relative path is tried beside the trace too.
        const fs::path beside = fs::path(path).parent_path() / video_;
        if (fs::exists(beside, ec)) video_ = beside.string();
      }
    }
    if (!opts.write_images) {
      // Capture records only, by request.
    } else if (video_.empty()) {
      opts.log(path + ": trace names no video; captures are JSON records only");
    } else if (!fs::exists(video_)) {
      opts.log(path + ": video " + video_ + " not found; captures are JSON records only");
    } else {
      video_src_ = OpenVideoSource(video_);
      if (width_ == 0 || height_ == 0) {
        width_ = video_src_->width();
        height_ = video_src_->height();
      } else if (video_src_->width() != width_ || video_src_->height() != height_) {
        opts.log(path + ": video " + video_ + " is " + std::to_string(video_src_->width()) + "x" +
                 std::to_string(video_src_->height()) + " but the trace is " +
                 std::to_string(width_) + "x" + std::to_string(height_) +
                 "; captures are JSON records only");
        video_src_.reset();
      }
    }
    if (width_ <= 0 || height_ <= 0) {
      throw Error(path + ": trace header has no frame size (width/height) and no video");
    }
    if (video_.empty()) video_ = path;  // a sidecar may sit beside the trace
  }

  bool Next(FrameInput* in) override {
    if (!reader_.Next(&frame_)) return false;
    in->frame_idx = frame_.frame;
    in->t = frame_.t;
    in->width = width_;
    in->height = height_;
    in->detections.swap(frame_.detections);
    return true;
  }

  cv::Mat ImageOf(int64_t idx) override {
    VideoFrame f;
    if (video_src_ && video_src_->ReadAt(idx, &f)) return f.bgr;
    return cv::Mat();
  }
  double fps() const override {
    if (reader_.header().fps > 0) return reader_.header().fps;
    return video_src_ ? video_src_->fps() : 30;
  }
  std::vector<std::string> class_names() const override {
    std::vector<std::string> names;
    for (const auto& [id, name] : reader_.header().det_classes) {
      if (id < 0 || id > 10000) continue;
      if (static_cast<int>(names.size()) <= id) names.resize(id + 1);
      names[id] = name;
    }
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i].empty()) names[i] = std::to_string(i);
    }
    return names;
  }
  std::string video_path() const override { return video_; }

 private:
  TraceReader reader_;
  TraceFrame frame_;
  int width_ = 0, height_ = 0;
  std::string video_;
  std::unique_ptr<VideoSource> video_src_;
};

// A video through the real models.
class VideoFeed : public FrameFeed {
 public:
  VideoFeed(const std::string& path, const ReplayOptions& opts) : path_(path) {
    if (opts.perception.detector_path.empty()) {
      throw Error(path + ": replaying a video needs --detector (and --pose for poses)");
    }
    video_ = OpenVideoSource(path);
    perceiver_ = MakePerceiver(opts.perception);
    if (!perceiver_->HasPose()) {
      opts.log(path + ": no pose model (--pose); the mission will never see a flank");
    }
  }

  bool Next(FrameInput* in) override {
    if (!video_->Read(&cur_)) return false;
    in->frame_idx = cur_.index;
    in->t = cur_.t;
    in->width = cur_.bgr.cols;
    in->height = cur_.bgr.rows;
    in->detections = perceiver_->Process(cur_.bgr);
    return true;
  }

  cv::Mat ImageOf(int64_t idx) override {
    if (idx == cur_.index) return cur_.bgr;
    // An earlier frame (the paper's timeout keeps the approach's best box):
    // fetch it, then put the reader back where it was.
    VideoFrame old;
    const int64_t here = cur_.index;
    const bool ok = video_->ReadAt(idx, &old);
    VideoFrame again;
    if (!video_->ReadAt(here, &again)) {
      throw Error(path_ + ": cannot seek back to frame " + std::to_string(here));
    }
    return ok ? old.bgr : cv::Mat();
  }
  double fps() const override { return video_->fps(); }
  std::vector<std::string> class_names() const override { return perceiver_->DetClasses(); }
  std::string video_path() const override { return path_; }

 private:
  std::string path_;
  std::unique_ptr<VideoSource> video_;
  std::unique_ptr<Perceiver> perceiver_;
  VideoFrame cur_;
};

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

bool IsTraceSource(const std::string& source) {
  const std::string ext = fs::path(source).extension().string();
  return ext == ".jsonl" || ext == ".JSONL";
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

  std::unique_ptr<FrameFeed> feed;
  if (IsTraceSource(source)) {
    feed = std::make_unique<TraceFeed>(source, opts);
  } else {
    feed = std::make_unique<VideoFeed>(source, opts);
  }

  // Class names let mission.classes name classes ("zebra").
  Json cfg = opts.config.is_object() ? opts.config : Json::object();
  const std::vector<std::string> names = feed->class_names();
  if (!names.empty() && !(cfg.contains("mission") && cfg["mission"].contains("class_names"))) {
    cfg["mission"]["class_names"] = names;
  }
  // Recorded video does not move when the controller commands, so the
  // tracker must not subtract the commanded ego-motion from what it sees.
  if (!(cfg.contains("mission") && cfg["mission"].contains("ego_motion"))) {
    cfg["mission"]["ego_motion"] = "none";
  }
  std::unique_ptr<Controller> ctl = MakeController(opts.profile, cfg);
  const std::string digest = ConfigDigest(cfg);

  std::string warning;
  const std::optional<SrtTrack> srt = LoadSidecar(feed->video_path(), &warning);
  if (!warning.empty()) opts.log(warning);
  const double fps = feed->fps();

  const std::string dir = (fs::path(opts.out_dir) / name).string();
  MakeDirs(dir);
  EventsLog events((fs::path(dir) / "events.csv").string());
  CaptureWriterOptions cwo;
  cwo.dir = (fs::path(dir) / "captures").string();
  CaptureWriter captures(cwo);

  FrameInput in;
  int64_t last_frame = 0;
  while (!ctl->Done()) {
    const auto t0 = Clock::now();
    if (!feed->Next(&in)) break;
    in.telemetry.reset();
    if (srt) in.telemetry = srt->AtFrame(in.frame_idx, fps);
    const ControlOutput out = ctl->Step(in);
    const double ms = MsSince(t0);
    events.Write(in, out, ms);
    ++res.frames;
    last_frame = in.frame_idx;
    if (!out.capture) continue;

    const CaptureDecision& c = *out.capture;
    const int64_t cap_frame = c.frame_idx > 0 ? c.frame_idx : in.frame_idx;
    CaptureRecord rec;
    rec.source = source;
    rec.profile = ctl->Name();
    rec.frame_idx = cap_frame;
    rec.t = fps > 0 ? (cap_frame - 1) / fps : in.t;
    if (cap_frame == in.frame_idx) rec.t = in.t;
    rec.reason = c.reason;
    rec.box = c.box;
    rec.conf = c.conf;
    rec.cls = c.cls;
    if (c.cls >= 0 && c.cls < static_cast<int>(names.size())) rec.cls_name = names[c.cls];
    rec.track_id = c.track_id;
    rec.pose = c.pose;
    rec.probs = c.probs;
    rec.frame_width = in.width;
    rec.frame_height = in.height;
    if (srt) rec.telemetry = srt->AtFrame(cap_frame, fps);
    rec.config_digest = digest;
    const cv::Mat image = opts.write_images ? feed->ImageOf(cap_frame) : cv::Mat();
    captures.Write(rec, image);
    if (res.captures++ == 0) {
      // Table 1: the frame the capture fired at, with the captured box.
      res.summary.frame = in.frame_idx;
      res.summary.capture_type = c.reason;
      res.summary.bbox_w = c.box.w();
      res.summary.bbox_h = c.box.h();
      res.summary.det_conf = c.conf;
    }
  }
  events.Close();
  captures.Flush();
  if (res.captures == 0) res.summary.frame = last_frame;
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

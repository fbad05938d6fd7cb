#include "run/recorded_source.h"

#include <filesystem>
#include <optional>

#include "core/error.h"
#include "media/srt.h"
#include "media/trace.h"
#include "media/video_source.h"
#include "vehicle/vehicle.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

// The sidecar of `video` (may be absent), with its warning logged.
std::optional<SrtTrack> Sidecar(const std::string& video, const RecordedSourceOptions& opts) {
  std::string warning;
  std::optional<SrtTrack> srt = LoadSidecar(video, &warning);
  if (!warning.empty()) opts.log(warning);
  return srt;
}

// A trace, plus (optionally) the video it names, for capture images.
class TraceSource : public FrameSource {
 public:
  TraceSource(const std::string& path, const RecordedSourceOptions& opts)
      : reader_(path, opts.log) {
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
    if (!opts.want_images) {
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
    srt_ = Sidecar(video_.empty() ? path : video_, opts);  // a sidecar may sit beside the trace
    fps_ = h.fps > 0 ? h.fps : (video_src_ ? video_src_->fps() : 30);
  }

  bool Next(std::optional<Observation>* obs) override {
    obs->reset();
    const double t0 = Now();
    if (!reader_.Next(&frame_)) return false;
    Observation o;
    o.available_s = t0;
    o.frame.frame_idx = frame_.frame;
    o.frame.t = frame_.t;
    o.frame.width = width_;
    o.frame.height = height_;
    o.frame.detections.swap(frame_.detections);
    if (srt_) o.frame.telemetry = srt_->AtFrame(o.frame.frame_idx, fps_);
    o.perceived_s = Now();
    *obs = std::move(o);
    return true;
  }
  double Now() override { return MonotonicSeconds(); }
  cv::Mat ImageOf(int64_t idx) override {
    VideoFrame f;
    if (video_src_ && video_src_->ReadAt(idx, &f)) return f.bgr;
    return cv::Mat();
  }
  std::vector<std::string> ClassNames() const override {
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

 private:
  TraceReader reader_;
  TraceFrame frame_;
  int width_ = 0, height_ = 0;
  double fps_ = 30;
  std::string video_;
  std::unique_ptr<VideoSource> video_src_;
  std::optional<SrtTrack> srt_;
};

// A video through the real models.
class VideoModelSource : public FrameSource {
 public:
  VideoModelSource(const std::string& path, const RecordedSourceOptions& opts) : path_(path) {
    if (!opts.make_perceiver && opts.perception.detector_path.empty()) {
      throw Error(path + ": replaying a video needs --detector (and --pose for poses)");
    }
    video_ = OpenVideoSource(path);
    perceiver_ = opts.make_perceiver ? opts.make_perceiver() : MakePerceiver(opts.perception);
    if (!perceiver_->HasPose()) {
      opts.log(path + ": no pose model (--pose); the mission will never see a flank");
    }
    srt_ = Sidecar(path, opts);
  }

  DecodeStats decode_stats() const override { return video_->decode_stats(); }

  bool Next(std::optional<Observation>* obs) override {
    obs->reset();
    Observation o;
    o.available_s = Now();
    if (!video_->Read(&cur_)) return false;
    o.frame.frame_idx = cur_.index;
    o.frame.t = cur_.t;
    o.frame.width = cur_.bgr.cols;
    o.frame.height = cur_.bgr.rows;
    o.frame.detections = perceiver_->Process(cur_.bgr);
    if (srt_) o.frame.telemetry = srt_->AtFrame(cur_.index, video_->fps());
    o.perceived_s = Now();
    o.image = cur_.bgr;
    *obs = std::move(o);
    return true;
  }
  double Now() override { return MonotonicSeconds(); }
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
  std::vector<std::string> ClassNames() const override { return perceiver_->DetClasses(); }

 private:
  std::string path_;
  std::unique_ptr<VideoSource> video_;
  std::unique_ptr<Perceiver> perceiver_;
  std::optional<SrtTrack> srt_;
  VideoFrame cur_;
};

}  // namespace

bool IsTraceSource(const std::string& source) {
  const std::string ext = fs::path(source).extension().string();
  return ext == ".jsonl" || ext == ".JSONL";
}

std::unique_ptr<FrameSource> OpenRecordedSource(const std::string& path,
                                                const RecordedSourceOptions& opts) {
  if (IsTraceSource(path)) return std::make_unique<TraceSource>(path, opts);
  return std::make_unique<VideoModelSource>(path, opts);
}

}  // namespace doac

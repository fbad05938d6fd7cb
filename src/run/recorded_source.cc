#include "run/recorded_source.h"

#include <filesystem>
#include <optional>

#include "core/error.h"
#include "media/prefetch_source.h"
#include "media/srt.h"
#include "media/trace.h"
#include "media/video_source.h"
#include "perception/model_error.h"
#include "perception/pipeline.h"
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
  Json Precision() const override { return reader_.header().precision; }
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

// A video through the real models: decoded ahead on its own thread
// (media/prefetch_source.h) and perceived by the two-stage pipeline
// (perception/pipeline.h), so decoding, detection and pose overlap. The
// mission sees the frames in order, each as it comes out of the pipeline.
class VideoModelSource : public FrameSource {
 public:
  VideoModelSource(const std::string& path, const RecordedSourceOptions& opts)
      : path_(path), perception_(opts.perception) {
    if (!opts.make_perceiver && opts.perception.detector_path.empty()) {
      throw Error(path + ": replaying a video needs --detector (and --pose for poses)");
    }
    const PipelineOptions pipeline = PipelineFor(opts.perception);
    video_ = std::make_unique<PrefetchSource>(OpenVideoSource(path), PrefetchOptions{});
    perceiver_ = opts.make_perceiver ? opts.make_perceiver() : MakePerceiver(opts.perception);
    if (!perceiver_->HasPose()) {
      opts.log(path + ": no pose model (--pose); the mission will never see a flank");
    }
    srt_ = Sidecar(path, opts);
    pipe_ = std::make_unique<PerceptionPipeline<Meta>>(perceiver_.get(), pipeline);
    pipe_->StartFeeder([this](Meta* m, cv::Mat* bgr) {
      VideoFrame f;
      m->available_s = Now();
      if (!video_->Read(&f)) return false;
      m->index = f.index;
      m->t = f.t;
      *bgr = std::move(f.bgr);
      return true;
    });
  }
  ~VideoModelSource() override { pipe_.reset(); }  // stops the threads before the video goes

  // The counts once the mission has read the whole video; none when it
  // stopped early (how far the decoder got ahead must not show in a summary).
  DecodeStats decode_stats() const override {
    return ended_ ? video_->decode_stats() : DecodeStats{};
  }

  bool Next(std::optional<Observation>* obs) override {
    obs->reset();
    PerceptionPipeline<Meta>::Item it;
    if (!pipe_->Pop(&it)) {
      ended_ = true;
      if (pipe_->feeder_error()) std::rethrow_exception(pipe_->feeder_error());
      return false;
    }
    if (!it.error.empty()) {
      throw Error(ModelErrorLine(perception_, it.error));  // one line naming the model
    }
    cur_index_ = it.meta.index;
    cur_image_ = it.bgr;
    Observation o;
    o.available_s = it.meta.available_s;
    o.frame.frame_idx = it.meta.index;
    o.frame.t = it.meta.t;
    o.frame.width = it.bgr.cols;
    o.frame.height = it.bgr.rows;
    o.frame.detections = std::move(it.dets);
    if (srt_) o.frame.telemetry = srt_->AtFrame(it.meta.index, video_->fps());
    o.perceived_s = Now();
    o.image = it.bgr;
    *obs = std::move(o);
    return true;
  }
  double Now() override { return MonotonicSeconds(); }
  cv::Mat ImageOf(int64_t idx) override {
    if (idx == cur_index_) return cur_image_;
    // An earlier frame (the paper's timeout keeps the approach's best box):
    // the prefetcher fetches it between two reads and then goes on.
    VideoFrame old;
    return video_->ReadAt(idx, &old) ? old.bgr : cv::Mat();
  }
  std::vector<std::string> ClassNames() const override { return perceiver_->DetClasses(); }
  Json Precision() const override { return PrecisionJsonIfKnown(perceiver_->precision_report()); }

 private:
  struct Meta {
    int64_t index = 0;
    double t = 0;
    double available_s = 0;  // when reading this frame began
  };
  std::string path_;
  PerceptionOptions perception_;  // names the model files in errors
  std::unique_ptr<PrefetchSource> video_;
  std::unique_ptr<Perceiver> perceiver_;
  std::optional<SrtTrack> srt_;
  std::unique_ptr<PerceptionPipeline<Meta>> pipe_;
  int64_t cur_index_ = -1;
  cv::Mat cur_image_;
  bool ended_ = false;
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

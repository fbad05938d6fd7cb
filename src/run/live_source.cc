#include "run/live_source.h"

#include <condition_variable>
#include <mutex>
#include <optional>

#include "perception/pipeline.h"
#include "vehicle/vehicle.h"

namespace doac {

// Types of LiveSource's pipeline (not in an anonymous namespace: its
// Mailboxes member holds them).

// A frame as it enters the pipeline.
struct LiveArrival {
  VideoFrame frame;
  double arrival_s = 0;
  Telemetry telemetry;
  // Frames replaced in the newest-frame slot since the previous frame went
  // to perception (each one this frame replaced, and what it had replaced).
  int64_t dropped_before = 0;
};

// What perception made of one frame.
struct LivePerception {
  LiveArrival in;
  std::vector<Detection> dets;
  double perceived_s = 0;
};

// A one-element mailbox: Put replaces what was not taken yet.
template <class T>
class LiveLatest {
 public:
  // Returns true when it replaced an untaken item (a drop).
  bool Put(T v) {
    std::lock_guard<std::mutex> l(mu_);
    const bool dropped = has_;
    item_ = std::move(v);
    has_ = true;
    cv_.notify_all();
    return dropped;
  }
  // Waits up to `timeout_s`; false when nothing came or Close() was called.
  bool Take(T* out, double timeout_s) {
    std::unique_lock<std::mutex> l(mu_);
    cv_.wait_for(l, std::chrono::duration<double>(timeout_s), [&] { return has_ || closed_; });
    if (!has_) return false;
    *out = std::move(item_);
    has_ = false;
    return true;
  }
  bool TryTake(T* out) { return Take(out, 0); }
  // Waits until an item is there (not taking it) or `deadline` passes.
  void WaitUntil(std::chrono::steady_clock::time_point deadline) {
    std::unique_lock<std::mutex> l(mu_);
    cv_.wait_until(l, deadline, [&] { return has_ || closed_; });
  }
  void Close() {
    std::lock_guard<std::mutex> l(mu_);
    closed_ = true;
    cv_.notify_all();
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  T item_;
  bool has_ = false, closed_ = false;
};

// What travels with a frame through the pipeline (the image goes beside it).
struct LiveSource::Meta {
  int64_t index = 0;
  double t = 0;
  double arrival_s = 0;
  Telemetry telemetry;
  int64_t dropped_before = 0;
};

class LiveSource::Mailboxes {
 public:
  // The newest frame not yet handed to perception, and what the feed waits
  // on: pushed frames the detector has not finished, frames not yet out.
  std::mutex mu;
  std::condition_variable cv;
  std::optional<LiveArrival> pending;
  int at_detector = 0, in_flight = 0;
  bool input_over = false;  // the video ended or the source stops
  int stages = 2;           // frames perception holds at most

  std::unique_ptr<PerceptionPipeline<Meta>> pipe;
  LiveLatest<LivePerception> results;
  mutable std::mutex error_mu;

  void DetectorFree() {
    {
      std::lock_guard<std::mutex> l(mu);
      --at_detector;
    }
    cv.notify_all();
  }
};

LiveSource::LiveSource(std::unique_ptr<VideoSource> video, std::unique_ptr<Perceiver> perceiver,
                       std::function<Telemetry()> telemetry, const LiveSourceConfig& cfg)
    : video_(std::move(video)),
      perceiver_(std::move(perceiver)),
      telemetry_(std::move(telemetry)),
      cfg_(cfg),
      box_(std::make_unique<Mailboxes>()) {
  last_frame_s_ = MonotonicSeconds();  // grace at start: the first frame is on its way
  PipelineOptions po;
  po.split_stages = cfg_.pipelined;
  po.cores = cfg_.cores;
  po.capacity = 2;
  box_->stages = cfg_.pipelined ? 2 : 1;
  // A word to the feed each time the detector is done with a frame, so the
  // next frame is picked at the moment the detector can start it.
  Mailboxes* box = box_.get();
  po.after_detect = [box] { box->DetectorFree(); };
  box_->pipe = std::make_unique<PerceptionPipeline<Meta>>(perceiver_.get(), po);
  capture_ = std::thread([this] { CaptureLoop(); });
  feed_ = std::thread([this] { FeedLoop(); });
  collect_ = std::thread([this] { CollectLoop(); });
}

void LiveSource::CaptureLoop() {
  bool have_origin = false;
  double origin = 0;  // arrival minus timestamp of the first frame
  const double period = video_->fps() > 0 ? 1.0 / video_->fps() : 1.0 / 30;
  while (!quit_) {
    LiveArrival a;
    bool got = false;
    try {
      got = video_->Read(&a.frame);
    } catch (const std::exception& e) {
      // Never out of this thread: the flight holds, and reading goes on.
      ++video_errors_;
      if (cfg_.on_video_error) cfg_.on_video_error(e.what());
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    if (!got) {
      video_ended_ = true;
      break;
    }
    a.arrival_s = MonotonicSeconds();
    last_frame_s_ = a.arrival_s;
    if (!have_origin) {
      have_origin = true;
      origin = a.arrival_s - a.frame.t;
    } else if (a.arrival_s - (origin + a.frame.t) > period) {
      ++frames_late_;
    }
    if (telemetry_) a.telemetry = telemetry_();
    ++frames_in_;
    {
      std::lock_guard<std::mutex> l(box_->mu);
      if (box_->pending) {  // perception is busy: the older frame goes
        a.dropped_before = box_->pending->dropped_before + 1;
        ++dropped_;
      }
      box_->pending = std::move(a);
    }
    box_->cv.notify_all();
  }
  {
    std::lock_guard<std::mutex> l(box_->mu);
    box_->input_over = true;
  }
  box_->cv.notify_all();
}

void LiveSource::FeedLoop() {
  while (true) {
    LiveArrival a;
    {
      std::unique_lock<std::mutex> l(box_->mu);
      box_->cv.wait(l, [&] {
        return quit_ || (box_->input_over && !box_->pending) ||
               (box_->pending && box_->at_detector == 0 && box_->in_flight < box_->stages);
      });
      if (quit_ || !box_->pending) break;
      a = std::move(*box_->pending);
      box_->pending.reset();
      ++box_->at_detector;
      ++box_->in_flight;
    }
    Meta m;
    m.index = a.frame.index;
    m.t = a.frame.t;
    m.arrival_s = a.arrival_s;
    m.telemetry = a.telemetry;
    m.dropped_before = a.dropped_before;
    // The detector is free and nothing waits for it: this never blocks.
    if (!box_->pipe->Push(std::move(m), std::move(a.frame.bgr))) break;
  }
  box_->pipe->CloseInput();
}

void LiveSource::CollectLoop() {
  while (!quit_) {
    PerceptionPipeline<Meta>::Item it;
    bool timed_out = false;
    if (!box_->pipe->Pop(&it, 0.1, &timed_out)) {
      if (timed_out) continue;
      break;  // the input closed and every frame came out
    }
    {
      std::lock_guard<std::mutex> l(box_->mu);
      --box_->in_flight;
    }
    box_->cv.notify_all();
    if (!it.error.empty()) {
      std::lock_guard<std::mutex> l(box_->error_mu);
      perception_error_ = it.error;
      perception_failed_ = true;
      break;
    }
    LivePerception p;
    p.in.frame.index = it.meta.index;
    p.in.frame.t = it.meta.t;
    p.in.frame.bgr = std::move(it.bgr);
    p.in.arrival_s = it.meta.arrival_s;
    p.in.telemetry = it.meta.telemetry;
    p.in.dropped_before = it.meta.dropped_before;
    p.dets = std::move(it.dets);
    p.perceived_s = MonotonicSeconds();
    if (box_->results.Put(std::move(p))) ++dropped_;  // a tick never took the one before
  }
  perception_done_ = true;
  box_->results.Close();
}

LiveSource::~LiveSource() { Stop(); }

void LiveSource::Stop() {
  {
    std::lock_guard<std::mutex> l(box_->mu);
    quit_ = true;
  }
  box_->cv.notify_all();
  box_->results.Close();
  if (capture_.joinable()) capture_.join();
  if (feed_.joinable()) feed_.join();
  if (collect_.joinable()) collect_.join();
  box_->pipe.reset();  // finishes the frame in each stage, joins its threads
}

double LiveSource::Now() { return MonotonicSeconds(); }

bool LiveSource::Next(std::optional<Observation>* obs) {
  obs->reset();
  const auto tick = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / cfg_.control_hz));
  if (first_) {
    first_ = false;
    next_ = std::chrono::steady_clock::now() + tick;
  } else {
    // Sleep to the next tick, but wake at once for a new perception result.
    box_->results.WaitUntil(next_);
    const auto wake = std::chrono::steady_clock::now();
    if (wake >= next_) next_ += tick;       // a tick (not an early wake-up for a result)
    if (next_ < wake) next_ = wake + tick;  // overran: don't try to catch up in a burst
  }
  if (perception_failed_) return false;
  const bool over = perception_done_;
  LivePerception p;
  if (!box_->results.TryTake(&p)) return !over;
  Observation o;
  o.frame.frame_idx = p.in.frame.index;
  o.frame.t = p.in.frame.t;
  o.frame.width = p.in.frame.bgr.cols;
  o.frame.height = p.in.frame.bgr.rows;
  o.frame.detections = std::move(p.dets);
  if (telemetry_) o.frame.telemetry = p.in.telemetry;
  o.available_s = p.in.arrival_s;
  o.perceived_s = p.perceived_s;
  o.dropped_before = p.in.dropped_before;
  o.image = p.in.frame.bgr;
  images_.emplace_back(o.frame.frame_idx, o.image);
  while (images_.size() > cfg_.image_history) images_.pop_front();
  *obs = std::move(o);
  return true;
}

cv::Mat LiveSource::ImageOf(int64_t idx) {
  for (auto it = images_.rbegin(); it != images_.rend(); ++it) {
    if (it->first == idx) return it->second;
  }
  return cv::Mat();
}

int64_t LiveSource::frames_dropped() const { return dropped_ + video_->dropped(); }

std::string LiveSource::error() const {
  std::lock_guard<std::mutex> l(box_->error_mu);
  return perception_error_;
}

}  // namespace doac

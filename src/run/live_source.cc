#include "run/live_source.h"

#include <condition_variable>
#include <mutex>

#include "vehicle/vehicle.h"

namespace doac {
namespace {

// A frame as it enters the pipeline.
struct Arrived {
  VideoFrame frame;
  double arrival_s = 0;
  Telemetry telemetry;
  int64_t dropped_before = 0;  // frames replaced in the slot before this one
};

// What perception made of one frame.
struct Perceived {
  Arrived in;
  std::vector<Detection> dets;
  double perceived_s = 0;
};

// A one-element mailbox: Put replaces what was not taken yet.
template <class T>
class Latest {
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

}  // namespace

class LiveSource::Mailboxes {
 public:
  Latest<Arrived> frames;
  Latest<Perceived> results;
  mutable std::mutex error_mu;
};

LiveSource::LiveSource(std::unique_ptr<VideoSource> video, std::unique_ptr<Perceiver> perceiver,
                       std::function<Telemetry()> telemetry, const LiveSourceConfig& cfg)
    : video_(std::move(video)),
      perceiver_(std::move(perceiver)),
      telemetry_(std::move(telemetry)),
      cfg_(cfg),
      box_(std::make_unique<Mailboxes>()) {
  last_frame_s_ = MonotonicSeconds();  // grace at start: the first frame is on its way
  capture_ = std::thread([this] {
    int64_t drops = 0;
    while (!quit_) {
      Arrived a;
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
      if (telemetry_) a.telemetry = telemetry_();
      a.dropped_before = drops;
      ++frames_in_;
      if (box_->frames.Put(std::move(a))) {
        ++drops;
        ++dropped_;
      }
    }
    box_->frames.Close();
  });
  perception_ = std::thread([this] {
    while (!quit_) {
      Arrived a;
      if (!box_->frames.Take(&a, 0.1)) {
        if (video_ended_) break;
        continue;
      }
      Perceived p;
      try {
        p.dets = perceiver_->Process(a.frame.bgr);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> l(box_->error_mu);
        perception_error_ = e.what();
        perception_failed_ = true;
        break;
      }
      p.perceived_s = MonotonicSeconds();
      p.in = std::move(a);
      box_->results.Put(std::move(p));
    }
    perception_done_ = true;
    box_->results.Close();
  });
}

LiveSource::~LiveSource() { Stop(); }

void LiveSource::Stop() {
  quit_ = true;
  box_->frames.Close();
  box_->results.Close();
  if (capture_.joinable()) capture_.join();
  if (perception_.joinable()) perception_.join();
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
  Perceived p;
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

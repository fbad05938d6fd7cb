// A Perceiver over a stream of frames, its two stages on two threads:
//
//   detect thread   Perceiver::Detect on frame k+1
//   pose thread     Perceiver::AddPoses on frame k
//
// so that on a small CPU the detector of one frame and the pose classifier of
// the frame before it run at the same time, each on its share of the cores
// (SetThreadIntraOpThreads). Frames come out in the order they went in, each
// with its detections, poses and stage times. With `split_stages` false one
// worker thread runs both stages on all the cores (the shorter latency per
// frame, the lower throughput when the models do not scale to every core);
// the measurements behind the default are in docs/models.md.
//
//   PerceptionPipeline<int64_t> pipe(perceiver.get(), PipelineOptions{});
//   pipe.Push(frame_index, bgr);           // blocks while `capacity` wait
//   PerceptionPipeline<int64_t>::Item out;
//   while (pipe.Pop(&out)) Use(out.meta, out.dets);   // after CloseInput()
//
// An exception a stage throws travels with its frame: Pop returns the frame
// with `error` set, and the frames after it are still processed.
//
// Header-only and torch-free; `Meta` is whatever the caller carries with a
// frame (its index, time, telemetry).
#ifndef DOAC_PERCEPTION_PIPELINE_H_
#define DOAC_PERCEPTION_PIPELINE_H_

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/error.h"
#include "perception/perceiver.h"

namespace doac {

struct PipelineOptions {
  bool split_stages = true;  // false: one thread runs Detect then AddPoses
  // Intra-op threads of each stage thread; 0 = the cores divided among the
  // stage threads (at least 1).
  int stage_threads = 0;
  size_t capacity = 2;  // frames waiting before each stage and at the output
  int cores = 0;        // cores to share; 0 = CpuRuntime().cores
  // Called on the detector thread each time the detector is done with a
  // frame (returned or threw), before the frame moves on: lets a live source
  // hand over its newest frame the moment the detector can start it.
  std::function<void()> after_detect;
};

// The pipeline PerceptionOptions::pipeline names ("split" or "serial").
// Throws doac::Error naming --pipeline for anything else.
inline PipelineOptions PipelineFor(const PerceptionOptions& p) {
  PipelineOptions o;
  if (p.pipeline == "split") {
    o.split_stages = true;
  } else if (p.pipeline == "serial") {
    o.split_stages = false;
  } else {
    throw Error("--pipeline " + p.pipeline + ": expected split or serial");
  }
  return o;
}

namespace pipeline_internal {

// A bounded FIFO; Pop waits for an item or the close.
template <class T>
class Queue {
 public:
  explicit Queue(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}
  // Blocks while full; false (and `v` untouched) once closed.
  bool Push(T&& v) {
    std::unique_lock<std::mutex> l(mu_);
    not_full_.wait(l, [&] { return items_.size() < capacity_ || closed_; });
    if (closed_) return false;
    items_.push_back(std::move(v));
    not_empty_.notify_one();
    return true;
  }
  // Waits until an item is there or the queue is closed and empty (false).
  // A negative timeout waits for ever; on timeout returns false too, with
  // `*timed_out` set.
  bool Pop(T* out, double timeout_s = -1, bool* timed_out = nullptr) {
    std::unique_lock<std::mutex> l(mu_);
    const auto ready = [&] { return !items_.empty() || closed_; };
    if (timeout_s < 0) {
      not_empty_.wait(l, ready);
    } else if (!not_empty_.wait_for(l, std::chrono::duration<double>(timeout_s), ready)) {
      if (timed_out != nullptr) *timed_out = true;
      return false;
    }
    if (items_.empty()) return false;
    *out = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return true;
  }
  // No more pushes; what is queued can still be popped.
  void Close() {
    std::lock_guard<std::mutex> l(mu_);
    closed_ = true;
    not_full_.notify_all();
    not_empty_.notify_all();
  }
  size_t size() const {
    std::lock_guard<std::mutex> l(mu_);
    return items_.size();
  }

 private:
  mutable std::mutex mu_;
  std::condition_variable not_full_, not_empty_;
  std::deque<T> items_;
  size_t capacity_;
  bool closed_ = false;
};

}  // namespace pipeline_internal

template <class Meta>
class PerceptionPipeline {
 public:
  struct Item {
    Meta meta{};
    cv::Mat bgr;
    std::vector<Detection> dets;
    StageTimes times;
    std::string error;  // what a stage threw for this frame ("" = none)
    // Seconds since the pipeline started when the frame was pushed and when
    // its last stage finished.
    double pushed_s = 0, done_s = 0;
  };

  // Starts the threads. `perceiver` must outlive the pipeline.
  PerceptionPipeline(Perceiver* perceiver, const PipelineOptions& opts)
      : perceiver_(perceiver),
        opts_(opts),
        t0_(std::chrono::steady_clock::now()),
        in_(opts.capacity),
        mid_(opts.capacity),
        out_(opts.capacity) {
    const int cores = opts_.cores > 0 ? opts_.cores : CpuRuntime().cores;
    const int stages = opts_.split_stages ? 2 : 1;
    threads_per_stage_ =
        opts_.stage_threads > 0 ? opts_.stage_threads : std::max(1, cores / stages);
    if (opts_.split_stages) {
      detect_ = std::thread([this] { DetectLoop(&mid_); });
      pose_ = std::thread([this] { PoseLoop(); });
    } else {
      detect_ = std::thread([this] { DetectLoop(nullptr); });
    }
  }
  ~PerceptionPipeline() {
    in_.Close();
    mid_.Close();
    out_.Close();
    if (feeder_.joinable()) feeder_.join();
    if (detect_.joinable()) detect_.join();
    if (pose_.joinable()) pose_.join();
  }
  PerceptionPipeline(const PerceptionPipeline&) = delete;
  PerceptionPipeline& operator=(const PerceptionPipeline&) = delete;

  // Queues a frame; blocks while `capacity` frames wait for the detector.
  // Returns false after CloseInput() or when the pipeline is being torn down.
  bool Push(Meta meta, cv::Mat bgr) {
    Item it;
    it.meta = std::move(meta);
    it.bgr = std::move(bgr);
    it.pushed_s = Seconds();
    if (!in_.Push(std::move(it))) return false;
    std::lock_guard<std::mutex> l(count_mu_);
    ++pushed_;
    return true;
  }
  // No more frames: Pop hands out those in flight, then returns false.
  void CloseInput() { in_.Close(); }

  // Feeds the pipeline from `read` on a thread of its own (at most once):
  // `read` fills a frame and returns true, or returns false at the end. The
  // input is closed after the last frame; an exception `read` throws ends
  // the input too and is kept for feeder_error(). Use Pop on the caller's
  // thread meanwhile.
  void StartFeeder(std::function<bool(Meta*, cv::Mat*)> read) {
    feeder_ = std::thread([this, read = std::move(read)] {
      try {
        for (;;) {
          Meta m{};
          cv::Mat bgr;
          if (!read(&m, &bgr)) break;
          if (!Push(std::move(m), std::move(bgr))) break;
        }
      } catch (...) {
        std::lock_guard<std::mutex> l(count_mu_);
        feeder_error_ = std::current_exception();
      }
      CloseInput();
    });
  }
  // What the feeder's `read` threw (null when nothing); meaningful once Pop
  // returned false.
  std::exception_ptr feeder_error() const {
    std::lock_guard<std::mutex> l(count_mu_);
    return feeder_error_;
  }
  // The next finished frame, in push order. Waits; false when the input is
  // closed and every frame came out. With `timeout_s` >= 0 it waits at most
  // that long and returns false with `*timed_out` set when nothing came.
  bool Pop(Item* out, double timeout_s = -1, bool* timed_out = nullptr) {
    if (timed_out != nullptr) *timed_out = false;
    if (!out_.Pop(out, timeout_s, timed_out)) return false;
    std::lock_guard<std::mutex> l(count_mu_);
    ++popped_;
    return true;
  }
  // Frames pushed and not yet popped.
  size_t in_flight() const {
    std::lock_guard<std::mutex> l(count_mu_);
    return pushed_ - popped_;
  }
  // Intra-op threads each stage thread runs its models on.
  int threads_per_stage() const { return threads_per_stage_; }
  bool split_stages() const { return opts_.split_stages; }

 private:
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

  static std::string What(const std::exception_ptr& e) {
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& x) {
      return x.what();
    } catch (...) {
      return "unknown error";
    }
  }

  // `next` null: this thread also adds the poses and hands the frame out.
  void DetectLoop(pipeline_internal::Queue<Item>* next) {
    SetThreadIntraOpThreads(threads_per_stage_);
    Item it;
    while (in_.Pop(&it)) {
      try {
        it.dets = perceiver_->Detect(it.bgr, &it.times);
      } catch (...) {
        it.error = What(std::current_exception());
      }
      if (opts_.after_detect) opts_.after_detect();
      if (next == nullptr && it.error.empty()) {
        try {
          perceiver_->AddPoses(it.bgr, &it.dets, &it.times);
        } catch (...) {
          it.error = What(std::current_exception());
        }
      }
      if (next != nullptr) {
        if (!next->Push(std::move(it))) break;
      } else {
        Finish(std::move(it));
      }
    }
    if (next != nullptr) {
      next->Close();
    } else {
      out_.Close();
    }
  }

  void PoseLoop() {
    SetThreadIntraOpThreads(threads_per_stage_);
    Item it;
    while (mid_.Pop(&it)) {
      if (it.error.empty()) {
        try {
          perceiver_->AddPoses(it.bgr, &it.dets, &it.times);
        } catch (...) {
          it.error = What(std::current_exception());
        }
      }
      Finish(std::move(it));
    }
    out_.Close();
  }

  void Finish(Item&& it) {
    it.done_s = Seconds();
    out_.Push(std::move(it));
  }

  Perceiver* perceiver_;
  PipelineOptions opts_;
  std::chrono::steady_clock::time_point t0_;
  int threads_per_stage_ = 1;
  pipeline_internal::Queue<Item> in_, mid_, out_;
  mutable std::mutex count_mu_;
  size_t pushed_ = 0, popped_ = 0;
  std::exception_ptr feeder_error_;
  std::thread feeder_, detect_, pose_;
};

}  // namespace doac

#endif  // DOAC_PERCEPTION_PIPELINE_H_

// Live video as a frame source (`doac fly`):
//
//   capture thread     newest frame only (older unprocessed ones are dropped
//                      and counted); stamps each frame with its arrival time
//                      and the vehicle's telemetry at that moment
//   feed thread        hands the newest frame to perception the moment the
//                      detector is free (never a queue of stale frames)
//   perception         a PerceptionPipeline (perception/pipeline.h):
//                      pipelined, the detector on frame k+1 beside the pose
//                      stage on frame k, each on half the cores; or serial,
//                      one thread running both stages on all the cores
//   collect thread     takes the results, in frame order
//   Next()             one tick of the control rate, or earlier when a new
//                      perception result arrives: the command for a frame
//                      must not wait for the clock
//
// The images of the last `image_history` perceived frames are kept for
// captures that name an earlier frame; the frame a controller holds for a
// later capture (Controller::HeldCaptureFrame) is kept by the mission loop
// whatever its age.
#ifndef DOAC_RUN_LIVE_SOURCE_H_
#define DOAC_RUN_LIVE_SOURCE_H_

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "media/video_source.h"
#include "perception/perceiver.h"
#include "run/frame_source.h"

namespace doac {

struct LiveSourceConfig {
  double control_hz = 30;     // tick rate
  size_t image_history = 90;  // perceived frames whose images are kept
  // Perception: true, the two stages pipelined on two threads (at most one
  // frame in each); false, serial (one frame at a time, both stages on one
  // thread: the live loop before the pipeline).
  bool pipelined = true;
  int cores = 0;  // cores perception shares; 0 = all this process may use
  // Called on the capture thread when reading the video throws (an RTSP
  // read error); the thread then keeps reading, so a stream that recovers
  // flies on. Live flight hands it to the FailsafeSupervisor (video_error).
  std::function<void(const std::string&)> on_video_error;
};

class LiveSource : public FrameSource {
 public:
  // Starts the threads. `telemetry` is called on the capture thread at each
  // frame's arrival (thread-safe, non-blocking: Vehicle::GetTelemetry).
  LiveSource(std::unique_ptr<VideoSource> video, std::unique_ptr<Perceiver> perceiver,
             std::function<Telemetry()> telemetry, const LiveSourceConfig& cfg);
  // Stops and joins the threads.
  ~LiveSource() override;

  bool Next(std::optional<Observation>* obs) override;
  double Now() override;
  cv::Mat ImageOf(int64_t frame_idx) override;
  std::vector<std::string> ClassNames() const override { return perceiver_->DetClasses(); }
  Json Precision() const override { return PrecisionJsonIfKnown(perceiver_->precision_report()); }
  std::string EndReason() const override { return "video_end"; }
  double LastFrameS() override { return last_frame_s_; }

  // Stops the threads (idempotent); Next() then ends.
  void Stop();
  int64_t frames_in() const { return frames_in_; }
  int64_t video_errors() const { return video_errors_; }
  // Frames skipped because perception was busy (replaced in the newest-
  // frame slot, or perceived but replaced before a tick took them), plus
  // the stream's own drops.
  int64_t frames_dropped() const;
  // Frames that reached the source more than a frame period behind the
  // schedule their timestamps give (a file decoded slower than it plays).
  int64_t frames_late() const { return frames_late_; }
  const char* perception_mode() const { return cfg_.pipelined ? "split" : "serial"; }
  // The perception error that ended the source, "" when none.
  std::string error() const;

 private:
  class Mailboxes;
  struct Meta;
  void CaptureLoop();
  void FeedLoop();
  void CollectLoop();

  std::unique_ptr<VideoSource> video_;
  std::unique_ptr<Perceiver> perceiver_;
  std::function<Telemetry()> telemetry_;
  LiveSourceConfig cfg_;
  std::unique_ptr<Mailboxes> box_;
  std::atomic<bool> quit_{false}, video_ended_{false}, perception_done_{false};
  std::atomic<bool> perception_failed_{false};
  std::string perception_error_;
  std::atomic<int64_t> frames_in_{0}, dropped_{0}, video_errors_{0}, frames_late_{0};
  std::atomic<double> last_frame_s_{0};
  std::thread capture_, feed_, collect_;
  bool first_ = true;
  std::chrono::steady_clock::time_point next_;
  std::deque<std::pair<int64_t, cv::Mat>> images_;
};

}  // namespace doac

#endif  // DOAC_RUN_LIVE_SOURCE_H_

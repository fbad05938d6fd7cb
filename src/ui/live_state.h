// The live mission as the operator's web page sees it. The mission loop
// publishes into it; the web server's threads read from it.
//
// Publishing never waits on a reader: each call holds a mutex only to swap
// in the newest frame or append to a bounded list (no I/O, no encoding, no
// drawing under it). Readers keep only the newest frame, so a slow or
// stalled browser costs the mission no frames; it just sees fewer of them.
//
//   LiveState live;
//   LiveServer server(cfg, &live);            // ui/server.h
//   for (...) {
//     live.PublishFrame(frame);               // every processed frame
//     if (live.hold_requested()) ...;         // the operator pressed hold
//   }
//   live.PublishEnd(t, "done");
#ifndef DOAC_UI_LIVE_STATE_H_
#define DOAC_UI_LIVE_STATE_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "core/config.h"
#include "media/capture_writer.h"
#include "ui/live_frame.h"
#include "ui/mission_events.h"
#include "ui/plan.h"

namespace doac::ui {

struct LiveStateOptions {
  size_t max_events = 500;         // newest events kept for the log
  size_t max_track_points = 2000;  // the track is thinned to stay under this
  double track_step_m = 0.5;       // a new track point once the drone moved this far
  size_t max_captures = 5000;      // gallery entries kept
  // Where the operator's hold is kept; null: inside this LiveState. Point it
  // at the mission loop's pause flag to let the page hold the mission.
  std::atomic<bool>* hold_flag = nullptr;
};

class LiveState {
 public:
  explicit LiveState(LiveStateOptions opts = {});
  LiveState(const LiveState&) = delete;
  LiveState& operator=(const LiveState&) = delete;

  // --- Publisher side (the mission loop) ---------------------------------

  // Every processed frame, on one thread (the mission loop's); the frame's
  // events (state changes, failsafes, holds) go into the log.
  void PublishFrame(LiveFrame frame);
  // A capture whose files are written (or queued: the gallery asks for an
  // image only once its record is listed, and the record is written last).
  void PublishCapture(const CaptureRecord& rec, const CaptureFiles& files);
  void PublishEnd(double t, const std::string& reason);
  // The operator's hold / resume, as set by the web page.
  bool hold_requested() const { return hold_->load(); }

  // --- Reader side (the web server) --------------------------------------

  void RequestHold(bool hold);
  // Sequence number of the newest frame (0: none yet).
  uint64_t frame_seq() const;
  // Waits until a frame newer than `seq` arrives, the mission ends, Close()
  // is called or `timeout_s` passes; true when a newer frame is there.
  bool WaitForFrame(uint64_t seq, double timeout_s) const;
  // The newest frame (its image shared) and its sequence number.
  LiveFrame LatestFrame(uint64_t* seq) const;
  // State, target, telemetry, failsafe, link and counters of the newest frame.
  Json StateJson() const;
  // Events with sequence number > `after` (each carries "seq").
  Json EventsJson(int64_t after) const;
  // Drone track, the current drone pose, animals' estimated positions by
  // track id, and capture pins; all in plan coordinates (ui/plan.h).
  Json PlanJson() const;
  // Every capture record (CaptureWriter::RecordJson) in arrival order.
  Json CapturesJson() const;
  // The path of a capture image by its file name; "" unless the name is one
  // of the published captures' files.
  std::string CaptureFilePath(const std::string& name) const;
  bool ended() const;
  // Wakes every waiting reader for good (the server is shutting down).
  void Close();

 private:
  void AddEventLocked(const MissionEvent& e);

  LiveStateOptions opts_;
  std::atomic<bool> own_hold_{false};
  std::atomic<bool>* hold_;
  MissionEventDetector detector_;  // publisher thread only
  PlanFrame plan_frame_;           // publisher thread only

  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  LiveFrame latest_;
  uint64_t seq_ = 0;
  bool ended_ = false, closed_ = false;
  std::string end_reason_;
  int64_t frames_ = 0;
  std::deque<Json> events_;
  int64_t event_seq_ = 0;
  std::vector<PlanPoint> track_;
  std::optional<PlanPoint> drone_;
  double drone_yaw_ = 0;
  std::map<int, Json> animals_;  // track id -> {n, e, t}
  Json roster_animals_ = Json::array();  // RosterOnPlan of the newest roster
  std::vector<Json> captures_;
  std::map<std::string, std::string> files_;  // file name -> path
};

}  // namespace doac::ui

#endif  // DOAC_UI_LIVE_STATE_H_

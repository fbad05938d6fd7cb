// What happened in a mission, as one line each: state changes, captures,
// failsafe actions and operator holds. The same events fill the live page's
// log, the ground station's STATUSTEXT and the review page's timeline.
//
//   MissionEventDetector events;
//   for (const MissionEvent& e : events.OnFrame(frame)) Send(e);
#ifndef DOAC_UI_MISSION_EVENTS_H_
#define DOAC_UI_MISSION_EVENTS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/types.h"
#include "media/capture_writer.h"
#include "mission/controller.h"
#include "ui/live_frame.h"

namespace doac::ui {

struct MissionEvent {
  double t = 0;  // mission seconds
  int64_t frame_idx = 0;
  // MAVLink MAV_SEVERITY: 2 critical, 4 warning, 5 notice, 6 info.
  uint8_t severity = 6;
  std::string kind;  // "state", "capture", "failsafe", "hold", "end"
  std::string text;  // "doac: ORIENT -> APPROACH", ...
  Json ToJson() const;
};

// The failsafe part of a safety-layer flag list (SafetyResult::Describe(),
// safety.csv's flags: "clamp_speed|stale_perception" -> "stale_perception").
// Speed, vertical and yaw clamps are limits, not failsafes; "abort" is the
// operator's hold and sets *operator_hold (when given) instead.
std::string FailsafeFlags(const std::string& flags, bool* operator_hold = nullptr);

// Turns the stream of frames and captures into events. Not thread-safe:
// one publisher calls it.
class MissionEventDetector {
 public:
  // Events this frame causes: a mission state change (info; notice for
  // HOLD), a failsafe that starts or changes (warning; critical when it
  // returns or lands the drone) or clears (info), and an operator hold
  // starting or ending (notice).
  std::vector<MissionEvent> OnFrame(const LiveFrame& frame);
  // The event of a capture (notice), numbered from 1.
  MissionEvent OnCapture(const CaptureRecord& rec);
  // The end of the mission (info).
  MissionEvent OnEnd(double t, const std::string& reason);
  int captures() const { return captures_; }

 private:
  std::optional<MissionState> state_;
  std::string failsafe_;
  bool hold_ = false;
  int captures_ = 0;
  int64_t frame_idx_ = 0;
};

}  // namespace doac::ui

#endif  // DOAC_UI_MISSION_EVENTS_H_

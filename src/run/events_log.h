// events.csv: one row per frame the mission controller saw, written by the
// one mission loop (run/mission_loop.h) in replay, simulation, SITL and live
// flight alike. The reference implementation's columns come first (so its
// analysis scripts read doac's logs), then doac's own:
//
//   frame_idx,state,pose_raw,pose_smooth,bbox_w,bbox_h,min_side,frame_min,
//   x1,y1,x2,y2,det_conf,det_cls,forward,yaw,capture,capture_reason,
//   track_id,lateral,vertical,latency_ms
//
// On frames without a target bbox_w and bbox_h are 0 (as the reference
// writes them) and the other target fields are empty; capture is 1 or 0. A
// value that is not finite (a NaN box, a yaw computed from non-finite
// telemetry) is an empty field too: events.csv never holds nan or inf.
// forward/lateral/vertical/yaw are the command the controller asked for
// (the paper profile's unitless values, SI units for the others), before the
// safety layer.
//
// latency_ms, everywhere: milliseconds from the moment the frame became
// available to doac (its exposure in the simulator and SITL, its arrival
// from the stream in flight, the start of reading it in replay) to the
// moment the controller's command for it was handed to the vehicle (in
// replay, which has no vehicle: when the controller decided), on the
// mission's clock (sim time in the simulator and SITL, so it is the
// perception latency, sim.perception.latency_frames / fps; the monotonic
// clock otherwise).
#ifndef DOAC_RUN_EVENTS_LOG_H_
#define DOAC_RUN_EVENTS_LOG_H_

#include <string>

#include "core/atomic_file.h"
#include "core/types.h"
#include "mission/controller.h"

namespace doac {

// The header line (without newline).
const std::string& EventsCsvHeader();
// One row for `frame` and the controller's `out` (without newline).
// latency_ms < 0 leaves the latency field empty.
std::string EventsCsvRow(const FrameInput& frame, const ControlOutput& out, double latency_ms);

// Appends rows to events.csv, each flushed as written.
class EventsLog {
 public:
  explicit EventsLog(const std::string& path);
  void Write(const FrameInput& frame, const ControlOutput& out, double latency_ms = -1);
  void Close() { out_.Close(); }

 private:
  LineWriter out_;
};

}  // namespace doac

#endif  // DOAC_RUN_EVENTS_LOG_H_
